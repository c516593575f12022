//! The protobuf per-step channels: exact round trips, an independent decoder (prost's derive,
//! written here by hand from `proto/carsim.proto`), the same values as a JSON recording, and
//! corrupt messages reported by step.

use std::borrow::Cow;

use carsim_race::RaceConfig;
use carsim_telemetry::{
    CarStateMessage, InputMessage, RecordFormat, Recording, Verdict, verify, verify_file,
};
use prost::Message as _;

mod common;

use common::{edited, record_in, scripted_race};

/// `carsim.CarState` as prost derives it from the `.proto` file.
#[derive(Clone, PartialEq, prost::Message)]
struct ProstCarState {
    #[prost(uint64, tag = "1")]
    step: u64,
    #[prost(double, tag = "2")]
    time: f64,
    #[prost(double, tag = "3")]
    x: f64,
    #[prost(double, tag = "4")]
    y: f64,
    #[prost(double, tag = "5")]
    z: f64,
    #[prost(double, tag = "6")]
    heading: f64,
    #[prost(double, tag = "7")]
    pitch: f64,
    #[prost(double, tag = "8")]
    roll: f64,
    #[prost(double, tag = "9")]
    speed: f64,
    #[prost(double, tag = "10")]
    acceleration: f64,
    #[prost(double, tag = "11")]
    rpm: f64,
    #[prost(sint32, tag = "12")]
    gear: i32,
    #[prost(string, tag = "13")]
    gear_label: String,
    #[prost(double, tag = "14")]
    throttle: f64,
    #[prost(double, tag = "15")]
    brake: f64,
    #[prost(double, tag = "16")]
    steer: f64,
    #[prost(double, tag = "17")]
    wheel_angle: f64,
    #[prost(bool, tag = "18")]
    grounded: bool,
    #[prost(double, tag = "19")]
    lateral_slip: f64,
    #[prost(bool, tag = "20")]
    wheelspin: bool,
    #[prost(uint32, tag = "21")]
    lap: u32,
    #[prost(uint64, tag = "22")]
    gate: u64,
    #[prost(double, tag = "23")]
    distance: f64,
    #[prost(uint64, tag = "24")]
    position: u64,
    #[prost(double, optional, tag = "25")]
    rubber_band: Option<f64>,
    #[prost(double, optional, tag = "26")]
    yaw_rate: Option<f64>,
    #[prost(double, optional, tag = "27")]
    side_slip: Option<f64>,
    #[prost(double, optional, tag = "28")]
    front_slip_angle: Option<f64>,
    #[prost(double, optional, tag = "29")]
    rear_slip_angle: Option<f64>,
    #[prost(double, optional, tag = "30")]
    front_slip_ratio: Option<f64>,
    #[prost(double, optional, tag = "31")]
    rear_slip_ratio: Option<f64>,
    #[prost(double, optional, tag = "32")]
    front_load: Option<f64>,
    #[prost(double, optional, tag = "33")]
    rear_load: Option<f64>,
    #[prost(double, optional, tag = "34")]
    front_longitudinal_force: Option<f64>,
    #[prost(double, optional, tag = "35")]
    rear_longitudinal_force: Option<f64>,
    #[prost(double, optional, tag = "36")]
    front_lateral_force: Option<f64>,
    #[prost(double, optional, tag = "37")]
    rear_lateral_force: Option<f64>,
}

/// `carsim.Inputs` as prost derives it.
#[derive(Clone, PartialEq, prost::Message)]
struct ProstInputs {
    #[prost(uint64, tag = "1")]
    step: u64,
    #[prost(double, tag = "2")]
    throttle: f64,
    #[prost(double, tag = "3")]
    brake: f64,
    #[prost(double, tag = "4")]
    steer: f64,
    #[prost(bool, tag = "5")]
    shift_up: bool,
    #[prost(bool, tag = "6")]
    shift_down: bool,
    #[prost(bool, tag = "7")]
    reset: bool,
    #[prost(bool, tag = "8")]
    analog: bool,
}

/// A reproducible stream of test values, from carsim's own generator.
struct Values(carsim_race::drivers::SplitMix64);

impl Values {
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// A double: often one of the awkward ones (±0, subnormals, the extremes), otherwise any
    /// bit pattern that is a number, or an ordinary value.
    fn float(&mut self) -> f64 {
        const SPECIAL: [f64; 10] = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            1.0,
            0.1,
        ];
        let pick = self.next();
        match pick % 4 {
            0 => SPECIAL[(pick >> 8) as usize % SPECIAL.len()],
            1 => {
                let v = f64::from_bits(self.next());
                if v.is_nan() { 2.5e-310 } else { v }
            }
            _ => (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0,
        }
    }

    fn state(&mut self) -> CarStateMessage {
        let gear = self.next() as i8;
        CarStateMessage {
            step: self.next() >> (self.next() % 64),
            time: self.float(),
            x: self.float(),
            y: self.float(),
            z: self.float(),
            heading: self.float(),
            pitch: self.float(),
            roll: self.float(),
            speed: self.float(),
            acceleration: self.float(),
            rpm: self.float(),
            gear,
            gear_label: match gear {
                -1 => Cow::Borrowed("R"),
                0 => Cow::Borrowed("N"),
                n => Cow::Owned(n.to_string()),
            },
            throttle: self.float(),
            brake: self.float(),
            steer: self.float(),
            wheel_angle: self.float(),
            grounded: self.next().is_multiple_of(2),
            lateral_slip: self.float(),
            wheelspin: self.next().is_multiple_of(2),
            lap: self.next() as u32,
            gate: self.next() as usize >> (self.next() % 64),
            distance: self.float(),
            position: self.next() as usize % 9,
            rubber_band: (!self.next().is_multiple_of(3)).then(|| self.float()),
            yaw_rate: (!self.next().is_multiple_of(3)).then(|| self.float()),
            side_slip: (!self.next().is_multiple_of(3)).then(|| self.float()),
            front_slip_angle: (!self.next().is_multiple_of(3)).then(|| self.float()),
            rear_slip_angle: (!self.next().is_multiple_of(3)).then(|| self.float()),
            front_slip_ratio: (!self.next().is_multiple_of(3)).then(|| self.float()),
            rear_slip_ratio: (!self.next().is_multiple_of(3)).then(|| self.float()),
            front_load: (!self.next().is_multiple_of(3)).then(|| self.float()),
            rear_load: (!self.next().is_multiple_of(3)).then(|| self.float()),
            front_longitudinal_force: (!self.next().is_multiple_of(3)).then(|| self.float()),
            rear_longitudinal_force: (!self.next().is_multiple_of(3)).then(|| self.float()),
            front_lateral_force: (!self.next().is_multiple_of(3)).then(|| self.float()),
            rear_lateral_force: (!self.next().is_multiple_of(3)).then(|| self.float()),
        }
    }

    fn input(&mut self) -> InputMessage {
        InputMessage {
            step: self.next(),
            throttle: self.float(),
            brake: self.float(),
            steer: self.float(),
            shift_up: self.next().is_multiple_of(2),
            shift_down: self.next().is_multiple_of(2),
            reset: self.next().is_multiple_of(2),
            analog: self.next().is_multiple_of(2),
        }
    }
}

/// Every double of a state, by name, as bits.
fn state_bits(s: &CarStateMessage) -> Vec<(&'static str, u64)> {
    let mut bits = vec![
        ("time", s.time),
        ("x", s.x),
        ("y", s.y),
        ("z", s.z),
        ("heading", s.heading),
        ("pitch", s.pitch),
        ("roll", s.roll),
        ("speed", s.speed),
        ("acceleration", s.acceleration),
        ("rpm", s.rpm),
        ("throttle", s.throttle),
        ("brake", s.brake),
        ("steer", s.steer),
        ("wheel_angle", s.wheel_angle),
        ("lateral_slip", s.lateral_slip),
        ("distance", s.distance),
    ]
    .into_iter()
    .map(|(name, v)| (name, v.to_bits()))
    .collect::<Vec<_>>();
    for (name, value) in [
        ("rubber_band", s.rubber_band),
        ("yaw_rate", s.yaw_rate),
        ("side_slip", s.side_slip),
        ("front_slip_angle", s.front_slip_angle),
        ("rear_slip_angle", s.rear_slip_angle),
        ("front_slip_ratio", s.front_slip_ratio),
        ("rear_slip_ratio", s.rear_slip_ratio),
        ("front_load", s.front_load),
        ("rear_load", s.rear_load),
        ("front_longitudinal_force", s.front_longitudinal_force),
        ("rear_longitudinal_force", s.rear_longitudinal_force),
        ("front_lateral_force", s.front_lateral_force),
        ("rear_lateral_force", s.rear_lateral_force),
    ] {
        bits.push((name, value.map_or(u64::MAX, f64::to_bits)));
    }
    bits
}

#[test]
fn every_field_round_trips_bit_for_bit_and_prost_reads_the_same_values() {
    let mut values = Values(carsim_race::drivers::SplitMix64::new(0x9E37_79B9_7F4A_7C15));
    let mut bytes = Vec::new();
    for _ in 0..20_000 {
        let state = values.state();
        bytes.clear();
        state.write_protobuf(&mut bytes);
        let read = CarStateMessage::read_protobuf(&bytes).unwrap();
        assert_eq!(state_bits(&read), state_bits(&state));
        assert_eq!(read, state);
        // The same bytes through prost, field by field.
        let p = ProstCarState::decode(&bytes[..]).unwrap();
        let prost_state = CarStateMessage {
            step: p.step,
            time: p.time,
            x: p.x,
            y: p.y,
            z: p.z,
            heading: p.heading,
            pitch: p.pitch,
            roll: p.roll,
            speed: p.speed,
            acceleration: p.acceleration,
            rpm: p.rpm,
            gear: i8::try_from(p.gear).unwrap(),
            gear_label: Cow::Owned(p.gear_label.clone()),
            throttle: p.throttle,
            brake: p.brake,
            steer: p.steer,
            wheel_angle: p.wheel_angle,
            grounded: p.grounded,
            lateral_slip: p.lateral_slip,
            wheelspin: p.wheelspin,
            lap: p.lap,
            gate: usize::try_from(p.gate).unwrap(),
            distance: p.distance,
            position: usize::try_from(p.position).unwrap(),
            rubber_band: p.rubber_band,
            yaw_rate: p.yaw_rate,
            side_slip: p.side_slip,
            front_slip_angle: p.front_slip_angle,
            rear_slip_angle: p.rear_slip_angle,
            front_slip_ratio: p.front_slip_ratio,
            rear_slip_ratio: p.rear_slip_ratio,
            front_load: p.front_load,
            rear_load: p.rear_load,
            front_longitudinal_force: p.front_longitudinal_force,
            rear_longitudinal_force: p.rear_longitudinal_force,
            front_lateral_force: p.front_lateral_force,
            rear_lateral_force: p.rear_lateral_force,
        };
        assert_eq!(state_bits(&prost_state), state_bits(&state));
        assert_eq!(prost_state, state);
        // And what prost writes (which leaves out zeros, as proto3 writers do) reads back.
        let from_prost = CarStateMessage::read_protobuf(&p.encode_to_vec()).unwrap();
        assert_eq!(from_prost, state);

        let input = values.input();
        bytes.clear();
        input.write_protobuf(&mut bytes);
        let read = InputMessage::read_protobuf(&bytes).unwrap();
        let bits = |i: &InputMessage| [i.throttle, i.brake, i.steer].map(f64::to_bits);
        assert_eq!((bits(&read), read), (bits(&input), input));
        let p = ProstInputs::decode(&bytes[..]).unwrap();
        assert_eq!(
            (p.step, [p.throttle, p.brake, p.steer].map(f64::to_bits)),
            (input.step, bits(&input))
        );
        assert_eq!(
            [p.shift_up, p.shift_down, p.reset, p.analog],
            [input.shift_up, input.shift_down, input.reset, input.analog]
        );
    }
}

#[test]
fn a_negative_zero_keeps_its_sign_where_a_proto3_writer_would_drop_it() {
    let mut values = Values(carsim_race::drivers::SplitMix64::new(7));
    let state = CarStateMessage {
        heading: -0.0,
        speed: 0.0,
        ..values.state()
    };
    let mut bytes = Vec::new();
    state.write_protobuf(&mut bytes);
    let read = CarStateMessage::read_protobuf(&bytes).unwrap();
    assert_eq!(read.heading.to_bits(), (-0.0f64).to_bits());
    // prost, like every proto3 writer, leaves out a field equal to zero, and -0.0 == 0.0: the
    // sign is lost. carsim writes every field, so it is not.
    let p = ProstCarState::decode(&bytes[..]).unwrap();
    assert_eq!(p.heading.to_bits(), (-0.0f64).to_bits());
    let reread = CarStateMessage::read_protobuf(&p.encode_to_vec()).unwrap();
    assert_eq!(reread.heading.to_bits(), 0.0f64.to_bits());
    assert!(p.encode_to_vec().len() < bytes.len());
}

/// A short race whose player steers with a negative zero for a while.
fn scripted() -> RaceConfig {
    scripted_race(
        "time,throttle,brake,steer\n0,1,0,0\n2,0.6,0,-0.0\n4,0,1,0\n6,1,0,-0.05\n",
        8.0,
    )
}

#[test]
fn a_protobuf_and_a_json_recording_of_the_same_race_hold_equal_values_message_for_message() {
    let (protobuf, live, steps) = record_in(scripted(), RecordFormat::Protobuf);
    let (json, _, _) = record_in(scripted(), RecordFormat::Json);
    let p = Recording::parse(&protobuf, "p.mcap").unwrap();
    let j = Recording::parse(&json, "j.mcap").unwrap();
    assert_eq!(p.states.len(), 3);
    assert!(steps > 500 && p.states[0].len() as u64 == steps);
    for ((p_car, j_car), live_car) in p.states.iter().zip(&j.states).zip(&live) {
        assert_eq!(p_car.len(), j_car.len());
        for ((a, b), l) in p_car.iter().zip(j_car).zip(live_car) {
            assert_eq!(state_bits(a), state_bits(b), "step {}", a.step);
            assert_eq!((a, a), (b, l));
        }
    }
    // Every state message as the mcap crate reads it and prost decodes it: the live values.
    let options = mcap::read::Options::ValidateChunkCrcs.into();
    for message in mcap::MessageStream::new_with_options(&protobuf, options).unwrap() {
        let message = message.unwrap();
        let Some(car) = message.channel.topic.strip_suffix("/state") else {
            continue;
        };
        let car: usize = car.trim_start_matches("/car/").parse().unwrap();
        assert_eq!(message.channel.message_encoding, "protobuf");
        let decoded = ProstCarState::decode(&message.data[..]).unwrap();
        let expected = &live[car][decoded.step as usize - 1];
        assert_eq!(decoded.speed.to_bits(), expected.speed.to_bits());
        assert_eq!(decoded.x.to_bits(), expected.x.to_bits());
        assert_eq!(decoded.rubber_band, expected.rubber_band);
        assert_eq!(decoded.gear_label, expected.gear_label);
    }
    assert_eq!(p.inputs, j.inputs);
    assert!(
        p.inputs[0]
            .as_ref()
            .is_some_and(|i| i.len() as u64 == steps)
    );
    assert_eq!(p.events, j.events);
    // Both verify. (Their sizes are compared on a whole race by `carsim bench`: on a race this
    // short the track's scene, compressed in both, weighs more than the states.)
    for rec in [&p, &j] {
        assert!(matches!(verify(rec).unwrap(), Verdict::Verified { .. }));
    }
}

/// The 200th message on `/car/0/state` (step 200) replaced by `corrupt` of its bytes.
fn with_a_corrupt_state(corrupt: impl Fn(&[u8]) -> Vec<u8>) -> Vec<u8> {
    let (bytes, _, _) = record_in(scripted(), RecordFormat::Protobuf);
    edited(&bytes, None, None, |topic, index, data| {
        if topic == "/car/0/state" && index == 199 {
            *data = corrupt(data);
        }
    })
}

/// Where the key of field `number` is in a message, found by walking its fields.
fn key_of(bytes: &[u8], number: u64) -> usize {
    let varint = |at: &mut usize| {
        let (mut value, mut shift) = (0u64, 0);
        loop {
            let byte = bytes[*at];
            *at += 1;
            value |= u64::from(byte & 0x7f) << shift;
            shift += 7;
            if byte < 0x80 {
                return value;
            }
        }
    };
    let mut at = 0;
    loop {
        let start = at;
        let key = varint(&mut at);
        if key >> 3 == number {
            return start;
        }
        match key & 7 {
            0 => drop(varint(&mut at)),
            1 => at += 8,
            2 => at += varint(&mut at) as usize,
            other => panic!("wire type {other}"),
        }
    }
}

/// A way to corrupt a message's bytes.
type Corruption = Box<dyn Fn(&[u8]) -> Vec<u8>>;

#[test]
fn a_corrupt_protobuf_message_is_named_by_its_step_and_never_panics() {
    let cases: [(&str, Corruption, &str); 5] = [
        (
            "a truncated varint",
            // The step, 200, is the two-byte varint C8 01: keep only its first byte.
            Box::new(|b: &[u8]| {
                assert_eq!(&b[..3], &[0x08, 0xC8, 0x01]);
                b[..2].to_vec()
            }),
            "ends inside a varint",
        ),
        (
            "a wrong wire type",
            // x (field 3) as a varint (wire type 0) instead of 64-bit (1).
            Box::new(|b: &[u8]| {
                let mut b = b.to_vec();
                let at = key_of(&b, 3);
                assert_eq!(b[at], 3 << 3 | 1);
                b[at] = 3 << 3;
                b
            }),
            "field `x` is a varint, but its schema says 64-bit",
        ),
        (
            "a length past the end",
            // gear_label (field 13, length-delimited) claims 100 bytes.
            Box::new(|b: &[u8]| {
                let mut b = b.to_vec();
                let at = key_of(&b, 13);
                assert_eq!(b[at], 13 << 3 | 2);
                b[at + 1] = 100;
                b
            }),
            "says 100 bytes follow",
        ),
        (
            "a wire type protobuf does not have",
            Box::new(|b: &[u8]| [b, &[0xFF, 0x06]].concat()),
            "wire type 7",
        ),
        (
            "a gear out of its range",
            // gear (field 12, sint32) as 1000: zigzag 2000 = D0 0F.
            Box::new(|b: &[u8]| [b, &[12 << 3, 0xD0, 0x0F]].concat()),
            "field `gear` is 1000, outside its range",
        ),
    ];
    for (fault, corrupt, says) in cases {
        let bytes = with_a_corrupt_state(corrupt);
        let error = Recording::parse(&bytes, "bad.mcap")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("bad.mcap")
                && error.contains("/car/0/state at step 200")
                && error.contains(says),
            "{fault}: {error}"
        );
        // Verifying it streamed from the file stops at that step too.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.mcap");
        std::fs::write(&path, &bytes).unwrap();
        match verify_file(&path).unwrap() {
            (Verdict::Mismatch { step, detail, .. }, _) => {
                assert_eq!(step, 200, "{fault}");
                assert!(detail.contains(says), "{fault}: {detail}");
            }
            other => panic!("{fault}: {other:?}"),
        }
    }
}

#[test]
fn unknown_fields_are_skipped_as_protobuf_requires_and_the_recording_still_verifies() {
    // A field 99 (varint) and a field 100 (length-delimited) that a later carsim might add.
    let bytes =
        with_a_corrupt_state(|b| [b, &[0x98, 0x06, 0x2A, 0xA2, 0x06, 0x02, b'h', b'i']].concat());
    let rec = Recording::parse(&bytes, "later.mcap").unwrap();
    assert_eq!(rec.states[0][199].step, 200);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("later.mcap");
    std::fs::write(&path, &bytes).unwrap();
    assert!(matches!(
        verify_file(&path).unwrap(),
        (Verdict::Verified { .. }, None)
    ));
}
