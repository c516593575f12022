//! From keys and gamepads to the race's raw controls and the game's commands.
//!
//! | key | driving | menus |
//! |---|---|---|
//! | W, ↑ | throttle | up |
//! | S, ↓ | brake (at standstill: reverse) | down |
//! | A, ← / D, → | steer left / right | change a setting |
//! | Space | restart the mode | |
//! | Esc | pause (resume, restart, main menu, quit) | back |
//! | Enter | | choose |
//! | C | camera: chase, bumper, top | |
//! | Q / E | shift down / up (manual gearbox) | |
//! | R | put the car back on the road | |
//!
//! A gamepad: right trigger throttle, left trigger brake, left stick steering (5 % dead
//! zone), Start pause, Back restart, Y camera, X back on the road, the shoulder buttons shift,
//! the D-pad and A/B in menus. Keys are all or nothing and go through the core's
//! weighting (pedals and steering ramp, as the seed's driver does); a gamepad's pedals are
//! analogue and go straight through (see `carsim_core::input::InputShaper`), its steering still
//! follows the stick at the speed-dependent rate.

use carsim_core::Controls;
use winit::keyboard::KeyCode;

/// What a held key does while driving.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Throttle pedal.
    Throttle,
    /// Brake pedal.
    Brake,
    /// Steer left.
    Left,
    /// Steer right.
    Right,
}

/// What a pressed key or button asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Start the current mode again.
    Restart,
    /// Pause, or resume.
    Pause,
    /// Next camera.
    Camera,
    /// Shift up (manual gearbox).
    ShiftUp,
    /// Shift down (manual gearbox).
    ShiftDown,
    /// Put the car back on the road.
    Reset,
    /// Menu: the item above.
    Up,
    /// Menu: the item below.
    Down,
    /// Menu: the setting one step lower.
    Left,
    /// Menu: the setting one step higher.
    Right,
    /// Menu: choose.
    Select,
    /// Menu: back.
    Back,
}

/// What a key does: held while driving, and pressed.
pub fn key(code: KeyCode) -> (Option<Hold>, Option<Command>) {
    use KeyCode::*;
    match code {
        KeyW => (Some(Hold::Throttle), None),
        ArrowUp => (Some(Hold::Throttle), Some(Command::Up)),
        KeyS => (Some(Hold::Brake), None),
        ArrowDown => (Some(Hold::Brake), Some(Command::Down)),
        KeyA => (Some(Hold::Left), None),
        ArrowLeft => (Some(Hold::Left), Some(Command::Left)),
        KeyD => (Some(Hold::Right), None),
        ArrowRight => (Some(Hold::Right), Some(Command::Right)),
        Space => (None, Some(Command::Restart)),
        Escape => (None, Some(Command::Pause)),
        Enter | NumpadEnter => (None, Some(Command::Select)),
        Backspace => (None, Some(Command::Back)),
        KeyC => (None, Some(Command::Camera)),
        KeyQ => (None, Some(Command::ShiftDown)),
        KeyE => (None, Some(Command::ShiftUp)),
        KeyR => (None, Some(Command::Reset)),
        _ => (None, None),
    }
}

/// What a key does in the replay theatre beyond the commands every screen has (Space plays
/// and pauses there, the arrows scrub and change the speed, C the camera, Q/E the car, Esc
/// leaves). Held, the free camera's keys repeat.
pub fn theatre_key(code: KeyCode) -> Option<crate::replay::TheatreCommand> {
    use crate::replay::TheatreCommand::*;
    use KeyCode::*;
    /// How far one press turns or tilts the free camera, rad.
    const TURN: f64 = 0.08;
    Some(match code {
        Comma => Step(-1),
        Period => Step(1),
        Home => SeekShare(0.0),
        End => SeekShare(1.0),
        Tab => Follow(1),
        KeyJ => Turn(TURN, 0.0),
        KeyL => Turn(-TURN, 0.0),
        KeyI => Turn(0.0, TURN),
        KeyK => Turn(0.0, -TURN),
        Equal | NumpadAdd => Zoom(0.85),
        Minus | NumpadSubtract => Zoom(1.0 / 0.85),
        _ => return None,
    })
}

/// A gamepad's button, by its place on the pad (the Linux kernel's gamepad names:
/// `Documentation/input/gamepad.rst`). On an Xbox pad South is A, East B, West X and North Y;
/// on a PlayStation pad South is cross, East circle, West square and North triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Button {
    /// The lower face button (Xbox A, PlayStation cross).
    South,
    /// The right face button (Xbox B, PlayStation circle).
    East,
    /// The upper face button (Xbox Y, PlayStation triangle).
    North,
    /// The left face button (Xbox X, PlayStation square).
    West,
    /// The left shoulder button (LB, L1).
    LeftTrigger,
    /// The left lower trigger (LT, L2) pressed as a button.
    LeftTrigger2,
    /// The right shoulder button (RB, R1).
    RightTrigger,
    /// The right lower trigger (RT, R2) pressed as a button.
    RightTrigger2,
    /// Back, View, Share, Create, −.
    Select,
    /// Start, Menu, Options, +.
    Start,
    /// The logo button (Xbox, PS, Home).
    Mode,
    /// The left stick pressed in.
    LeftThumb,
    /// The right stick pressed in.
    RightThumb,
    /// The D-pad's up.
    DPadUp,
    /// The D-pad's down.
    DPadDown,
    /// The D-pad's left.
    DPadLeft,
    /// The D-pad's right.
    DPadRight,
}

/// A gamepad's analogue axis. Sticks and the D-pad read −1..1 with up and right positive,
/// triggers 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// The left stick, left (−1) to right (1).
    LeftStickX,
    /// The left stick, down (−1) to up (1).
    LeftStickY,
    /// The right stick, left (−1) to right (1).
    RightStickX,
    /// The right stick, down (−1) to up (1).
    RightStickY,
    /// The left lower trigger (LT, L2), released (0) to pulled (1).
    LeftZ,
    /// The right lower trigger (RT, R2), released (0) to pulled (1).
    RightZ,
    /// The D-pad, left (−1) to right (1).
    DPadX,
    /// The D-pad, down (−1) to up (1).
    DPadY,
}

/// What a gamepad button does when pressed.
pub fn button(b: Button) -> Option<Command> {
    Some(match b {
        Button::Start => Command::Pause,
        Button::Select => Command::Restart,
        Button::North => Command::Camera,
        Button::West => Command::Reset,
        Button::RightTrigger => Command::ShiftUp,
        Button::LeftTrigger => Command::ShiftDown,
        Button::DPadUp => Command::Up,
        Button::DPadDown => Command::Down,
        Button::DPadLeft => Command::Left,
        Button::DPadRight => Command::Right,
        Button::South => Command::Select,
        Button::East => Command::Back,
        // The lower triggers are pedals (their axes), not commands.
        Button::LeftTrigger2
        | Button::RightTrigger2
        | Button::Mode
        | Button::LeftThumb
        | Button::RightThumb => return None,
    })
}

/// The stick's dead zone: smaller deflections are none.
pub const DEAD_ZONE: f64 = 0.05;

/// The keys held now.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Keyboard {
    /// How many held keys do each thing (W and ↑ may both be down).
    held: [u8; 4],
}

impl Keyboard {
    /// A key went down (`true`) or up.
    pub fn set(&mut self, hold: Hold, down: bool) {
        let slot = &mut self.held[hold as usize];
        *slot = if down {
            slot.saturating_add(1)
        } else {
            slot.saturating_sub(1)
        };
    }

    /// Every key up (the window lost focus: a key released elsewhere must not stay down).
    pub fn release_all(&mut self) {
        self.held = [0; 4];
    }

    fn down(&self, hold: Hold) -> bool {
        self.held[hold as usize] > 0
    }

    /// The raw controls of the keys held.
    pub fn controls(&self) -> Controls {
        let on = |h| if self.down(h) { 1.0 } else { 0.0 };
        Controls {
            throttle: on(Hold::Throttle),
            brake: on(Hold::Brake),
            steer: on(Hold::Left) - on(Hold::Right),
            ..Controls::default()
        }
    }
}

/// A gamepad's analogue state: stick and triggers, −1..1 and 0..1.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pad {
    /// The left stick's x, −1 (left) .. 1 (right).
    pub stick_x: f64,
    /// The right trigger, 0..1.
    pub right_trigger: f64,
    /// The left trigger, 0..1.
    pub left_trigger: f64,
}

impl Pad {
    /// Reads an axis change, normalised (−1..1 for a stick, 0..1 for a trigger; see
    /// [`crate::pad::decode`]). A NaN reads as the axis at rest.
    pub fn axis(&mut self, axis: Axis, value: f64) {
        let value = if value.is_nan() { 0.0 } else { value };
        match axis {
            Axis::LeftStickX => self.stick_x = value.clamp(-1.0, 1.0),
            // The analogue triggers are axes (ABS_Z and ABS_RZ on Linux).
            Axis::RightZ => self.right_trigger = value.clamp(0.0, 1.0),
            Axis::LeftZ => self.left_trigger = value.clamp(0.0, 1.0),
            _ => {}
        }
    }

    /// Reads a trigger's value given as its button's (0 released .. 1 pulled). A NaN reads as
    /// released.
    pub fn trigger(&mut self, b: Button, value: f64) {
        let value = if value.is_nan() { 0.0 } else { value };
        match b {
            Button::RightTrigger2 => self.right_trigger = value.clamp(0.0, 1.0),
            Button::LeftTrigger2 => self.left_trigger = value.clamp(0.0, 1.0),
            _ => {}
        }
    }

    /// The raw controls of the pad: analogue pedals, the stick's steering (left positive).
    pub fn controls(&self) -> Controls {
        let x = self.stick_x;
        let steer = if x.abs() < DEAD_ZONE {
            0.0
        } else {
            -(x - DEAD_ZONE * x.signum()) / (1.0 - DEAD_ZONE)
        };
        Controls {
            throttle: self.right_trigger,
            brake: self.left_trigger,
            steer,
            analog: true,
            ..Controls::default()
        }
    }
}

/// A rumble: its strength, 0..1, and how long it lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rumble {
    /// Strength, 0.1..1.
    pub strength: f64,
    /// Duration, ms.
    pub ms: u32,
}

/// The rumble of a wall hit at `impact_speed` m/s (the speed into the wall): none under
/// 1 m/s (a scrape), then stronger and longer the harder the hit, full at 20 m/s (72 km/h).
pub fn rumble_for(impact_speed: f64) -> Option<Rumble> {
    // NaN (never expected, but from a device it must not rumble) fails this test too.
    if impact_speed.is_nan() || impact_speed < 1.0 {
        return None;
    }
    let strength = (impact_speed / 20.0).clamp(0.1, 1.0);
    Some(Rumble {
        strength,
        ms: (80.0 + 220.0 * strength).round() as u32,
    })
}

/// The controls of keys and a pad together: the pad's pedals when its triggers are pressed
/// (analogue), the keys' otherwise; the keys' steering when a steering key is held, the stick's
/// otherwise.
pub fn combine(keys: &Controls, pad: &Controls) -> Controls {
    let pad_pedals = pad.throttle > 0.0 || pad.brake > 0.0;
    let (throttle, brake, analog) = if pad_pedals {
        (pad.throttle, pad.brake, true)
    } else {
        (keys.throttle, keys.brake, false)
    };
    Controls {
        throttle,
        brake,
        steer: if keys.steer != 0.0 {
            keys.steer
        } else {
            pad.steer
        },
        analog,
        ..Controls::default()
    }
}
