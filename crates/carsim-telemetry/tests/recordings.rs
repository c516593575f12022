//! Recording races to MCAP and reading them back, verifying replays, ghosts, plots, and
//! refusing bad files.

use std::io::Cursor;

use carsim_core::CarParams;
use carsim_race::{PlayerDriver, Race, RaceConfig, Trial};
use carsim_telemetry::{CarStateMessage, EventMessage, InputMessage};
use carsim_telemetry::{Recorder, Recording, RecordingMeta, Verdict, verify, verify_file};

mod common;

use carsim_telemetry::RecordFormat;
use common::{TRACK, meta, record, record_as, record_in, rewritten, scripted_race, track_text};

fn scripted() -> RaceConfig {
    scripted_race(
        "time,throttle,brake,steer\n0,1,0,0\n2,0.6,0,0.05\n4,0,1,0\n6,1,0,-0.05\n",
        20.0,
    )
}

#[test]
fn a_recording_reads_back_exactly_with_a_schema_per_channel() {
    for format in RecordFormat::ALL {
        reads_back_exactly_with_a_schema_per_channel(format);
    }
}

fn reads_back_exactly_with_a_schema_per_channel(format: RecordFormat) {
    let (bytes, live, steps) = record_in(scripted(), format);
    let rec = Recording::parse(&bytes, "test.mcap").unwrap();
    // Every carsim channel has a schema: the states and inputs in `format` (a JSON Schema
    // that is itself valid JSON describing an object, or carsim's protobuf descriptor), the
    // events a JSON Schema; Foxglove's channels (a scene, transforms, a log and a line per
    // car) have protobuf ones.
    let carsim: Vec<_> = rec
        .channels
        .iter()
        .filter(|c| !c.0.starts_with("/scene") && c.0 != "/tf" && c.0 != "/log")
        .filter(|c| !c.0.ends_with("/line"))
        .collect();
    assert_eq!(
        carsim.len(),
        3 + 1 + 1,
        "3 state channels, 1 inputs, 1 events"
    );
    assert_eq!(rec.channels.len(), 5 + 3 + 3);
    for (topic, name, encoding, _) in rec.channels.iter().filter(|c| !carsim.contains(c)) {
        assert_eq!(encoding, "protobuf", "{topic}");
        assert!(name.starts_with("foxglove."), "{topic}: {name}");
    }
    let (json, protobuf): (Vec<_>, Vec<_>) = carsim
        .into_iter()
        .partition(|c| c.0 == "/events" || format == RecordFormat::Json);
    assert_eq!(
        protobuf.len(),
        if format == RecordFormat::Json { 0 } else { 4 }
    );
    for (topic, name, encoding, _) in protobuf {
        assert_eq!(encoding, "protobuf", "{topic}");
        let expected = if topic.ends_with("/state") {
            "carsim.CarState"
        } else {
            "carsim.Inputs"
        };
        assert_eq!(name, expected, "{topic}");
    }
    for (topic, name, encoding, schema) in json {
        assert_eq!(encoding, "jsonschema", "{topic}");
        let schema: serde_json::Value =
            serde_json::from_str(schema).unwrap_or_else(|e| panic!("{topic}: {name}: {e}"));
        assert_eq!(schema["type"], "object");
        assert!(
            schema["properties"]
                .as_object()
                .is_some_and(|p| !p.is_empty())
        );
    }
    // Message counts: one state per car per step, one input per step for the scripted player.
    assert_eq!(rec.states.len(), 3);
    for states in &rec.states {
        assert_eq!(states.len() as u64, steps);
    }
    assert_eq!(rec.inputs[0].as_ref().map(Vec::len), Some(steps as usize));
    assert!(
        rec.inputs[1].is_none() && rec.inputs[2].is_none(),
        "AI inputs are not recorded"
    );
    // Values read back equal the live values exactly (f64 round-trips).
    assert_eq!(rec.states, live);
    assert!(rec.events.iter().any(|e| matches!(e, EventMessage::Go)));
    assert!(
        rec.events
            .iter()
            .any(|e| matches!(e, EventMessage::Shift { .. }))
    );
    assert!(matches!(
        rec.events.last(),
        Some(EventMessage::RaceFinished { .. })
    ));
    // Per car-minute of racing, without the scene, which is written once (the track's
    // meshes for Foxglove: about 0.5 MB before compression for the oval).
    let scene: usize = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/scene")
        .map(|m| m.data.len())
        .sum();
    assert!(scene > 0);
    let bytes_per_car_minute =
        bytes.len().saturating_sub(scene) as f64 / (3.0 * steps as f64 * 0.01 / 60.0);
    eprintln!(
        "{format}: {} bytes ({scene} of them the scene, uncompressed) for {steps} steps × 3 \
         cars: {:.0} kB per car-minute besides the scene",
        bytes.len(),
        bytes_per_car_minute / 1000.0
    );
    // The states at every step (≈ 1.8 MB a car-minute at zstd's fastest level in JSON, less
    // in protobuf) and Foxglove's transforms at 30 Hz (≈ 6 % more).
    assert!(bytes_per_car_minute < 2.2e6);
}

#[test]
fn a_fresh_recording_verifies_bit_for_bit() {
    let (bytes, _, steps) = record(RaceConfig::default().with_laps(1));
    let rec = Recording::parse(&bytes, "test.mcap").unwrap();
    match verify(&rec).unwrap() {
        Verdict::Verified {
            steps: s,
            cars,
            laps,
            finished,
        } => {
            assert!(finished);
            assert_eq!((s, cars), (steps, 4));
            assert!(laps >= 4, "every car's lap time was compared");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn altered_inputs_fail_at_the_step_they_change() {
    let (bytes, _, _) = record(scripted());
    let mut rec = Recording::parse(&bytes, "test.mcap").unwrap();
    assert!(matches!(verify(&rec).unwrap(), Verdict::Verified { .. }));
    let k = 700;
    rec.inputs[0].as_mut().unwrap()[k].controls.steer += 0.2;
    match verify(&rec).unwrap() {
        Verdict::Mismatch { step, detail } => {
            assert_eq!(step, k as u64 + 1, "{detail}");
            assert!(detail.starts_with("car 0 (Player)"), "{detail}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_edited_lap_time_fails_verification() {
    let (bytes, _, _) = record(RaceConfig::default().with_laps(1).with_opponents(1));
    let mut rec = Recording::parse(&bytes, "test.mcap").unwrap();
    let lap = rec.events.iter_mut().find_map(|e| match e {
        EventMessage::LapCompleted { lap_time, .. } => Some(lap_time),
        _ => None,
    });
    *lap.expect("a lap was completed") -= 1.0;
    match verify(&rec).unwrap() {
        Verdict::Mismatch { detail, .. } => assert!(detail.contains("lap_completed"), "{detail}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_recording_from_another_physics_version_is_reported_as_such() {
    let (bytes, _, _) = record(RaceConfig::default().with_laps(1).with_opponents(0));
    let mut rec = Recording::parse(&bytes, "test.mcap").unwrap();
    rec.meta.physics_version += 1;
    assert_eq!(
        verify(&rec).unwrap(),
        Verdict::OtherPhysicsVersion {
            recorded: carsim_race::PHYSICS_VERSION + 1,
            current: carsim_race::PHYSICS_VERSION
        }
    );
}

#[test]
fn a_ghost_follows_the_recorded_positions_exactly() {
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let mut first = Trial::new(
        track.clone(),
        CarParams::boxster_s(),
        PlayerDriver::Autopilot { skill: 0.7 },
        3,
        0.01,
        2,
        None,
    )
    .unwrap();
    let (mut inputs, mut positions) = (Vec::new(), Vec::new());
    while !first.finished() {
        first.step();
        let race = first.race();
        inputs.push(race.last_inputs()[0]);
        positions.push(race.world().car(race.player()).unwrap().pose().position);
    }
    let best_end = first.results().best_lap_end_step.expect("a best lap") as usize;
    inputs.truncate(best_end);
    // Race a faster autopilot against the ghost of the best lap.
    let mut second = Trial::new(
        track,
        CarParams::boxster_s(),
        PlayerDriver::Autopilot { skill: 0.9 },
        4,
        0.01,
        2,
        Some(inputs.into()),
    )
    .unwrap();
    let mut k = 0;
    while !second.finished() && k < best_end {
        second.step();
        let ghost = second.race().world().cars()[1].pose().position;
        assert_eq!(
            ghost, positions[k],
            "the ghost left the recorded line at step {k}"
        );
        k += 1;
    }
    // It matched at every step until the recording ran out or the faster player finished.
    assert_eq!(k as u64, (best_end as u64).min(second.race().steps()));
    assert!(
        k > best_end / 2,
        "the ghost was followed for most of its recording ({k} of {best_end} steps)"
    );
    let results = second.results();
    assert!(
        results.ghost_best_lap.is_some(),
        "the ghost's lap is timed too"
    );
}

#[test]
#[cfg(feature = "plot")] // the workspace's test run has it (the CLI turns it on)
fn the_plot_is_drawn_and_not_blank() {
    let (bytes, _, _) = record(RaceConfig::default().with_laps(1).with_opponents(1));
    let rec = Recording::parse(&bytes, "test.mcap").unwrap();
    let out = std::env::temp_dir().join(format!("carsim-plot-{}.png", std::process::id()));
    carsim_telemetry::plot::plot(&rec, 0, &out).unwrap();
    let image = image::open(&out).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), carsim_telemetry::plot::PLOT_SIZE);
    let pixels: Vec<[u8; 3]> = image.pixels().map(|p| p.0).collect();
    let inked =
        pixels.iter().filter(|p| **p != [255, 255, 255]).count() as f64 / pixels.len() as f64;
    let mut colours: Vec<[u8; 3]> = pixels.clone();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        inked > 0.03,
        "only {:.1} % of the plot is drawn",
        inked * 100.0
    );
    assert!(
        colours.len() > 50,
        "only {} colours: lines and the speed colouring are missing",
        colours.len()
    );
    // The speed-coloured line uses both ends of the scale: some blue-ish and some red-ish pixels.
    assert!(
        pixels.iter().any(|p| p[2] > 200 && p[0] < 100),
        "no slow (blue) segment"
    );
    assert!(
        pixels
            .iter()
            .any(|p| p[0] > 200 && p[2] < 100 && p[1] < 120),
        "no fast (red) segment"
    );
    std::fs::remove_file(&out).ok();
}

#[test]
fn a_recording_streamed_from_its_file_verifies_and_a_killed_one_verifies_up_to_its_cut() {
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path();
    // A scripted player: its recorded inputs are fed to the race as the file is read.
    let (bytes, _, steps) = record(scripted());
    let whole = dir.join("whole.mcap");
    std::fs::write(&whole, &bytes).unwrap();
    match verify_file(&whole).unwrap() {
        (
            Verdict::Verified {
                steps: s, finished, ..
            },
            None,
        ) => {
            assert_eq!(s, steps);
            assert!(finished);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        verify_file(&whole).unwrap().0,
        verify(&Recording::load(&whole).unwrap()).unwrap(),
        "streamed and in memory agree"
    );
    // A session killed while recording: the complete chunks verify.
    let killed = dir.join("killed.mcap");
    std::fs::write(&killed, &bytes[..bytes.len() * 6 / 10]).unwrap();
    match verify_file(&killed).unwrap() {
        (
            Verdict::Verified {
                steps: s, finished, ..
            },
            Some(warning),
        ) => {
            assert!(s > 0 && s < steps, "{s} of {steps}");
            assert!(!finished);
            assert!(warning.contains("cut off"), "{warning}");
        }
        other => panic!("{other:?}"),
    }
    // A recording whose metadata claim another seed does not verify.
    let (bytes, _, _) = record_as(scripted(), &scripted().with_seed(99));
    let other = dir.join("other-seed.mcap");
    std::fs::write(&other, &bytes).unwrap();
    assert!(matches!(
        verify_file(&other).unwrap().0,
        Verdict::Mismatch { .. }
    ));
}

#[test]
fn truncated_corrupt_and_random_files_give_errors_not_panics() {
    let (bytes, _, _) = record(
        RaceConfig::default()
            .with_laps(1)
            .with_opponents(0)
            .with_time_limit(Some(5.0)),
    );
    let whole = Recording::parse(&bytes, "whole.mcap").unwrap();
    assert_eq!(whole.cut_off, None);
    let mut readable = 0;
    for k in 0..200 {
        let cut = bytes.len() * k / 200;
        // A file cut after its first chunks is read up to the cut, with a warning; one cut
        // before them is refused, naming the file.
        match Recording::parse(&bytes[..cut], "cut.mcap") {
            Ok(rec) => {
                let warning = rec.cut_off.as_deref().expect("a cut file says so");
                assert!(warning.contains("cut off"), "{warning}");
                for (part, all) in rec.states.iter().zip(&whole.states) {
                    assert_eq!(part[..], all[..part.len()], "the part read is the start");
                }
                readable += 1;
            }
            Err(err) => assert!(err.to_string().starts_with("cut.mcap: "), "{err}"),
        }
    }
    assert!(readable > 0, "no cut file was readable");
    let mut state = 0x1234_5678_9ABC_DEF0u64;
    let mut random = |n: usize| -> Vec<u8> {
        (0..n)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state as u8
            })
            .collect()
    };
    for n in [0, 1, 8, 100, 5000] {
        assert!(Recording::parse(&random(n), "random.mcap").is_err());
    }
    // Valid magic around garbage, and single flipped bytes through the file: never a panic.
    let mut framed = b"\x89MCAP0\r\n".to_vec();
    framed.extend(random(4000));
    framed.extend(b"\x89MCAP0\r\n");
    assert!(Recording::parse(&framed, "framed.mcap").is_err());
    for k in (8..bytes.len()).step_by(bytes.len() / 97 + 1) {
        let mut flipped = bytes.clone();
        flipped[k] ^= 0xFF;
        let _ = Recording::parse(&flipped, "flipped.mcap");
    }
}

#[test]
fn the_fast_state_encoder_writes_exactly_what_serde_writes() {
    let (bytes, live, _) = record(
        RaceConfig::default()
            .with_laps(1)
            .with_opponents(1)
            .with_time_limit(Some(20.0)),
    );
    assert!(!bytes.is_empty());
    let mut odd = live[1][100].clone();
    odd.rubber_band = None;
    odd.lateral_slip = -6.066621959638076e-19;
    odd.speed = f64::MIN_POSITIVE;
    for state in live
        .iter()
        .flatten()
        .step_by(97)
        .chain(std::iter::once(&odd))
    {
        let mut fast = Vec::new();
        state.write_json(&mut fast);
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            serde_json::to_string(state).unwrap()
        );
    }
    let inputs = [
        InputMessage {
            step: 0,
            throttle: 1.0,
            brake: 0.0,
            steer: -0.1234567890123456,
            shift_up: true,
            shift_down: false,
            reset: false,
            analog: true,
        },
        InputMessage {
            step: u64::MAX,
            throttle: 5e-324,
            brake: 0.30000000000000004,
            steer: -0.0,
            shift_up: false,
            shift_down: true,
            reset: true,
            analog: false,
        },
    ];
    for input in inputs {
        let mut fast = b"prefix".to_vec();
        input.write_json(&mut fast);
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            format!("prefix{}", serde_json::to_string(&input).unwrap())
        );
    }
}

#[test]
fn the_mcap_crates_readers_accept_every_index_and_checksum() {
    // In JSON, decoded here by serde (tests/protobuf.rs decodes protobuf ones with prost).
    let (bytes, live, steps) = record_in(scripted(), RecordFormat::Json);
    // Every message, through the mcap crate's own stream reader with chunk CRCs checked.
    let options = mcap::read::Options::ValidateChunkCrcs.into();
    let messages: Vec<_> = mcap::MessageStream::new_with_options(&bytes, options)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let states: Vec<_> = messages
        .iter()
        .filter(|m| m.channel.topic == "/car/1/state")
        .map(|m| serde_json::from_slice::<CarStateMessage>(&m.data).unwrap())
        .collect();
    assert_eq!(states, live[1]);
    for m in &messages {
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        if schema.name.starts_with("foxglove.") {
            assert_eq!(schema.encoding, "protobuf");
            assert_eq!(m.channel.message_encoding, "protobuf");
        } else {
            assert_eq!(schema.encoding, "jsonschema");
            assert_eq!(m.channel.message_encoding, "json");
        }
    }
    // The summary: statistics agree with what was read, per channel too.
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.clone().expect("statistics");
    assert_eq!(stats.message_count, messages.len() as u64);
    assert_eq!(
        stats.channel_count,
        5 + 3 + 3,
        "carsim's, Foxglove's, a line per car"
    );
    assert_eq!(stats.schema_count, 3 + 4);
    assert_eq!(stats.attachment_count, 2);
    assert_eq!(stats.metadata_count, 1);
    assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
    let state_channel = messages
        .iter()
        .find(|m| m.channel.topic == "/car/0/state")
        .unwrap()
        .channel
        .id;
    assert_eq!(stats.channel_message_counts[&state_channel], steps);
    assert_eq!(
        stats.message_start_time,
        messages.iter().map(|m| m.log_time).min().unwrap()
    );
    assert_eq!(
        stats.message_end_time,
        messages.iter().map(|m| m.log_time).max().unwrap()
    );
    // Each chunk's message indexes point at its messages.
    let mut indexed = 0;
    for index in &summary.chunk_indexes {
        let by_channel = summary.read_message_indexes(&bytes, index).unwrap();
        for (channel, entries) in by_channel {
            for entry in entries.iter().step_by(50) {
                let m = summary.seek_message(&bytes, index, entry).unwrap();
                assert_eq!(m.channel.id, channel.id);
                assert_eq!(m.log_time, entry.log_time);
            }
            indexed += entries.len();
        }
    }
    assert_eq!(indexed, messages.len());
    // Attachments and metadata through their indexes.
    let attachment = summary
        .attachment_indexes
        .iter()
        .find(|a| a.name == "track.toml")
        .unwrap();
    let track = mcap::read::attachment(&bytes, attachment).unwrap();
    assert_eq!(&track.data[..], track_text().as_bytes());
    let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(meta.name, "carsim");
    // The data section's CRC (in the data end record) and the summary's (in the footer).
    let footer = mcap::read::footer(&bytes).unwrap();
    let summary_start = footer.summary_start as usize;
    let data_end = summary_start - (1 + 8 + 4);
    assert_eq!(bytes[data_end], 0x0F, "the data end record");
    let data_crc = u32::from_le_bytes(bytes[summary_start - 4..summary_start].try_into().unwrap());
    assert_eq!(data_crc, crc32fast::hash(&bytes[..data_end]));
    let footer_crc_at = bytes.len() - 8 - 4;
    assert_eq!(
        footer.summary_crc,
        crc32fast::hash(&bytes[summary_start..footer_crc_at])
    );
}

#[test]
fn the_same_race_records_to_the_same_bytes() {
    let config = RaceConfig::default()
        .with_laps(1)
        .with_opponents(3)
        .with_time_limit(Some(30.0));
    let (a, _, _) = record(config.clone());
    let (b, _, _) = record(config);
    assert!(a.len() > 100_000);
    assert!(a == b, "two recordings of one race differ");
}

#[test]
fn a_chunk_whose_content_does_not_match_its_crc_is_refused() {
    let (bytes, _, _) = record(scripted());
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = summary.chunk_indexes[0].chunk_start_offset as usize;
    // opcode, record length, start and end times, uncompressed size: then the CRC.
    let crc_at = chunk + 1 + 8 + 8 + 8 + 8;
    let mut bad = bytes.clone();
    bad[crc_at] ^= 0x01;
    let err = Recording::parse(&bad, "bad-crc.mcap")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad-crc.mcap") && err.contains("CRC"),
        "unexpected error: {err}"
    );
    Recording::parse(&bytes, "good.mcap").unwrap();
}

/// A sink that fails once `limit` bytes have been written, like a full disk.
struct FullDisk {
    written: usize,
    limit: usize,
}

impl std::io::Write for FullDisk {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.written + buf.len() > self.limit {
            return Err(std::io::Error::other("no space left on device"));
        }
        self.written += buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_full_disk_stops_the_recording_with_an_error_not_a_hang() {
    let config = RaceConfig::default()
        .with_laps(1)
        .with_opponents(3)
        .with_time_limit(Some(40.0));
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let params = CarParams::boxster_s();
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let sink = FullDisk {
        written: 0,
        limit: 300_000,
    };
    let mut recorder = Recorder::new(
        sink,
        "full.mcap",
        &meta(&config, "race"),
        track_text(),
        &params.to_toml_string(),
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    let mut failure = None;
    while race.phase() != carsim_race::Phase::Finished {
        race.step();
        if let Err(e) = recorder.record(&race) {
            failure = Some(e);
            break;
        }
    }
    let err = match failure {
        Some(e) => e,
        None => recorder.finish(&race.results()).map(|_| ()).unwrap_err(),
    }
    .to_string();
    assert!(
        err.contains("full.mcap") && err.contains("no space left"),
        "unexpected error: {err}"
    );
}

#[test]
fn an_lz4_recording_from_the_mcap_crates_writer_still_reads() {
    let (bytes, live, _) = record(scripted());
    // Rewrite the recording with the mcap crate's writer and LZ4 chunks, as carsim once wrote.
    let lz4 = rewritten(&bytes, Some(mcap::Compression::Lz4), None);
    assert!(
        mcap::read::LinearReader::new(&lz4)
            .unwrap()
            .any(|r| matches!(r, Ok(mcap::records::Record::Chunk { header, .. }) if header.compression == "lz4")),
        "the rewrite has LZ4 chunks"
    );
    let rec = Recording::parse(&lz4, "lz4.mcap").unwrap();
    assert_eq!(rec.states, live);
    assert!(matches!(verify(&rec), Ok(Verdict::Verified { .. })));
}

/// A session driven from outside (as `carsim play` drives it) and stopped after `frames` race
/// steps, countdown included.
fn stopped_session(frames: u64) -> Vec<u8> {
    let config = RaceConfig::default()
        .with_laps(2)
        .with_player(PlayerDriver::External);
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let params = CarParams::boxster_s();
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let mut recorder = Recorder::new(
        Cursor::new(Vec::new()),
        "test.mcap",
        &meta(&config, "race"),
        track_text(),
        &params.to_toml_string(),
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    for frame in 0..frames {
        // A player's changing hands: throttle on, a weave, a lift.
        let k = frame as f64 * 0.01;
        let controls = carsim_core::Controls {
            throttle: if (k % 5.0) < 4.0 { 1.0 } else { 0.0 },
            steer: 0.1 * carsim_core::math::sin(k * 0.7),
            ..Default::default()
        };
        race.set_controls(race.player(), controls).unwrap();
        race.step();
        recorder.record(&race).unwrap();
    }
    recorder.stop(&race).unwrap().into_inner()
}

#[test]
fn a_session_stopped_mid_race_verifies_up_to_where_it_stopped() {
    // The countdown is 3 s (300 frames) in which the world does not move.
    let bytes = stopped_session(1_000);
    let rec = Recording::parse(&bytes, "stopped.mcap").unwrap();
    assert!(matches!(
        rec.events.last(),
        Some(EventMessage::Stopped { frames: 1_000, .. })
    ));
    match verify(&rec).unwrap() {
        Verdict::Verified {
            steps,
            cars,
            finished,
            ..
        } => {
            assert!(!finished);
            assert_eq!((steps, cars), (700, 4));
        }
        other => panic!("{other:?}"),
    }
    // Stopped during the countdown: nothing moved, and that verifies too.
    let rec = Recording::parse(&stopped_session(120), "early.mcap").unwrap();
    let verdict = verify(&rec).unwrap();
    assert!(
        matches!(
            verdict,
            Verdict::Verified {
                steps: 0,
                finished: false,
                ..
            }
        ),
        "{verdict:?}"
    );
}

#[test]
fn a_stopped_session_with_an_altered_input_does_not_verify() {
    let bytes = stopped_session(900);
    let mut rec = Recording::parse(&bytes, "stopped.mcap").unwrap();
    let inputs = rec.inputs[0].as_mut().unwrap();
    inputs[450].controls.steer += 0.01;
    match verify(&rec).unwrap() {
        Verdict::Mismatch { step, .. } => assert_eq!(step, 451),
        other => panic!("{other:?}"),
    }
}

/// A ghost whose inputs no driver could give (throttle 5, steering 9) is refused by name and
/// step, as a controls script would be; a sane one reads back as written.
#[test]
fn ghosts_with_impossible_inputs_are_refused() {
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path();
    let config = RaceConfig::default().with_opponents(0);
    let meta = meta(&config, "ghost");
    let car = CarParams::boxster_s().to_toml_string();
    let mut inputs: Vec<carsim_world::CarInput> = (0..10)
        .map(|_| carsim_core::Controls::full_throttle().into())
        .collect();
    let good = dir.join("good.mcap");
    carsim_telemetry::ghost::write_ghost(&good, &meta, track_text(), &car, &inputs).unwrap();
    assert_eq!(
        carsim_telemetry::ghost::read_ghost(&good).unwrap().1,
        inputs
    );
    for (step, throttle, steer) in [(3, 5.0, 0.0), (7, 1.0, 9.0), (0, f64::NAN, 0.0)] {
        let mut bad = inputs.clone();
        bad[step].controls.throttle = throttle;
        bad[step].controls.steer = steer;
        let path = dir.join(format!("bad-{step}.mcap"));
        // Refused when written…
        let err = carsim_telemetry::ghost::write_ghost(&path, &meta, track_text(), &car, &bad)
            .unwrap_err()
            .to_string();
        assert!(err.contains(&format!("step {step}")), "{err}");
        assert!(!path.exists());
    }
    // …and when read from a file made by other means: a recorded race whose player was fed
    // throttle 5 from outside (the shaping clamps it; the recording keeps what was given).
    let config = RaceConfig::default()
        .with_opponents(0)
        .with_player(PlayerDriver::External);
    let mut race = Race::new(
        carsim_world::Track::from_toml_str(track_text(), "oval").unwrap(),
        CarParams::boxster_s(),
        config.clone(),
    )
    .unwrap();
    let path = dir.join("fed.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut recorder = Recorder::new(
        file,
        "fed.mcap",
        &meta,
        track_text(),
        &car,
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    let mut controls = carsim_core::Controls::full_throttle();
    controls.throttle = 5.0;
    race.set_controls(race.player(), controls).unwrap();
    for _ in 0..320 {
        race.step();
        recorder.record(&race).unwrap();
    }
    let mut file = recorder.stop(&race).unwrap();
    std::io::Write::flush(&mut file).unwrap();
    drop(file);
    let err = carsim_telemetry::ghost::read_ghost(&path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("fed.mcap") && err.contains("step 0"), "{err}");
    inputs.clear();
}

/// A recording of a short race whose metadata are altered by `alter` before writing.
fn recorded_with_meta(alter: impl Fn(&mut RecordingMeta)) -> Vec<u8> {
    let config = RaceConfig::default()
        .with_laps(1)
        .with_opponents(0)
        .with_time_limit(Some(2.0));
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let params = CarParams::boxster_s();
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let mut m = meta(&config, "race");
    alter(&mut m);
    let mut recorder = Recorder::new(
        Cursor::new(Vec::new()),
        "crafted.mcap",
        &m,
        track_text(),
        &params.to_toml_string(),
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    while race.phase() != carsim_race::Phase::Finished {
        race.step();
        recorder.record(&race).unwrap();
    }
    recorder.finish(&race.results()).unwrap().into_inner()
}

#[test]
fn impossible_metadata_are_refused_before_any_loop_runs_on_them() {
    type Alter = Box<dyn Fn(&mut RecordingMeta)>;
    let cases: Vec<(&str, Alter)> = vec![
        ("dt is 1e-300 s", Box::new(|m| m.dt = 1e-300)),
        ("dt is 0 s", Box::new(|m| m.dt = 0.0)),
        ("dt is 1e300 s", Box::new(|m| m.dt = 1e300)),
        (
            "countdown",
            Box::new(|m| m.config.as_mut().unwrap().countdown = 1e300),
        ),
        (
            "but the race set-up's",
            Box::new(|m| m.config.as_mut().unwrap().dt = 0.02),
        ),
    ];
    for (said, alter) in cases {
        let bytes = recorded_with_meta(alter);
        let err = Recording::parse(&bytes, "crafted.mcap").expect_err(said);
        let message = err.to_string();
        assert!(
            message.starts_with("crafted.mcap: ") && message.contains(said),
            "{message}"
        );
        assert!(message.len() < 300, "numbers are shortened: {message}");
    }
    // Unaltered, the same recording reads.
    Recording::parse(&recorded_with_meta(|_| {}), "fine.mcap").unwrap();
}

#[test]
fn a_state_no_car_could_have_is_named() {
    let (bytes, _, _) = record(scripted());
    let rec = Recording::parse(&bytes, "s.mcap").unwrap();
    let mut state = rec.states[0][10].clone();
    assert_eq!(state.implausible(), None);
    state.speed = 1e308;
    assert_eq!(state.implausible(), Some(("speed", 1e308)));
    state.speed = 10.0;
    state.x = f64::NAN;
    assert!(matches!(state.implausible(), Some(("x", v)) if v.is_nan()));
}

/// The records of an MCAP file after its magic: (opcode, start, end) byte ranges.
fn mcap_records(bytes: &[u8]) -> Vec<(u8, usize, usize)> {
    let mut records = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let length = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        let end = at + 9 + length;
        if end > bytes.len() {
            break;
        }
        records.push((bytes[at], at, end));
        at = end;
    }
    records
}

#[test]
fn compression_bombs_are_refused_before_they_cost_memory() {
    const CHUNK: u8 = 0x06;
    let (bytes, _, _) = record(RaceConfig::default().with_laps(1).with_opponents(0));
    let records = mcap_records(&bytes);
    // The largest chunk full of states (the first holds the set-up and the scene).
    let (_, start, end) = *records
        .iter()
        .filter(|r| r.0 == CHUNK)
        .skip(1)
        .max_by_key(|r| r.2 - r.1)
        .expect("a recording has chunks");
    let first_chunk = records.iter().find(|r| r.0 == CHUNK).unwrap().1;
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path();

    // A crafted bomb: one well-compressed chunk repeated 300 times (672 KB that claimed
    // 5.6 M steps and took 1.2 GB to replay). The copies repeat steps already read, so the
    // file is refused as soon as the second copy is read; verifying it stops at its first
    // step, which is not the race's.
    let mut bomb = bytes[..first_chunk].to_vec();
    for _ in 0..300 {
        bomb.extend_from_slice(&bytes[start..end]);
    }
    let path = dir.join("bomb.mcap");
    std::fs::write(&path, &bomb).unwrap();
    let refused = |what: &str, result: Result<(), carsim_telemetry::TelemetryError>| {
        let m = result.expect_err(what).to_string();
        assert!(m.starts_with(&path.display().to_string()), "{what}: {m}");
        m
    };
    let m = refused("load", Recording::load(&path).map(|_| ()));
    assert!(m.contains("go back in time"), "{m}");
    refused(
        "summary",
        carsim_telemetry::Summary::load(&path).map(|_| ()),
    );
    assert!(
        !matches!(verify_file(&path), Ok((Verdict::Verified { .. }, _))),
        "the bomb verified"
    );

    // A chunk whose header claims far more than its compressed bytes can hold: refused
    // before a buffer of that size is made.
    let mut claim = bytes.clone();
    // Chunk body: message_start_time u64, message_end_time u64, uncompressed_size u64, …
    let size_at = start + 9 + 16;
    claim[size_at..size_at + 8].copy_from_slice(&(200u64 << 30).to_le_bytes());
    let m = Recording::parse(&claim, "claim.mcap")
        .unwrap_err()
        .to_string();
    assert!(m.contains("claim to expand to 214748364800 bytes"), "{m}");
}

#[test]
fn a_state_that_cannot_be_read_back_is_never_written() {
    // A race restored from a snapshot (from another process, say) whose car has a speed no car
    // could have: the recorder stops with an error naming the car, the step and the value,
    // instead of writing JSON `null` or a number the reader refuses.
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let params = CarParams::boxster_s();
    let config = RaceConfig::default().with_laps(1).with_opponents(0);
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let mut recorder = Recorder::new(
        Cursor::new(Vec::new()),
        "nan.mcap",
        &meta(&config, "race"),
        track_text(),
        &params.to_toml_string(),
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    while race.steps() < 10 {
        race.step();
        recorder.record(&race).unwrap();
    }
    let mut snapshot = serde_json::to_value(race.snapshot()).unwrap();
    let speed = snapshot
        .pointer_mut("/world/cars/0/car/state/speed")
        .expect("the snapshot holds the car's speed");
    *speed = serde_json::json!(1e300);
    race.restore(&serde_json::from_value(snapshot).unwrap())
        .unwrap();
    let mut outcome = Ok(());
    for _ in 0..3 {
        race.step();
        outcome = recorder.record(&race);
        if outcome.is_err() {
            break;
        }
    }
    let m = outcome.expect_err("the state is refused").to_string();
    assert!(
        m.starts_with("nan.mcap: cannot write the recording: car 0's state at step 11 has ")
            && m.ends_with(", which cannot be recorded; the recording stops here"),
        "{m}"
    );
}

#[test]
fn an_empty_or_cut_file_is_called_truncated_not_foreign() {
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path();
    for (bytes, expected) in [
        (
            &b""[..],
            "the file is empty, before a recording's first complete chunk",
        ),
        (&b"\x89MCA"[..], "the file ends after 4 bytes, before"),
        (&b"PK\x03\x04"[..], "not an MCAP recording"),
    ] {
        let path = dir.join("short.mcap");
        std::fs::write(&path, bytes).unwrap();
        let m = Recording::load(&path).unwrap_err().to_string();
        assert!(m.contains(expected), "{m}");
        assert!(m.starts_with(&path.display().to_string()), "{m}");
    }
}

#[test]
fn a_recording_written_out_of_step_order_still_verifies_within_the_memory_bound() {
    // Rewritten with the mcap crate's writer, car 0's states last: verifying its first step
    // holds every other message (about 2 MB here) until car 0's arrive at the end.
    let (bytes, _, steps) = record(scripted());
    let car_0_states = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/car/0/state")
        .count() as u64;
    assert_eq!(car_0_states, steps, "car 0 has a state per step");
    let reordered = rewritten(&bytes, None, Some("/car/0/state"));
    let topics: Vec<String> = mcap::MessageStream::new(&reordered)
        .unwrap()
        .map(|m| m.unwrap().channel.topic.clone())
        .collect();
    let first = topics.iter().position(|t| t == "/car/0/state").unwrap();
    assert!(
        first > 1000 && topics[first..].iter().all(|t| t == "/car/0/state"),
        "car 0's states come last, after {first} other messages"
    );
    let path = std::env::temp_dir().join(format!("carsim-reordered-{}.mcap", std::process::id()));
    std::fs::write(&path, &reordered).unwrap();
    let verdict = verify_file(&path);
    let _ = std::fs::remove_file(&path);
    match verdict.unwrap() {
        (Verdict::Verified { steps: s, .. }, None) => assert_eq!(s, steps),
        other => panic!("{other:?}"),
    }
}
