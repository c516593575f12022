//! Linux evdev gamepads decoded, without any I/O (so it is tested on every platform): which
//! input devices are gamepads, what their kernel codes mean, how their axes normalise, and the
//! byte stream a device node gives.
//!
//! The codes are the kernel's gamepad API (`Documentation/input/gamepad.rst`,
//! `include/uapi/linux/input-event-codes.h`). What the drivers really send:
//!
//! * xpad (Xbox 360 / One over USB): sticks `ABS_X`/`ABS_Y` and `ABS_RX`/`ABS_RY`
//!   −32768..32767 (flat 128), triggers `ABS_Z`/`ABS_RZ` 0..255 (360) or 0..1023 (One), the
//!   D-pad a hat `ABS_HAT0X`/`ABS_HAT0Y` −1..1. It names the face buttons by their Xbox
//!   letters, so the X button (left) comes as `BTN_X` = `BTN_NORTH` and Y (top) as `BTN_Y` =
//!   `BTN_WEST`: the two are swapped back for Xbox pads (xpad, xpadneo, xone, or Microsoft's
//!   vendor id), as SDL's mappings do.
//! * hid-playstation (DualShock 4, DualSense): sticks 0..255 centred on 128, triggers
//!   `ABS_Z`/`ABS_RZ` 0..255 and `BTN_TL2`/`BTN_TR2` as buttons too, the D-pad a hat; the
//!   motion sensors and the touchpad are separate devices, not gamepads.
//! * Xbox pads over Bluetooth (hid-microsoft, hid-generic): the right stick on `ABS_Z`/`ABS_RZ`
//!   and the triggers on `ABS_BRAKE`/`ABS_GAS`.

use std::collections::{BTreeMap, BTreeSet};

use crate::input::{Axis, Button, Command, Pad};

/// The kernel's codes used here (`include/uapi/linux/input-event-codes.h`).
pub mod codes {
    /// Event type: a synchronisation marker.
    pub const EV_SYN: u16 = 0x00;
    /// Event type: a key or button.
    pub const EV_KEY: u16 = 0x01;
    /// Event type: an absolute axis.
    pub const EV_ABS: u16 = 0x03;
    /// Event type: force feedback.
    pub const EV_FF: u16 = 0x15;
    /// `EV_SYN`: the end of one frame of events.
    pub const SYN_REPORT: u16 = 0x00;
    /// `EV_SYN`: the client's buffer overran; events up to the next `SYN_REPORT` are lost.
    pub const SYN_DROPPED: u16 = 0x03;

    /// The lower face button, also `BTN_GAMEPAD` and `BTN_A`: every gamepad has it.
    pub const BTN_SOUTH: u16 = 0x130;
    /// The right face button (`BTN_B`).
    pub const BTN_EAST: u16 = 0x131;
    /// The upper face button (also `BTN_X`, which is what xpad sends for Xbox X).
    pub const BTN_NORTH: u16 = 0x133;
    /// The left face button (also `BTN_Y`, which is what xpad sends for Xbox Y).
    pub const BTN_WEST: u16 = 0x134;
    /// Left shoulder.
    pub const BTN_TL: u16 = 0x136;
    /// Right shoulder.
    pub const BTN_TR: u16 = 0x137;
    /// Left lower trigger as a button.
    pub const BTN_TL2: u16 = 0x138;
    /// Right lower trigger as a button.
    pub const BTN_TR2: u16 = 0x139;
    /// Select, Back, Share.
    pub const BTN_SELECT: u16 = 0x13a;
    /// Start, Options.
    pub const BTN_START: u16 = 0x13b;
    /// The logo button.
    pub const BTN_MODE: u16 = 0x13c;
    /// Left stick pressed.
    pub const BTN_THUMBL: u16 = 0x13d;
    /// Right stick pressed.
    pub const BTN_THUMBR: u16 = 0x13e;
    /// D-pad up as a button.
    pub const BTN_DPAD_UP: u16 = 0x220;
    /// D-pad down as a button.
    pub const BTN_DPAD_DOWN: u16 = 0x221;
    /// D-pad left as a button.
    pub const BTN_DPAD_LEFT: u16 = 0x222;
    /// D-pad right as a button.
    pub const BTN_DPAD_RIGHT: u16 = 0x223;

    /// Left stick x.
    pub const ABS_X: u16 = 0x00;
    /// Left stick y (down positive).
    pub const ABS_Y: u16 = 0x01;
    /// Left trigger (xpad, hid-playstation), or the right stick's x (Bluetooth Xbox pads).
    pub const ABS_Z: u16 = 0x02;
    /// Right stick x.
    pub const ABS_RX: u16 = 0x03;
    /// Right stick y (down positive).
    pub const ABS_RY: u16 = 0x04;
    /// Right trigger (xpad, hid-playstation), or the right stick's y (Bluetooth Xbox pads).
    pub const ABS_RZ: u16 = 0x05;
    /// Right trigger of Bluetooth Xbox pads.
    pub const ABS_GAS: u16 = 0x09;
    /// Left trigger of Bluetooth Xbox pads.
    pub const ABS_BRAKE: u16 = 0x0a;
    /// The D-pad as a hat, x: −1 left, 1 right.
    pub const ABS_HAT0X: u16 = 0x10;
    /// The D-pad as a hat, y: −1 up, 1 down.
    pub const ABS_HAT0Y: u16 = 0x11;

    /// Device property: an accelerometer (the motion-sensor node of a DualShock 4 or
    /// DualSense).
    pub const INPUT_PROP_ACCELEROMETER: u16 = 0x06;
    /// Force feedback: a rumble (strong and weak motors).
    pub const FF_RUMBLE: u16 = 0x50;

    /// Microsoft's USB vendor id (Xbox pads).
    pub const VENDOR_MICROSOFT: u16 = 0x045e;
}

use codes::*;

/// An absolute axis's range as the kernel gives it (`struct input_absinfo`, less what is not
/// needed here).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AbsInfo {
    /// The lowest value.
    pub minimum: i32,
    /// The highest value.
    pub maximum: i32,
    /// Values this close to the centre (a stick) or the minimum (a trigger) are at rest.
    pub flat: i32,
}

impl AbsInfo {
    /// An axis from `minimum` to `maximum` with a flat zone of `flat`.
    pub const fn new(minimum: i32, maximum: i32, flat: i32) -> AbsInfo {
        AbsInfo {
            minimum,
            maximum,
            flat,
        }
    }
}

/// A stick's (or the hat's) value, −1..1: the range's centre (rounded up: 128 of 0..255,
/// 0 of −32768..32767) is 0 and each end is ±1 exactly; within `flat` of the centre it is 0,
/// and outside the flat zone the rest of each half is scaled to 0..1, so the value does not
/// jump. An empty or inverted range reads 0; a value outside the range is clamped.
pub fn normalise_stick(value: i32, info: AbsInfo) -> f64 {
    let (min, max) = (i64::from(info.minimum), i64::from(info.maximum));
    if max <= min {
        return 0.0;
    }
    let centre = (min + max + 1).div_euclid(2);
    let flat = i64::from(info.flat.max(0));
    let d = i64::from(value) - centre;
    let half = if d >= 0 { max - centre } else { centre - min };
    let span = half - flat;
    if d.abs() <= flat || span <= 0 {
        return 0.0;
    }
    let magnitude = ((d.abs() - flat) as f64 / span as f64).min(1.0);
    if d < 0 { -magnitude } else { magnitude }
}

/// A trigger's value, 0 (the minimum, or within `flat` of it) .. 1 (the maximum), the part
/// past the flat zone scaled to 0..1. An empty or inverted range reads 0; a value outside the
/// range is clamped.
pub fn normalise_trigger(value: i32, info: AbsInfo) -> f64 {
    let (min, max) = (i64::from(info.minimum), i64::from(info.maximum));
    if max <= min {
        return 0.0;
    }
    let flat = i64::from(info.flat.max(0));
    let d = i64::from(value) - min;
    let span = max - min - flat;
    if d <= flat || span <= 0 {
        return 0.0;
    }
    ((d - flat) as f64 / span as f64).min(1.0)
}

/// The button a kernel key code stands for, by the kernel's gamepad names (a pad that names
/// its buttons otherwise is corrected in [`PadLayout::button`]).
pub fn button_for_code(code: u16) -> Option<Button> {
    Some(match code {
        BTN_SOUTH => Button::South,
        BTN_EAST => Button::East,
        BTN_NORTH => Button::North,
        BTN_WEST => Button::West,
        BTN_TL => Button::LeftTrigger,
        BTN_TR => Button::RightTrigger,
        BTN_TL2 => Button::LeftTrigger2,
        BTN_TR2 => Button::RightTrigger2,
        BTN_SELECT => Button::Select,
        BTN_START => Button::Start,
        BTN_MODE => Button::Mode,
        BTN_THUMBL => Button::LeftThumb,
        BTN_THUMBR => Button::RightThumb,
        BTN_DPAD_UP => Button::DPadUp,
        BTN_DPAD_DOWN => Button::DPadDown,
        BTN_DPAD_LEFT => Button::DPadLeft,
        BTN_DPAD_RIGHT => Button::DPadRight,
        _ => return None,
    })
}

/// The axis a kernel absolute-axis code stands for on most pads (xpad, hid-playstation); see
/// [`PadLayout::axis`] for the pads that differ.
pub fn axis_for_code(code: u16) -> Option<Axis> {
    Some(match code {
        ABS_X => Axis::LeftStickX,
        ABS_Y => Axis::LeftStickY,
        ABS_Z => Axis::LeftZ,
        ABS_RX => Axis::RightStickX,
        ABS_RY => Axis::RightStickY,
        ABS_RZ => Axis::RightZ,
        ABS_HAT0X => Axis::DPadX,
        ABS_HAT0Y => Axis::DPadY,
        _ => return None,
    })
}

/// What an input device says it has: its key codes, absolute axes (with their ranges) and
/// properties, and who made it (the kernel's `EVIOCGBIT`, `EVIOCGABS`, `EVIOCGPROP` and
/// `EVIOCGID`, or the same bits from sysfs).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Capabilities {
    /// The `EV_KEY` codes.
    pub keys: BTreeSet<u16>,
    /// The `EV_ABS` codes, with their ranges.
    pub abs: BTreeMap<u16, AbsInfo>,
    /// The `INPUT_PROP_*` properties.
    pub props: BTreeSet<u16>,
    /// The USB (or Bluetooth) vendor id.
    pub vendor: u16,
    /// The kernel driver bound to the device (`xpad`, `playstation`, …), where known.
    pub driver: Option<String>,
}

/// Why an input device is not a gamepad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NotAPad {
    /// An accelerometer (`INPUT_PROP_ACCELEROMETER`): a pad's motion sensors.
    #[error("an accelerometer (a pad's motion sensors)")]
    Accelerometer,
    /// No `BTN_SOUTH` (`BTN_GAMEPAD`): a keyboard, a mouse, a touchpad, a joystick.
    #[error("no gamepad buttons")]
    NoGamepadButtons,
    /// No `ABS_X` and `ABS_Y`.
    #[error("no stick")]
    NoStick,
}

/// Decides whether a device is a gamepad in the kernel's gamepad API: `BTN_SOUTH` (=
/// `BTN_GAMEPAD`) and an `ABS_X`/`ABS_Y` stick, and not an accelerometer; if it is, how its
/// codes map.
///
/// # Errors
/// Why it is not a gamepad: [`NotAPad`].
pub fn classify(caps: &Capabilities) -> Result<PadLayout, NotAPad> {
    if caps.props.contains(&INPUT_PROP_ACCELEROMETER) {
        return Err(NotAPad::Accelerometer);
    }
    if !caps.keys.contains(&BTN_SOUTH) {
        return Err(NotAPad::NoGamepadButtons);
    }
    if !(caps.abs.contains_key(&ABS_X) && caps.abs.contains_key(&ABS_Y)) {
        return Err(NotAPad::NoStick);
    }
    let driver = caps.driver.as_deref().unwrap_or("");
    let xbox_letters =
        caps.vendor == VENDOR_MICROSOFT || driver.starts_with("xpad") || driver.starts_with("xone");
    let pedal_axes = caps.abs.contains_key(&ABS_GAS) || caps.abs.contains_key(&ABS_BRAKE);
    let right_stick_on_z =
        pedal_axes && !caps.abs.contains_key(&ABS_RX) && !caps.abs.contains_key(&ABS_RY);
    let mut axes = BTreeMap::new();
    for (&code, &info) in &caps.abs {
        let axis = match code {
            ABS_GAS => Some(Axis::RightZ),
            ABS_BRAKE => Some(Axis::LeftZ),
            ABS_Z if right_stick_on_z => Some(Axis::RightStickX),
            ABS_RZ if right_stick_on_z => Some(Axis::RightStickY),
            // Triggers on the pedal axes, and the right stick on RX/RY: Z and RZ are unknown.
            ABS_Z | ABS_RZ if pedal_axes => None,
            _ => axis_for_code(code),
        };
        if let Some(axis) = axis {
            axes.insert(code, (axis, info));
        }
    }
    let has_axis = |a| axes.values().any(|&(axis, _)| axis == a);
    Ok(PadLayout {
        analogue_left: has_axis(Axis::LeftZ),
        analogue_right: has_axis(Axis::RightZ),
        xbox_letters,
        axes,
    })
}

/// How one gamepad's codes map to buttons and axes (from [`classify`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PadLayout {
    axes: BTreeMap<u16, (Axis, AbsInfo)>,
    xbox_letters: bool,
    analogue_left: bool,
    analogue_right: bool,
}

impl PadLayout {
    /// The button of a key code on this pad.
    pub fn button(&self, code: u16) -> Option<Button> {
        let b = button_for_code(code)?;
        Some(match b {
            // BTN_X (= BTN_NORTH) is the Xbox X button, on the left.
            Button::North if self.xbox_letters => Button::West,
            Button::West if self.xbox_letters => Button::North,
            b => b,
        })
    }

    /// The axis of an absolute-axis code on this pad, with its range.
    pub fn axis(&self, code: u16) -> Option<(Axis, AbsInfo)> {
        self.axes.get(&code).copied()
    }

    /// Whether the pad names its face buttons by the Xbox letters (`BTN_X` for X on the left).
    pub fn xbox_letters(&self) -> bool {
        self.xbox_letters
    }

    /// Whether the left and the right lower triggers are analogue axes (otherwise their buttons
    /// are the pedals, all or nothing).
    pub fn analogue_triggers(&self) -> (bool, bool) {
        (self.analogue_left, self.analogue_right)
    }
}

/// One event off a device node (`struct input_event` without its time stamp).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawEvent {
    /// `EV_SYN`, `EV_KEY`, `EV_ABS`, …
    pub kind: u16,
    /// The key, axis or `SYN_*` code.
    pub code: u16,
    /// The value: 1 pressed, 0 released, 2 repeated for a key; the position for an axis.
    pub value: i32,
}

impl RawEvent {
    /// An event of `kind`, `code` and `value`.
    pub const fn new(kind: u16, code: u16, value: i32) -> RawEvent {
        RawEvent { kind, code, value }
    }
}

/// How `struct input_event` lies in the bytes a device node gives: two time fields (seconds
/// and microseconds, each as wide as the platform's `long`), then the type (`u16`), the code
/// (`u16`) and the value (`i32`), in the machine's byte order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordFormat {
    /// Bytes of each of the two time fields: 8 on 64-bit Linux, 4 on 32-bit.
    pub time_bytes: usize,
    /// Little endian (x86, ARM) or big.
    pub little_endian: bool,
}

impl RecordFormat {
    /// 64-bit little-endian Linux (x86-64, aarch64): 24-byte records.
    pub const LINUX_64_LE: RecordFormat = RecordFormat {
        time_bytes: 8,
        little_endian: true,
    };

    /// This machine's layout.
    pub const NATIVE: RecordFormat = RecordFormat {
        time_bytes: std::mem::size_of::<usize>(),
        little_endian: cfg!(target_endian = "little"),
    };

    /// The bytes of one record.
    pub const fn size(self) -> usize {
        2 * self.time_bytes + 8
    }

    fn u16_at(self, b: &[u8], at: usize) -> Option<u16> {
        let bytes = [*b.get(at)?, *b.get(at + 1)?];
        Some(if self.little_endian {
            u16::from_le_bytes(bytes)
        } else {
            u16::from_be_bytes(bytes)
        })
    }

    fn i32_at(self, b: &[u8], at: usize) -> Option<i32> {
        let bytes = [
            *b.get(at)?,
            *b.get(at + 1)?,
            *b.get(at + 2)?,
            *b.get(at + 3)?,
        ];
        Some(if self.little_endian {
            i32::from_le_bytes(bytes)
        } else {
            i32::from_be_bytes(bytes)
        })
    }

    fn record(self, b: &[u8]) -> Option<RawEvent> {
        let at = 2 * self.time_bytes;
        Some(RawEvent {
            kind: self.u16_at(b, at)?,
            code: self.u16_at(b, at + 2)?,
            value: self.i32_at(b, at + 4)?,
        })
    }
}

/// A read ended inside a record (the kernel gives whole records, so this is a fault): the
/// part is ignored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a truncated input event ({got} of {want} bytes) at the end of a read, ignored")]
pub struct Truncated {
    /// The bytes there were.
    pub got: usize,
    /// The bytes of a record.
    pub want: usize,
}

/// The events in `bytes`, appended to `out`, record by record.
///
/// # Errors
/// [`Truncated`] when the bytes end inside a record; the whole records before it are in `out`.
pub fn parse_records(
    bytes: &[u8],
    format: RecordFormat,
    out: &mut Vec<RawEvent>,
) -> Result<(), Truncated> {
    let size = format.size();
    let records = bytes.chunks_exact(size);
    let rest = records.remainder().len();
    out.extend(records.filter_map(|r| format.record(r)));
    if rest == 0 {
        Ok(())
    } else {
        Err(Truncated {
            got: rest,
            want: size,
        })
    }
}

/// What a gamepad did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PadEvent {
    /// A button went down (the D-pad's hat too, turned into its direction's button).
    Pressed(Button),
    /// A button came up.
    Released(Button),
    /// An axis moved: sticks and the D-pad −1..1 (up and right positive), triggers 0..1.
    Axis(Axis, f64),
}

impl PadEvent {
    /// What the event does to the game: a pressed button's command, an axis into the pad's
    /// analogue state.
    pub fn apply(self, state: &mut Pad, commands: &mut Vec<Command>) {
        match self {
            PadEvent::Pressed(b) => {
                if let Some(c) = crate::input::button(b) {
                    commands.push(c);
                }
            }
            PadEvent::Released(_) => {}
            PadEvent::Axis(axis, value) => state.axis(axis, value),
        }
    }
}

/// The most events one frame (up to its `SYN_REPORT`) may hold; more is treated as a drop.
pub const MAX_FRAME: usize = 1024;

/// One gamepad's event stream decoded: events are held until their frame's `SYN_REPORT`, a
/// `SYN_DROPPED` throws away the frame and everything up to the next `SYN_REPORT` (and asks
/// for a resync: [`PadDecoder::take_resync`]), and the D-pad's hat turns into D-pad button
/// presses and releases.
#[derive(Debug, Clone)]
pub struct PadDecoder {
    layout: PadLayout,
    frame: Vec<RawEvent>,
    dropping: bool,
    resync: bool,
    /// The hat's x and y: −1, 0 or 1.
    hat: [i8; 2],
}

impl PadDecoder {
    /// A decoder for a pad of `layout`.
    pub fn new(layout: PadLayout) -> PadDecoder {
        PadDecoder {
            layout,
            frame: Vec::new(),
            dropping: false,
            resync: false,
            hat: [0; 2],
        }
    }

    /// The pad's layout.
    pub fn layout(&self) -> &PadLayout {
        &self.layout
    }

    /// Decodes `bytes` read off the device node, events appended to `out`.
    ///
    /// # Errors
    /// [`Truncated`] when the bytes end inside a record: the part is ignored, the whole records
    /// before it are decoded.
    pub fn feed_bytes(
        &mut self,
        bytes: &[u8],
        format: RecordFormat,
        out: &mut Vec<PadEvent>,
    ) -> Result<(), Truncated> {
        let mut raw = Vec::with_capacity(bytes.len() / format.size());
        let result = parse_records(bytes, format, &mut raw);
        for event in raw {
            self.feed(event, out);
        }
        result
    }

    /// Decodes one event; the frame's events go to `out` at its `SYN_REPORT`.
    pub fn feed(&mut self, event: RawEvent, out: &mut Vec<PadEvent>) {
        match (event.kind, event.code) {
            (EV_SYN, SYN_DROPPED) => {
                self.frame.clear();
                self.dropping = true;
            }
            (EV_SYN, SYN_REPORT) => {
                if self.dropping {
                    self.dropping = false;
                    self.resync = true;
                    self.frame.clear();
                    return;
                }
                let frame = std::mem::take(&mut self.frame);
                for e in &frame {
                    self.translate(*e, false, out);
                }
                self.frame = frame;
                self.frame.clear();
            }
            (EV_SYN, _) => {}
            _ if self.dropping => {}
            _ if self.frame.len() >= MAX_FRAME => {
                self.frame.clear();
                self.dropping = true;
            }
            _ => self.frame.push(event),
        }
    }

    /// Whether events were lost since the last call (a `SYN_DROPPED`, or a frame too long):
    /// the device's state should be read again and given to [`PadDecoder::resync`].
    pub fn take_resync(&mut self) -> bool {
        std::mem::take(&mut self.resync)
    }

    /// The device's state read afresh (at open, or after a drop): the axes' values and the keys
    /// held. Gives every axis's value, and the digital triggers' pedals; no button presses (a
    /// button held through a drop does not fire its command), though the hat's direction is
    /// taken, so that its release is right.
    pub fn resync(
        &mut self,
        abs: &[(u16, i32)],
        keys_down: &BTreeSet<u16>,
        out: &mut Vec<PadEvent>,
    ) {
        for &(code, value) in abs {
            self.translate(RawEvent::new(EV_ABS, code, value), true, out);
        }
        let (left, right) = self.layout.analogue_triggers();
        if !left {
            let on = keys_down.contains(&BTN_TL2);
            out.push(PadEvent::Axis(Axis::LeftZ, if on { 1.0 } else { 0.0 }));
        }
        if !right {
            let on = keys_down.contains(&BTN_TR2);
            out.push(PadEvent::Axis(Axis::RightZ, if on { 1.0 } else { 0.0 }));
        }
    }

    fn translate(&mut self, event: RawEvent, quiet: bool, out: &mut Vec<PadEvent>) {
        match event.kind {
            EV_KEY => {
                let Some(b) = self.layout.button(event.code) else {
                    return;
                };
                let down = match event.value {
                    0 => false,
                    1 => true,
                    // 2: autorepeat.
                    _ => return,
                };
                if !quiet {
                    out.push(if down {
                        PadEvent::Pressed(b)
                    } else {
                        PadEvent::Released(b)
                    });
                }
                // A pad without analogue triggers: their buttons are the pedals.
                let (left, right) = self.layout.analogue_triggers();
                let pedal = match b {
                    Button::LeftTrigger2 if !left => Some(Axis::LeftZ),
                    Button::RightTrigger2 if !right => Some(Axis::RightZ),
                    _ => None,
                };
                if let Some(axis) = pedal {
                    out.push(PadEvent::Axis(axis, if down { 1.0 } else { 0.0 }));
                }
            }
            EV_ABS => {
                let Some((axis, info)) = self.layout.axis(event.code) else {
                    return;
                };
                self.axis(axis, info, event.value, quiet, out);
            }
            _ => {}
        }
    }

    fn axis(
        &mut self,
        axis: Axis,
        info: AbsInfo,
        value: i32,
        quiet: bool,
        out: &mut Vec<PadEvent>,
    ) {
        let v = match axis {
            Axis::LeftZ | Axis::RightZ => normalise_trigger(value, info),
            // The kernel's y is down positive; ours is up positive.
            Axis::LeftStickY | Axis::RightStickY | Axis::DPadY => -normalise_stick(value, info),
            Axis::LeftStickX | Axis::RightStickX | Axis::DPadX => normalise_stick(value, info),
        };
        let hat = match axis {
            Axis::DPadX => Some((0, Button::DPadLeft, Button::DPadRight)),
            // The kernel's −1 (up) is our +1.
            Axis::DPadY => Some((1, Button::DPadDown, Button::DPadUp)),
            _ => None,
        };
        if let Some((i, negative, positive)) = hat {
            let direction: i8 = if v <= -0.5 {
                -1
            } else if v >= 0.5 {
                1
            } else {
                0
            };
            let old = self.hat[i];
            if old != direction {
                self.hat[i] = direction;
                if !quiet {
                    match old {
                        -1 => out.push(PadEvent::Released(negative)),
                        1 => out.push(PadEvent::Released(positive)),
                        _ => {}
                    }
                    match direction {
                        -1 => out.push(PadEvent::Pressed(negative)),
                        1 => out.push(PadEvent::Pressed(positive)),
                        _ => {}
                    }
                }
            }
        }
        out.push(PadEvent::Axis(axis, v));
    }
}

/// A capability bitmask as sysfs and `/proc/bus/input/devices` print it (`B: KEY=7cdb000000000000
/// 0 0 0 0`): hexadecimal words of `word_bits` bits (the kernel's `long`), the highest first.
/// `None` if a word is not hexadecimal.
pub fn parse_bitmask(text: &str, word_bits: u32) -> Option<BTreeSet<u16>> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut bits = BTreeSet::new();
    for (i, word) in words.iter().rev().enumerate() {
        let w = u64::from_str_radix(word, 16).ok()?;
        for bit in 0..word_bits.min(64) {
            if w & (1 << bit) != 0 {
                let code = i as u64 * u64::from(word_bits) + u64::from(bit);
                bits.insert(u16::try_from(code).ok()?);
            }
        }
    }
    Some(bits)
}
