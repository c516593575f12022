//! `carsim bench`: simulation speed, measured over several runs.

use std::time::Instant;

use anyhow::Result;
use carsim_core::CarParams;
use carsim_core::workload::RollingCar;
use carsim_race::{Race, RaceConfig};
use carsim_telemetry::RecordFormat;
use carsim_world::workload::FollowerField;
use serde::Serialize;

#[derive(Serialize)]
struct Stat {
    name: &'static str,
    unit: &'static str,
    median: f64,
    min: f64,
    max: f64,
}

fn stat(name: &'static str, unit: &'static str, mut values: Vec<f64>) -> Stat {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    let median = if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    };
    Stat {
        name,
        unit,
        median,
        min: values[0],
        max: values[n - 1],
    }
}

/// Steps of the car alone (the workload of `carsim-core`'s benchmark).
fn core_steps_per_second() -> f64 {
    let mut rolling = RollingCar::new();
    let steps = 2_000_000;
    let start = Instant::now();
    for _ in 0..steps {
        rolling.step();
    }
    std::hint::black_box(rolling.car.state());
    steps as f64 / start.elapsed().as_secs_f64()
}

/// Car-steps of four cars in a world on the hill (the workload of `carsim-world`'s benchmark).
fn world_steps_per_second() -> f64 {
    let track = carsim_world::bundled_track("hill").expect("a bundled track");
    let mut field = FollowerField::rolling(track, 4).expect("the hill has four grid slots");
    let steps = 50_000;
    let start = Instant::now();
    for _ in 0..steps {
        field.step();
    }
    (steps * field.cars().len()) as f64 / start.elapsed().as_secs_f64()
}

/// Steps of the tyre model's car alone, rolling round a circle at part throttle as the core's
/// workload does (its substeps are fewest at speed, most just above walking pace).
fn tyre_model_steps_per_second() -> f64 {
    let mut car = carsim_core::drift::DriftCar::new(CarParams::boxster_s()).expect("valid");
    car.set_gear(carsim_core::Gear::Forward(3));
    car.set_velocity(20.0, 0.0);
    let controls = carsim_core::Controls {
        throttle: 0.35,
        steer: 0.1,
        analog: true,
        ..carsim_core::Controls::default()
    };
    let ground = carsim_core::Ground::flat();
    let steps = 200_000;
    let start = Instant::now();
    for _ in 0..steps {
        car.step(0.01, &controls, &ground);
    }
    std::hint::black_box(car.state());
    steps as f64 / start.elapsed().as_secs_f64()
}

/// The default race unrecorded with every car driven by `model`: its real-time factor and the
/// seconds it took.
fn race_of_model(model: carsim_core::CarModel) -> (f64, f64) {
    let track = carsim_world::bundled_track("hill").expect("a bundled track");
    let params = CarParams {
        model,
        ..CarParams::boxster_s()
    };
    let mut race = Race::new(track, params, RaceConfig::default()).expect("valid");
    let start = Instant::now();
    let results = race.run(|_| {});
    let seconds = start.elapsed().as_secs_f64();
    (results.race_time / seconds, seconds)
}

/// The default race unrecorded: its real-time factor and the seconds it took.
fn plain_race() -> (f64, f64) {
    race_of_model(carsim_core::CarModel::Seed)
}

/// A temporary file, removed when dropped.
struct Scratch(std::path::PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The default race recorded in `format` to a temporary file: its real-time factor and the
/// file, or `None` when it could not be written.
fn recorded_race(format: RecordFormat) -> Option<(f64, Scratch)> {
    use carsim_telemetry::{Recorder, RecordingSession};
    let (track, text) = carsim_world::load_track("hill").expect("bundled");
    let params = CarParams::boxster_s();
    let config = RaceConfig::default();
    let mut race = Race::new(track, params.clone(), config.clone()).expect("valid");
    let name = format!("carsim-bench-{}-{format}.mcap", std::process::id());
    let path = Scratch(std::env::temp_dir().join(name));
    let start = Instant::now();
    let file = std::fs::File::create(&path.0).ok()?;
    let session = RecordingSession {
        mode: "race",
        track_name: "Hill Circuit",
        track_text: &text,
        format,
    };
    let mut recorder =
        Recorder::start(std::io::BufWriter::new(file), "bench", &race, session).ok()?;
    while race.phase() != carsim_race::Phase::Finished {
        race.step();
        recorder.record(&race).ok()?;
    }
    recorder.finish(&race.results()).ok()?;
    Some((race.time() / start.elapsed().as_secs_f64(), path))
}

/// Seconds to verify a recording (`replay --verify`: read it and re-simulate it).
fn verify_seconds(path: &std::path::Path) -> f64 {
    let start = Instant::now();
    match carsim_telemetry::verify_file(path) {
        Ok((carsim_telemetry::Verdict::Verified { .. }, _)) => start.elapsed().as_secs_f64(),
        _ => f64::NAN,
    }
}

/// Building the statics of the hill and of the largest circuit, Silverstone (meshes, ground
/// and wall grids), alternately `PAIRS` times: the medians in ms, and the median per metre
/// of the circuit's over the hill's. Alternating keeps a slow spell of the machine from
/// landing on one track only.
fn world_start_up() -> [f64; 3] {
    const PAIRS: usize = 25;
    let tracks = ["hill", "silverstone"]
        .map(|name| carsim_world::bundled_track(name).expect("a bundled track"));
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..PAIRS {
        for (track, times) in tracks.iter().zip(&mut times) {
            let track = track.clone();
            let start = Instant::now();
            std::hint::black_box(carsim_world::TrackStatics::new(track));
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    let [hill, circuit] = times.map(|mut t| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    });
    let per_metre = |ms: f64, track: &carsim_world::Track| ms / track.length();
    [
        hill,
        circuit,
        per_metre(circuit, &tracks[1]) / per_metre(hill, &tracks[0]),
    ]
}

/// Snapshot and restore of a 4-car race one minute in, µs per pair.
fn snapshot_restore_us() -> f64 {
    let track = carsim_world::bundled_track("hill").expect("a bundled track");
    let mut race = Race::new(track, CarParams::boxster_s(), RaceConfig::default()).expect("valid");
    for _ in 0..6000 {
        race.step();
    }
    let pairs = 20_000;
    let start = Instant::now();
    for _ in 0..pairs {
        let snapshot = race.snapshot();
        if race.restore(std::hint::black_box(&snapshot)).is_err() {
            return f64::NAN;
        }
    }
    start.elapsed().as_secs_f64() / pairs as f64 * 1e6
}

/// Runs every measurement `runs` times.
pub fn run(runs: u32, json: bool) -> Result<()> {
    let repeat = |f: fn() -> f64| (0..runs).map(|_| f()).collect::<Vec<_>>();
    // The recording's cost is judged by pairs run back to back, so that a slow spell of this
    // (shared, noisy) machine weighs on both halves of a pair rather than on one measure.
    let mut plain = Vec::new();
    let mut recorded = Vec::new();
    let mut slowdown = Vec::new();
    let mut json_slowdown = Vec::new();
    let mut verify_slowdown = Vec::new();
    let mut sizes = [0u64; 2];
    for _ in 0..runs {
        let (a, plain_seconds) = plain_race();
        let protobuf = recorded_race(RecordFormat::Protobuf);
        let json = recorded_race(RecordFormat::Json);
        let factor = |r: &Option<(f64, Scratch)>| r.as_ref().map_or(f64::NAN, |r| r.0);
        plain.push(a);
        recorded.push(factor(&protobuf));
        slowdown.push(a / factor(&protobuf));
        json_slowdown.push(a / factor(&json));
        for (size, r) in sizes.iter_mut().zip([&protobuf, &json]) {
            if let Some((_, path)) = r {
                *size = std::fs::metadata(&path.0).map_or(0, |m| m.len());
            }
        }
        // The race's own time: its length over its real-time factor.
        if let Some((_, path)) = &protobuf {
            verify_slowdown.push(verify_seconds(&path.0) / plain_seconds);
        }
    }
    let mut stats = vec![
        stat(
            "core car-steps/s (one Car::step: RK4, gearbox, inputs)",
            "steps/s",
            repeat(core_steps_per_second),
        ),
        stat(
            "world car-steps/s (4 cars on the hill: rays, walls, core, autopilot)",
            "steps/s",
            repeat(world_steps_per_second),
        ),
        stat(
            "real-time factor of a 4-car 3-lap race on the hill",
            "×",
            plain,
        ),
        stat(
            "the same race recorded to MCAP (every step, 4 cars; protobuf)",
            "×",
            recorded,
        ),
    ];
    stats.push(stat(
        "slowdown from recording in protobuf (pairs of the two above)",
        "×",
        slowdown,
    ));
    stats.push(stat(
        "slowdown from recording in JSON (--record-format json), same pairs",
        "×",
        json_slowdown,
    ));
    stats.push(stat(
        "replay --verify of the protobuf recording, over the unrecorded race's time",
        "×",
        verify_slowdown,
    ));
    stats.push(stat(
        "size of the recording: protobuf",
        "MB",
        vec![sizes[0] as f64 / 1e6],
    ));
    stats.push(stat(
        "size of the recording: JSON",
        "MB",
        vec![sizes[1] as f64 / 1e6],
    ));
    let start_ups: Vec<[f64; 3]> = (0..runs).map(|_| world_start_up()).collect();
    let start_up = |k: usize| start_ups.iter().map(|s| s[k]).collect::<Vec<_>>();
    stats.push(stat(
        "world start-up: the hill (2.3 km: meshes, ground and wall grids)",
        "ms",
        start_up(0),
    ));
    stats.push(stat(
        "world start-up: Silverstone (5.9 km, the largest circuit)",
        "ms",
        start_up(1),
    ));
    stats.push(stat(
        "world start-up per metre, Silverstone over the hill (alternate builds)",
        "×",
        start_up(2),
    ));
    stats.push(stat(
        "snapshot + restore of a 4-car race",
        "µs",
        repeat(snapshot_restore_us),
    ));
    stats.push(stat(
        "tyre model car-steps/s (one DriftCar::step: RK4 substeps, Pacejka tyres)",
        "steps/s",
        repeat(tyre_model_steps_per_second),
    ));
    stats.push(stat(
        "real-time factor of the same race with the tyre model (--model std)",
        "×",
        repeat(|| race_of_model(carsim_core::CarModel::Std).0),
    ));
    if json {
        crate::json_out::print_list("bench", "benchmarks", &stats)?;
        return Ok(());
    }
    println!(
        "{:<72} {:>12} {:>12} {:>12}",
        format!("benchmark ({runs} runs)"),
        "median",
        "min",
        "max"
    );
    for s in &stats {
        let digits = if s.median < 100.0 { 2 } else { 0 };
        println!(
            "{:<72} {:>12.digits$} {:>12.digits$} {:>12.digits$}  {}",
            s.name, s.median, s.min, s.max, s.unit
        );
    }
    Ok(())
}
