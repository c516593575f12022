//! What the telemetry tests share: the track, recording a race, and rewriting a recording with
//! the mcap crate's writer.

#![allow(dead_code)] // each test file uses some of these

use std::io::Cursor;

use carsim_core::CarParams;
use carsim_race::{PlayerDriver, Race, RaceConfig, drivers::ControlsScript};
use carsim_telemetry::{CarStateMessage, RecordFormat, Recorder, RecordingMeta};

pub const TRACK: &str = "oval";

pub fn track_text() -> &'static str {
    carsim_world::track::BUNDLED_TRACKS
        .iter()
        .find(|(n, _)| *n == TRACK)
        .unwrap()
        .1
}

pub fn meta(config: &RaceConfig, mode: &str) -> RecordingMeta {
    let params = CarParams::boxster_s();
    RecordingMeta::new(
        mode,
        "Oval",
        track_text(),
        &params,
        &params.to_toml_string(),
        config,
    )
}

/// A 1-lap race of the player driven by the controls script `csv` (time,throttle,brake,steer)
/// against two AI cars, stopped after `seconds`.
pub fn scripted_race(csv: &str, seconds: f64) -> RaceConfig {
    let script = ControlsScript::parse(csv, "s.csv").unwrap();
    RaceConfig::default()
        .with_laps(1)
        .with_opponents(2)
        .with_player(PlayerDriver::Script(script.into()))
        .with_time_limit(Some(seconds))
}

/// Records a race; returns the file bytes and every live state (per car) for comparison.
pub fn record(config: RaceConfig) -> (Vec<u8>, Vec<Vec<CarStateMessage>>, u64) {
    record_as(config.clone(), &config)
}

/// Records a race with its per-step channels in `format`.
pub fn record_in(
    config: RaceConfig,
    format: RecordFormat,
) -> (Vec<u8>, Vec<Vec<CarStateMessage>>, u64) {
    record_claiming(config.clone(), &config, format)
}

/// Records a race whose metadata claim the set-up `claimed`.
pub fn record_as(
    config: RaceConfig,
    claimed: &RaceConfig,
) -> (Vec<u8>, Vec<Vec<CarStateMessage>>, u64) {
    record_claiming(config, claimed, RecordFormat::Protobuf)
}

fn record_claiming(
    config: RaceConfig,
    claimed: &RaceConfig,
    format: RecordFormat,
) -> (Vec<u8>, Vec<Vec<CarStateMessage>>, u64) {
    let track = carsim_world::bundled_track(TRACK).unwrap();
    let params = CarParams::boxster_s();
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let out = Cursor::new(Vec::new());
    let mut recorder = Recorder::new(
        out,
        "test.mcap",
        &meta(claimed, "race"),
        track_text(),
        &params.to_toml_string(),
        &race,
        format,
    )
    .unwrap();
    let mut live = vec![Vec::new(); race.world().cars().len()];
    let mut last = 0;
    while race.phase() != carsim_race::Phase::Finished {
        race.step();
        recorder.record(&race).unwrap();
        if race.steps() > last {
            last = race.steps();
            for (car, states) in race.world().car_ids().zip(live.iter_mut()) {
                states.push(CarStateMessage::of(&race, car));
            }
        }
    }
    let out = recorder.finish(&race.results()).unwrap();
    (out.into_inner(), live, race.steps())
}

/// A recording rewritten by the mcap crate's writer with `compression`, every channel declared
/// first (as carsim does), and the messages of `last_topic`, if given, moved to the end.
pub fn rewritten(
    bytes: &[u8],
    compression: Option<mcap::Compression>,
    last_topic: Option<&str>,
) -> Vec<u8> {
    edited(bytes, compression, last_topic, |_, _, _| {})
}

/// [`rewritten`], each message's data first passed to `edit` with its topic and its index
/// among that topic's messages (0 first).
pub fn edited(
    bytes: &[u8],
    compression: Option<mcap::Compression>,
    last_topic: Option<&str>,
    mut edit: impl FnMut(&str, usize, &mut Vec<u8>),
) -> Vec<u8> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut writer = mcap::WriteOptions::new()
        .compression(compression)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    for index in &summary.metadata_indexes {
        writer
            .write_metadata(&mcap::read::metadata(bytes, index).unwrap())
            .unwrap();
    }
    for index in &summary.attachment_indexes {
        writer
            .attach(&mcap::read::attachment(bytes, index).unwrap())
            .unwrap();
    }
    for channel in summary.channels.values() {
        let schema_id = match &channel.schema {
            Some(schema) => writer
                .add_schema_with_id(schema.id, &schema.name, &schema.encoding, &schema.data)
                .unwrap(),
            None => 0,
        };
        writer
            .add_channel_with_id(
                channel.id,
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .unwrap();
    }
    let mut counts = std::collections::HashMap::<String, usize>::new();
    let messages: Vec<_> = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .map(|mut m| {
            let count = counts.entry(m.channel.topic.clone()).or_default();
            let mut data = m.data.into_owned();
            edit(&m.channel.topic, *count, &mut data);
            *count += 1;
            m.data = data.into();
            m
        })
        .collect();
    let last = |m: &mcap::Message| Some(m.channel.topic.as_str()) == last_topic;
    for message in messages.iter().filter(|m| !last(m)) {
        writer.write(message).unwrap();
    }
    for message in messages.iter().filter(|m| last(m)) {
        writer.write(message).unwrap();
    }
    writer.finish().unwrap();
    writer.into_inner().into_inner()
}
