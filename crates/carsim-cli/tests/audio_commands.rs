//! `carsim audio --demo` and `carsim render --audio`, run as a user would: valid WAV files of
//! the right length, not silent, the same bytes each time.

mod common;

use common::*;

/// (channels, sample rate, bits, frames, peak) of a 16-bit WAV.
fn wav(path: &std::path::Path) -> (u16, u32, u16, usize, i16) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"RIFF");
    assert_eq!(&bytes[8..16], b"WAVEfmt ");
    let u16_at = |k: usize| u16::from_le_bytes([bytes[k], bytes[k + 1]]);
    let u32_at =
        |k: usize| u32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let (channels, rate, bits) = (u16_at(22), u32_at(24), u16_at(34));
    assert_eq!(&bytes[36..40], b"data");
    let data = &bytes[44..44 + u32_at(40) as usize];
    let peak = data
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]).saturating_abs())
        .max()
        .unwrap_or(0);
    (
        channels,
        rate,
        bits,
        data.len() / 2 / usize::from(channels),
        peak,
    )
}

#[test]
fn the_demo_is_a_minute_of_stereo_sound() {
    let d = dir("audio-demo");
    let out = d.join("demo.wav");
    let run = cli("audio --demo").arg(out.to_str().unwrap()).run();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (channels, rate, bits, frames, peak) = wav(&out);
    assert_eq!((channels, rate, bits), (2, 48_000, 16));
    let seconds = frames as f64 / 48_000.0;
    assert!((60.0..70.0).contains(&seconds), "{seconds} s");
    assert!(peak > 3_000, "the demo is not silent (peak {peak})");
    assert!(String::from_utf8_lossy(&run.stderr).contains("written to"));
}

#[test]
fn a_recording_gets_its_soundtrack_and_the_same_one_every_time() {
    let d = dir("audio-render");
    let file = d.join("race.mcap");
    ok(&cli("race --laps 1 --track oval --opponents 1 --record")
        .arg(file.to_str().unwrap())
        .run());
    let (a, b) = (d.join("a.wav"), d.join("b.wav"));
    for out in [&a, &b] {
        ok(&cli("render")
            .arg(file.to_str().unwrap())
            .words("--audio")
            .arg(out.to_str().unwrap())
            .run());
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let (channels, _, _, frames, peak) = wav(&a);
    assert_eq!(channels, 2);
    // The countdown (3 s) and the race: a lap of the oval takes 30–60 s.
    let seconds = frames as f64 / 48_000.0;
    assert!((30.0..70.0).contains(&seconds), "{seconds} s");
    assert!(peak > 1_000);
    // Neither frames nor sound asked for is a usage error.
    let neither = carsim(&["render", file.to_str().unwrap()]);
    assert_eq!(neither.status.code(), Some(2));
}

#[test]
fn a_range_of_a_recording_gets_the_soundtrack_of_that_range_alone() {
    let d = dir("audio-range");
    let file = d.join("race.mcap");
    ok(&cli("race --laps 1 --track oval --opponents 1 --record")
        .arg(file.to_str().unwrap())
        .run());
    let (whole, part, countdown) = (d.join("whole.wav"), d.join("part.wav"), d.join("go.wav"));
    let render = |out: &std::path::Path, range: &str| {
        ok(&cli("render")
            .arg(file.to_str().unwrap())
            .words("--audio")
            .arg(out.to_str().unwrap())
            .words(range)
            .run())
    };
    render(&whole, "");
    render(&part, "--from 10 --to 12.5");
    render(&countdown, "--from -3 --to 1");
    let samples = |path: &std::path::Path| {
        let bytes = std::fs::read(path).unwrap();
        bytes[44..]
            .chunks_exact(2)
            .map(|b| i16::from_le_bytes([b[0], b[1]]))
            .collect::<Vec<_>>()
    };
    let (whole, part, countdown) = (samples(&whole), samples(&part), samples(&countdown));
    // The whole soundtrack starts 3 s before GO (the countdown): 10 s after GO is 13 s in,
    // 48,000 stereo frames a second.
    let (rate, stereo) = (48_000, 2);
    assert_eq!(part.len(), stereo * rate * 5 / 2, "2.5 s of sound");
    assert_eq!(
        part[..],
        whole[stereo * rate * 13..stereo * (rate * 13 + rate * 5 / 2)]
    );
    assert_eq!(countdown[..], whole[..stereo * rate * 4]);
}
