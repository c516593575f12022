//! What Foxglove's 3D and Log panels get from a recording: the track and the cars as a scene,
//! each car's transform, the events as log lines, each lap's driven line. Decoded with the
//! `foxglove` crate's own types from what the mcap crate's reader reads.

// The expected orientations are computed independently, with the platform's trigonometry.
#![allow(clippy::disallowed_methods)]

use std::collections::BTreeMap;

use carsim_race::RaceConfig;
use carsim_telemetry::{CarStateMessage, RecordFormat, file_format::TRANSFORM_RATE_HZ};
use foxglove::Decode;
use foxglove::schemas::{FrameTransform, Log, PosesInFrame, SceneUpdate};

mod common;

/// A one-lap race of the player's autopilot and one AI car on the oval, recorded: the file,
/// each car's live states, and the number of laps each car completed.
fn recorded() -> (Vec<u8>, Vec<Vec<CarStateMessage>>, Vec<u32>) {
    let config = RaceConfig::default().with_laps(1).with_opponents(1);
    let (bytes, live, _) = common::record_in(config, RecordFormat::Protobuf);
    let laps = live
        .iter()
        .map(|states| states.last().unwrap().lap)
        .collect();
    (bytes, live, laps)
}

/// Each topic's messages: log time and data.
fn by_topic(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let mut topics: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        topics
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    topics
}

#[test]
fn foxglove_panels_get_the_track_the_cars_their_transforms_lines_and_events() {
    let (bytes, live, laps) = recorded();
    let topics = by_topic(&bytes);

    // The scene, once at the start: the track (road, terrain, walls as indexed triangle
    // lists) and each car, locked to its frame.
    let scene = &topics["/scene"];
    assert_eq!(scene.len(), 1);
    assert_eq!(scene[0].0, 0);
    let scene = SceneUpdate::decode(&scene[0].1[..]).unwrap();
    assert_eq!(scene.entities.len(), 1 + 2);
    let track = &scene.entities[0];
    assert_eq!(track.frame_id, "world");
    assert_eq!(track.triangles.len(), 3, "road, terrain, walls");
    for list in &track.triangles {
        assert!(list.points.len() >= 3 && list.indices.len() % 3 == 0);
        assert!(
            list.indices.len() >= list.points.len(),
            "every point is used"
        );
        assert!(
            list.indices
                .iter()
                .all(|&i| (i as usize) < list.points.len())
        );
    }
    for (car, entity) in scene.entities[1..].iter().enumerate() {
        assert_eq!(entity.frame_id, format!("car/{car}"));
        assert!(entity.frame_locked);
        assert_eq!((entity.cubes.len(), entity.cylinders.len()), (3, 4));
    }

    // Transforms: every third step at 100 Hz, at the recorded state's position exactly, and
    // turned so that the car's x axis points along its recorded heading and pitch.
    let every = (1.0 / (TRANSFORM_RATE_HZ * 0.01)).round() as usize;
    assert_eq!(every, 3);
    let transforms: Vec<FrameTransform> = topics["/tf"]
        .iter()
        .map(|(_, data)| FrameTransform::decode(&data[..]).unwrap())
        .collect();
    let steps = live[0].len();
    assert_eq!(transforms.len(), 2 * steps.div_ceil(every));
    for (k, tf) in transforms.iter().enumerate() {
        let (car, step) = (k % 2, k / 2 * every);
        let state = &live[car][step];
        assert_eq!(tf.parent_frame_id, "world");
        assert_eq!(tf.child_frame_id, format!("car/{car}"));
        let t = tf.translation.unwrap();
        assert_eq!((t.x, t.y, t.z), (state.x, state.y, state.z), "step {step}");
        let q = tf.rotation.unwrap();
        // x̂ rotated by q: the first column of q's rotation matrix.
        let forward = [
            1.0 - 2.0 * (q.y * q.y + q.z * q.z),
            2.0 * (q.x * q.y + q.w * q.z),
            2.0 * (q.x * q.z - q.w * q.y),
        ];
        let expected = [
            state.heading.cos() * state.pitch.cos(),
            state.heading.sin() * state.pitch.cos(),
            state.pitch.sin(),
        ];
        for (a, b) in forward.iter().zip(expected) {
            assert!(
                (a - b).abs() < 1e-9,
                "step {step}: {forward:?} vs {expected:?}"
            );
        }
    }

    // The log: one line per event, at the event's time, in words.
    let events = &topics["/events"];
    let log: Vec<(u64, Log)> = topics["/log"]
        .iter()
        .map(|(t, data)| (*t, Log::decode(&data[..]).unwrap()))
        .collect();
    assert_eq!(log.len(), events.len());
    for ((t, line), (event_time, _)) in log.iter().zip(events) {
        assert_eq!(t, event_time);
        assert_eq!(line.name, "carsim");
        assert!(!line.message.is_empty());
    }
    assert!(log.iter().any(|(_, l)| l.message == "GO"));
    let lap_line = log
        .iter()
        .find(|(_, l)| l.message.contains("completed lap 1 in"))
        .expect("a lap's line");
    assert!(
        lap_line.1.message.starts_with("car "),
        "{}",
        lap_line.1.message
    );

    // Driven lines: one per completed lap, and one for the lap under way at the end; each a
    // run of poses a few metres apart, ending where the next begins.
    for (car, &laps) in laps.iter().enumerate() {
        let lines: Vec<PosesInFrame> = topics[&format!("/car/{car}/line")]
            .iter()
            .map(|(_, data)| PosesInFrame::decode(&data[..]).unwrap())
            .collect();
        assert!(
            lines.len() == laps as usize || lines.len() == laps as usize + 1,
            "car {car}: {} lines for {laps} laps",
            lines.len()
        );
        for line in &lines {
            assert_eq!(line.frame_id, "world");
            assert!(line.poses.len() > 10, "car {car}");
            for pair in line.poses.windows(2) {
                let (a, b) = (pair[0].position.unwrap(), pair[1].position.unwrap());
                let gap = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                // 3 steps of 10 ms at under 100 m/s.
                assert!(gap < 3.0, "car {car}: a gap of {gap} m in its line");
            }
        }
        for pair in lines.windows(2) {
            assert_eq!(pair[0].poses.last(), pair[1].poses.first());
        }
    }
}
