//! # carsim-audio
//!
//! carsim's sound, all of it synthesised by carsim itself:
//!
//! * each car's **engine** from the physics' rpm and load: the flat-six's firing frequency
//!   (`rpm / 20` Hz) with harmonics that follow the load, a boxer's half order and intake
//!   noise; gliding with the rpm on a continuous phase, dipping as the gears change
//!   ([`EngineVoice`](voices::EngineVoice));
//! * **tyre squeal** rising with the sideways slip and with wheelspin ([`TyreVoice`](voices::TyreVoice));
//! * **crashes** in three intensities chosen by the speed into the wall ([`Intensity`](voices::Intensity));
//! * **music** from scores kept as data (`assets/music/*.toml`): an intro, then a loop that
//!   repeats to the sample ([`music`]);
//! * a **mixer** with every car a source (quieter with distance, panned, Doppler-shifted),
//!   music and effects volumes and mute ([`Mixer`]), fed from a race ([`feed`]).
//!
//! Everything renders offline, deterministically, to a buffer or a WAV file ([`write_wav`]);
//! with the `playback` feature, to the sound card ([`Speaker`]), and without one the program
//! carries on silently.
//!
//! ```
//! use carsim_audio::{CarSound, Listener, Mixer};
//! use nalgebra::Vector3;
//!
//! let mut mixer = Mixer::new();
//! let car = CarSound {
//!     position: Vector3::new(5.0, 0.0, 0.0),
//!     velocity: Vector3::zeros(),
//!     rpm: 3000.0,
//!     throttle: 1.0,
//!     lateral_slip: 0.0,
//!     wheelspin: false,
//! };
//! mixer.update(&[car], Listener::default());
//! let mut second = vec![0.0f32; 2 * 48_000];
//! mixer.render(&mut second);
//! assert!(second.iter().any(|s| s.abs() > 0.01));
//! ```
//!
//! ## Where to start
//!
//! | you want | look at |
//! |---|---|
//! | a race's sound | [`Mixer`], fed each frame by [`feed`] from the race and a [`Listener`] ([`chase_listener`]) |
//! | to hear it | [`Speaker`] (feature `playback`) |
//! | a WAV file | [`Mixer::render`] into a buffer, then [`write_wav`] |
//! | one voice alone (engine, tyres, crash) | [`voices`] |
//! | the music and its scores | [`music`] |
#![cfg_attr(docsrs, feature(doc_cfg))]

mod crash;
mod demo;
mod dsp;
mod engine;
mod error;
mod mixer;
pub mod music;
#[cfg(feature = "playback")]
mod playback;
mod scene;
mod tyres;
mod wav;

pub use demo::{DEMO_SECTIONS, render_demo};
pub use dsp::SAMPLE_RATE;
pub use error::AudioError;
pub use mixer::{CarSound, Listener, Mixer};
#[cfg(feature = "playback")]
#[cfg_attr(docsrs, doc(cfg(feature = "playback")))]
pub use playback::{PlaybackStats, Speaker};
pub use scene::{car_sound, chase_listener, feed};
pub use wav::write_wav;

/// The synthesiser's voices, each usable alone: the engine, the tyres' squeal, the crashes,
/// and the envelope they share.
pub mod voices {
    pub use crate::crash::{Intensity, QUIETEST_HIT};
    pub use crate::dsp::Adsr;
    pub use crate::engine::{ENGINE_BANDWIDTH, EngineVoice};
    pub use crate::tyres::{TYRE_BANDWIDTH, TyreVoice, squeal_level};
}

/// The types nearly every user of the crate names: `use carsim_audio::prelude::*;`.
pub mod prelude {
    pub use crate::{CarSound, Listener, Mixer, SAMPLE_RATE, feed};
}
