//! Gamepads: on Linux read straight from the kernel's evdev device nodes (`/dev/input/event*`,
//! through the `evdev` crate: no udev, no system libraries), hot-plugged, read each frame, and
//! rumbling on wall hits (scaled by the speed into the wall) where the pad has force feedback.
//! Elsewhere there are none, and the keyboard drives.
//!
//! [`decode`] is what the bytes and bits of a device mean, without any I/O.

pub mod decode;
#[cfg(target_os = "linux")]
mod linux;
#[cfg(target_os = "linux")]
use linux as backend;

use crate::input::{Command, Pad};

/// The gamepads.
pub struct Pads {
    backend: backend::Backend,
    /// The analogue state of the last pad moved.
    pub state: Pad,
}

impl Pads {
    /// Opens the gamepads there are; `notice` hears what is found or missing (each pad by name,
    /// a permission problem, or that this system has no gamepad support).
    pub fn open(mut notice: impl FnMut(String)) -> Pads {
        let mut state = Pad::default();
        let backend = backend::Backend::open(&mut notice, &mut state);
        Pads { backend, state }
    }

    /// Reads the events since the last frame (and, about once a second, looks for pads plugged
    /// in or pulled out); pressed buttons' commands go to `commands`, `notice` hears pads
    /// connected and disconnected.
    pub fn poll(&mut self, mut notice: impl FnMut(String), commands: &mut Vec<Command>) {
        self.backend.poll(&mut notice, &mut self.state, commands);
    }

    /// A rumble for a wall hit at `impact_speed` m/s: stronger and longer the harder the hit,
    /// on every pad that can.
    pub fn rumble(&mut self, impact_speed: f64) {
        let Some(crate::input::Rumble { strength, ms }) = crate::input::rumble_for(impact_speed)
        else {
            return;
        };
        let magnitude = (strength * f64::from(u16::MAX)) as u16;
        self.backend
            .rumble(magnitude, u16::try_from(ms).unwrap_or(u16::MAX));
    }
}

/// Where there is no evdev: no gamepads.
#[cfg(not(target_os = "linux"))]
mod backend {
    use crate::input::{Command, Pad};

    pub(super) struct Backend;

    impl Backend {
        pub(super) fn open(notice: &mut impl FnMut(String), _state: &mut Pad) -> Backend {
            notice("no gamepad support on this system: keyboard only".to_owned());
            Backend
        }

        pub(super) fn poll(
            &mut self,
            _notice: &mut impl FnMut(String),
            _state: &mut Pad,
            _commands: &mut Vec<Command>,
        ) {
        }

        pub(super) fn rumble(&mut self, _magnitude: u16, _ms: u16) {}
    }
}
