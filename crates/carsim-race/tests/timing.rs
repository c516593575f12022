//! Lap timing on synthetic paths: a lap counts only with every gate passed in order and in the
//! right direction; crossings between steps are found and timed inside the step.

use carsim_race::timing::{Lap, LapTimer, TimingEvent};
use carsim_world::{Track, gates::GateProgress};
use nalgebra::{Vector2, Vector3};

/// The world's gate rule and the race's lap timer together, fed positions directly.
struct Timed {
    gates: GateProgress,
    timer: LapTimer,
}

impl Timed {
    fn new(track: &Track) -> Self {
        Timed {
            gates: GateProgress::new(track, 0.0),
            timer: LapTimer::new(track, 3),
        }
    }

    fn update(
        &mut self,
        track: &Track,
        p0: &Vector3<f64>,
        p1: &Vector3<f64>,
        t0: f64,
        dt: f64,
        along: f64,
    ) -> Vec<TimingEvent> {
        let mut events = Vec::new();
        if let Some(change) = self.gates.update(track, p0, p1, dt, along) {
            self.timer.apply(&change, t0, dt, |e| events.push(e));
        }
        assert_eq!(self.gates.passages(), self.timer.passages());
        events
    }

    fn laps_completed(&self) -> u32 {
        assert_eq!(self.gates.laps_completed(), self.timer.laps_completed());
        self.timer.laps_completed()
    }

    fn passages(&self) -> usize {
        self.gates.passages()
    }

    fn next_gate(&self) -> usize {
        self.gates.next_gate()
    }

    fn wrong_way(&self) -> bool {
        self.gates.wrong_way()
    }

    fn best_lap(&self) -> Option<Lap> {
        self.timer.best_lap()
    }
}

fn oval() -> Track {
    carsim_world::bundled_track("oval").unwrap()
}

/// A point on the road at lap distance `d`, `lateral` metres left of the centreline.
fn at(track: &Track, d: f64, lateral: f64) -> Vector3<f64> {
    let (c, dir, _) = track.at_distance(d);
    let left = Vector2::new(-dir.y, dir.x) * lateral;
    c + Vector3::new(left.x, left.y, 0.0)
}

/// Feeds a path of (time, position) points to a fresh timer; returns it and all events.
fn drive(track: &Track, path: &[(f64, Vector3<f64>)]) -> (Timed, Vec<TimingEvent>) {
    let mut timer = Timed::new(track);
    let mut events = Vec::new();
    for w in path.windows(2) {
        let ((t0, p0), (t1, p1)) = (w[0], w[1]);
        events.extend(timer.update(track, &p0, &p1, t0, t1 - t0, 10.0));
    }
    (timer, events)
}

/// Constant speed along the centreline from lap distance `from` to `to` (may exceed a lap).
fn along(
    track: &Track,
    from: f64,
    to: f64,
    speed: f64,
    dt: f64,
    t0: f64,
) -> Vec<(f64, Vector3<f64>)> {
    let steps = ((to - from).abs() / (speed * dt)).ceil() as usize;
    (0..=steps)
        .map(|k| {
            let d = from + (to - from) * k as f64 / steps as f64;
            (t0 + k as f64 * dt, at(track, d, 0.0))
        })
        .collect()
}

#[test]
fn a_full_lap_counts_with_the_time_the_distance_takes() {
    let track = oval();
    let (speed, dt) = (40.0, 0.01);
    let path = along(&track, -5.0, track.length() + 5.0, speed, dt, 0.0);
    let (timer, events) = drive(&track, &path);
    assert_eq!(timer.laps_completed(), 1);
    let lap = timer.best_lap().unwrap();
    // The path runs along chords of the centreline, a hair shorter than the arc.
    let expected = track.length() / speed;
    assert!(
        (lap.time - expected).abs() < 0.01,
        "lap {} vs {expected}",
        lap.time
    );
    assert_eq!(lap.splits.len(), track.gates().len());
    assert!((lap.splits.iter().sum::<f64>() - lap.time).abs() < 1e-9);
    assert!(
        events
            .iter()
            .any(|e| matches!(e, TimingEvent::LapStarted { .. }))
    );
    assert!(
        events
            .iter()
            .any(|e| matches!(e, TimingEvent::LapCompleted(_)))
    );
}

#[test]
fn circling_across_the_finish_line_gains_nothing() {
    let track = oval();
    let mut path = Vec::new();
    let mut t = 0.0;
    // Ten loops: 10 m before the line, 10 m past it on the left of the road, back behind it on
    // the right (crossing the line backward), and again.
    for _ in 0..10 {
        for (d, lat) in [(-10.0, 3.0), (10.0, 3.0), (10.0, -3.0), (-10.0, -3.0)] {
            path.push((t, at(&track, d, lat)));
            t += 0.5;
        }
    }
    let (timer, _) = drive(&track, &path);
    assert_eq!(timer.laps_completed(), 0);
    assert!(timer.passages() <= 1, "{} passages", timer.passages());
}

#[test]
fn reversing_across_the_line_revokes_it_and_counts_no_lap() {
    let track = oval();
    let mut path = along(&track, -5.0, track.length() - 20.0, 40.0, 0.01, 0.0);
    let t = path.last().unwrap().0;
    // Almost a lap, then over the line forward, back over it in reverse, forward again.
    path.extend(along(
        &track,
        track.length() - 20.0,
        track.length() + 5.0,
        40.0,
        0.01,
        t + 0.01,
    ));
    let t = path.last().unwrap().0;
    path.extend(along(
        &track,
        track.length() + 5.0,
        track.length() - 5.0,
        5.0,
        0.01,
        t + 0.01,
    ));
    let (timer, events) = drive(&track, &path);
    assert_eq!(
        timer.laps_completed(),
        0,
        "a lap completed and reversed over is revoked"
    );
    assert!(
        events
            .iter()
            .any(|e| matches!(e, TimingEvent::GateRevoked { gate: 0 }))
    );
    // Crossing forward again completes it once, at the new time.
    let mut again = path.clone();
    let t = again.last().unwrap().0;
    again.extend(along(
        &track,
        track.length() - 5.0,
        track.length() + 5.0,
        5.0,
        0.01,
        t + 0.01,
    ));
    let (timer, _) = drive(&track, &again);
    assert_eq!(timer.laps_completed(), 1);
    assert!(timer.best_lap().unwrap().time > t);
}

#[test]
fn a_shortcut_that_skips_a_gate_does_not_count() {
    let track = oval();
    let gate = track.gates()[3].distance;
    let mut path = along(&track, -5.0, gate - 20.0, 40.0, 0.01, 0.0);
    // Jump past gate 3 outside its reach (40 m to the side), then rejoin the road.
    let t = path.last().unwrap().0;
    path.push((t + 0.5, at(&track, gate - 10.0, 40.0)));
    path.push((t + 1.0, at(&track, gate + 10.0, 40.0)));
    path.extend(along(
        &track,
        gate + 20.0,
        track.length() + 30.0,
        40.0,
        0.01,
        t + 1.5,
    ));
    let (timer, _) = drive(&track, &path);
    assert_eq!(timer.laps_completed(), 0);
    assert_eq!(timer.next_gate(), 3, "the timer still waits for gate 3");
}

#[test]
fn a_crossing_between_steps_at_top_speed_is_found_and_timed_inside_the_step() {
    let track = oval();
    let gate = &track.gates()[0];
    let dt = 0.02;
    let speed = 85.0; // 306 km/h: 1.7 m per step
    // One step from 1.2 m before the line to 0.5 m past it, 5 m off the centreline.
    let p0 = at(&track, -1.2, 5.0);
    let p1 = at(&track, 0.5, 5.0);
    let mut timer = Timed::new(&track);
    let t0 = 12.34;
    let events = timer.update(&track, &p0, &p1, t0, dt, speed);
    let time = events.into_iter().find_map(|e| match e {
        TimingEvent::GatePassed { gate: 0, time } => Some(time),
        _ => None,
    });
    let expected = t0 + dt * 1.2 / 1.7;
    let time = time.expect("the crossing is found");
    assert!((time - expected).abs() < 1e-6, "{time} vs {expected}");
    assert!(
        ((time - t0) / dt).fract().abs() > 0.1,
        "the time is not a multiple of the step"
    );
    let _ = gate;
}

#[test]
fn a_gate_counts_anywhere_between_the_walls_and_not_beyond() {
    let track = oval();
    let half = track.gates()[0].half_width;
    for (lateral, counts) in [
        (0.0, true),
        (half - 0.3, true),
        (-(half - 0.3), true),
        (half + 3.0, false),
    ] {
        let mut timer = Timed::new(&track);
        timer.update(
            &track,
            &at(&track, -1.0, lateral),
            &at(&track, 1.0, lateral),
            0.0,
            0.05,
            40.0,
        );
        assert_eq!(timer.passages() == 1, counts, "lateral {lateral}");
    }
}

#[test]
fn driving_backward_is_flagged_as_wrong_way() {
    let track = oval();
    let mut timer = Timed::new(&track);
    for k in 0..150 {
        let d = 100.0 - k as f64 * 0.1;
        timer.update(
            &track,
            &at(&track, d, 0.0),
            &at(&track, d - 0.1, 0.0),
            k as f64 * 0.01,
            0.01,
            -10.0,
        );
    }
    assert!(timer.wrong_way());
    timer.update(
        &track,
        &at(&track, 80.0, 0.0),
        &at(&track, 80.2, 0.0),
        2.0,
        0.01,
        20.0,
    );
    assert!(!timer.wrong_way());
}
