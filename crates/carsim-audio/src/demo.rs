//! The demo soundtrack: what `carsim audio --demo` writes. The Boxster accelerating through the
//! gears and lifting off, an opponent passing at speed, a crash at each intensity, tyres
//! squealing harder and harder, then the race theme: its intro and two loops.

use std::sync::Arc;

use carsim_core::{Car, CarParams, Controls, Ground};
use nalgebra::{Vector2, Vector3};

use crate::dsp::SAMPLE_RATE;
use crate::mixer::{CarSound, Listener, Mixer};
use crate::music::Theme;

/// Samples per physics step of 10 ms (the rate at which parameters reach the mixer).
const STEP_SAMPLES: usize = SAMPLE_RATE as usize / 100;

/// Sections of the demo: (what, start s, end s).
pub const DEMO_SECTIONS: [(&str, f64, f64); 5] = [
    ("full throttle through the gears, then a lift", 0.0, 15.0),
    ("an opponent passing at 220 km/h", 15.0, 19.0),
    ("crashes: light, medium, heavy", 19.0, 24.0),
    ("tyres squealing harder", 24.0, 28.0),
    ("the race theme: intro and two loops", 28.0, 66.4),
];

fn quiet_car() -> CarSound {
    CarSound {
        position: Vector3::new(6.0, 0.0, 0.0),
        velocity: Vector3::zeros(),
        rpm: 800.0,
        throttle: 0.0,
        lateral_slip: 0.0,
        wheelspin: false,
    }
}

/// The whole demo, interleaved stereo at 48 kHz.
///
/// # Errors
/// Only if a bundled score or the bundled car were broken (tests check they are not).
pub fn render_demo() -> Result<Vec<f32>, crate::AudioError> {
    let mut mixer = Mixer::new();
    mixer.set_effects_volume(1.0);
    mixer.set_music_volume(1.0);
    let mut out = Vec::new();
    let mut chunk = vec![0.0f32; 2 * STEP_SAMPLES];
    let listener = Listener::default();
    let mut step = |mixer: &mut Mixer, out: &mut Vec<f32>| {
        mixer.render(&mut chunk);
        out.extend_from_slice(&chunk);
    };
    // 1. The player's car: full throttle for 12 s, then the foot off for 3 s.
    let mut car = Car::new(CarParams::boxster_s())?;
    let mut opponent = quiet_car();
    for k in 0..1500 {
        let controls = if k < 1200 {
            Controls::full_throttle()
        } else {
            Controls::default()
        };
        let outcome = car.step(0.01, &controls, &Ground::flat());
        let s = car.state();
        let player = CarSound {
            position: Vector3::new(6.0, 0.0, 0.0),
            velocity: Vector3::zeros(),
            rpm: s.rpm,
            throttle: s.throttle,
            lateral_slip: 0.0,
            wheelspin: s.wheelspin,
        };
        opponent.position = Vector3::new(-5_000.0, 0.0, 0.0);
        mixer.update(&[player, opponent], listener);
        if outcome.shift.is_some() {
            mixer.shift(0);
        }
        step(&mut mixer, &mut out);
    }
    // 2. An opponent passes 5 m to the side at 61 m/s; the player idles.
    for k in 0..400 {
        let t = k as f64 * 0.01 - 2.0;
        let passing = CarSound {
            position: Vector3::new(61.0 * t, 5.0, 0.0),
            velocity: Vector3::new(61.0, 0.0, 0.0),
            rpm: 6_800.0,
            throttle: 1.0,
            ..quiet_car()
        };
        mixer.update(&[quiet_car(), passing], listener);
        step(&mut mixer, &mut out);
    }
    // 3. Three crashes, 1.5 s apart.
    for k in 0..500 {
        mixer.update(&[quiet_car(), quiet_car()], listener);
        if let Some(speed) = [(50, 2.5), (200, 8.0), (350, 20.0)]
            .iter()
            .find(|(at, _)| *at == k)
            .map(|(_, s)| *s)
        {
            mixer.crash(0, speed, Vector3::new(3.0, 2.0, 0.0));
        }
        step(&mut mixer, &mut out);
    }
    // 4. Slip from nothing to a full slide.
    for k in 0..400 {
        let slip = 5.0 * (k as f64 / 300.0).min(1.0);
        let sliding = CarSound {
            lateral_slip: slip,
            rpm: 4_500.0,
            throttle: 0.6,
            ..quiet_car()
        };
        mixer.update(&[sliding, quiet_car()], listener);
        step(&mut mixer, &mut out);
    }
    // 5. The race theme alone: the intro and two loops.
    let score = Arc::new(Theme::Race.score()?);
    let length = score.intro.length + 2 * score.looped.length;
    mixer.set_effects_volume(0.0);
    mixer.play_music(Some(score));
    let far = CarSound {
        position: Vector3::new(1e5, 0.0, 0.0),
        ..quiet_car()
    };
    mixer.update(
        &[far, far],
        Listener {
            right: Vector2::new(0.0, -1.0),
            ..listener
        },
    );
    let mut rest = vec![0.0f32; 2 * length as usize];
    mixer.render(&mut rest);
    out.extend_from_slice(&rest);
    Ok(out)
}
