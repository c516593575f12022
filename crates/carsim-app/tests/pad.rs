//! The gamepads' decoding, on the bytes and capability bits real kernels give: which devices
//! are pads (an Xbox 360 and One pad on xpad, a DualShock 4 on hid-playstation, and not a
//! keyboard, a mouse, or the DualShock's motion sensors and touchpad), their streams of
//! `struct input_event` records decoded to buttons and normalised axes (values worked out by
//! hand), SYN_DROPPED, and a truncated record.

use std::collections::{BTreeMap, BTreeSet};

use carsim_app::input::{Axis, Button, Command, Pad};
use carsim_app::pad::Pads;
use carsim_app::pad::decode::codes::*;
use carsim_app::pad::decode::{
    AbsInfo, Capabilities, NotAPad, PadDecoder, PadEvent, PadLayout, RawEvent, RecordFormat,
    Truncated, classify, normalise_stick, normalise_trigger, parse_bitmask, parse_records,
};

// ---------------------------------------------------------------------------------------------
// Kernel records, as a 64-bit little-endian machine reads them off /dev/input/eventN.

/// One `struct input_event`: tv_sec (i64), tv_usec (i64), type (u16), code (u16), value (i32).
fn record(sec: i64, usec: i64, kind: u16, code: u16, value: i32) -> Vec<u8> {
    let mut r = Vec::with_capacity(24);
    r.extend_from_slice(&sec.to_le_bytes());
    r.extend_from_slice(&usec.to_le_bytes());
    r.extend_from_slice(&kind.to_le_bytes());
    r.extend_from_slice(&code.to_le_bytes());
    r.extend_from_slice(&value.to_le_bytes());
    assert_eq!(r.len(), 24);
    r
}

/// A stream of records: `(type, code, value)` each, the time stamps counting up by 4 ms.
fn stream(events: &[(u16, u16, i32)]) -> Vec<u8> {
    let mut bytes = Vec::new();
    for (i, &(kind, code, value)) in events.iter().enumerate() {
        let usec = 4_000 * i as i64;
        bytes.extend(record(1_700_000_000, usec, kind, code, value));
    }
    bytes
}

const SYN: (u16, u16, i32) = (EV_SYN, SYN_REPORT, 0);
const DROPPED: (u16, u16, i32) = (EV_SYN, SYN_DROPPED, 0);

fn key(code: u16, value: i32) -> (u16, u16, i32) {
    (EV_KEY, code, value)
}

fn abs(code: u16, value: i32) -> (u16, u16, i32) {
    (EV_ABS, code, value)
}

fn decode(decoder: &mut PadDecoder, events: &[(u16, u16, i32)]) -> Vec<PadEvent> {
    let mut out = Vec::new();
    decoder
        .feed_bytes(&stream(events), RecordFormat::LINUX_64_LE, &mut out)
        .expect("whole records");
    out
}

// ---------------------------------------------------------------------------------------------
// Devices, as /proc/bus/input/devices (and sysfs) print their capability bits on a 64-bit
// kernel, with the ranges their drivers give.

fn bits(mask: &str) -> BTreeSet<u16> {
    parse_bitmask(mask, 64).expect("a bitmask")
}

fn device(
    key: &str,
    abs_mask: &str,
    prop: &str,
    range: impl Fn(u16) -> AbsInfo,
    vendor: u16,
    driver: &str,
) -> Capabilities {
    Capabilities {
        keys: bits(key),
        abs: bits(abs_mask).into_iter().map(|c| (c, range(c))).collect(),
        props: bits(prop),
        vendor,
        driver: Some(driver.to_owned()),
    }
}

/// xpad's ranges: sticks −32768..32767 (fuzz 16, flat 128), triggers 0..`trigger_max`, the hat
/// −1..1.
fn xpad_range(trigger_max: i32) -> impl Fn(u16) -> AbsInfo {
    move |code| match code {
        ABS_X | ABS_Y | ABS_RX | ABS_RY => AbsInfo::new(-32768, 32767, 128),
        ABS_Z | ABS_RZ => AbsInfo::new(0, trigger_max, 0),
        _ => AbsInfo::new(-1, 1, 0),
    }
}

/// "Microsoft X-Box 360 pad" (045e:028e, xpad): B: PROP=0, EV=20000b,
/// KEY=7cdb000000000000 0 0 0 0, ABS=3003f, FF=107030000 0.
fn xbox_360() -> Capabilities {
    device(
        "7cdb000000000000 0 0 0 0",
        "3003f",
        "0",
        xpad_range(255),
        0x045e,
        "xpad",
    )
}

/// "Microsoft X-Box One pad" (045e:02ea, xpad): as the 360 pad, the triggers 0..1023.
fn xbox_one() -> Capabilities {
    device(
        "7cdb000000000000 0 0 0 0",
        "3003f",
        "0",
        xpad_range(1023),
        0x045e,
        "xpad",
    )
}

/// "Sony Interactive Entertainment Wireless Controller" (054c:09cc, hid-playstation):
/// PROP=0, EV=20000b, KEY=7fdb000000000000 0 0 0 0 (L2 and R2 as buttons too), ABS=3003f,
/// sticks and triggers 0..255, the hat −1..1.
fn dualshock_4() -> Capabilities {
    device(
        "7fdb000000000000 0 0 0 0",
        "3003f",
        "0",
        |code| match code {
            ABS_HAT0X | ABS_HAT0Y => AbsInfo::new(-1, 1, 0),
            _ => AbsInfo::new(0, 255, 0),
        },
        0x054c,
        "playstation",
    )
}

/// "... Wireless Controller Motion Sensors": PROP=40 (INPUT_PROP_ACCELEROMETER), EV=19,
/// ABS=3f (accelerometer x, y, z and gyroscope rx, ry, rz), MSC=20; no keys.
fn dualshock_4_motion() -> Capabilities {
    device(
        "0",
        "3f",
        "40",
        |code| match code {
            ABS_X | ABS_Y | ABS_Z => AbsInfo::new(-32768, 32767, 0),
            _ => AbsInfo::new(-2_097_152, 2_097_152, 0),
        },
        0x054c,
        "playstation",
    )
}

/// "... Wireless Controller Touchpad": PROP=5 (pointer, buttonpad), EV=b,
/// KEY=2420 10000 0 0 0 0 (BTN_LEFT, BTN_TOOL_FINGER, BTN_TOUCH, BTN_TOOL_DOUBLETAP),
/// ABS=260800000000003 (x, y and the multitouch slots).
fn dualshock_4_touchpad() -> Capabilities {
    device(
        "2420 10000 0 0 0 0",
        "260800000000003",
        "5",
        |code| match code {
            ABS_Y => AbsInfo::new(0, 941, 0),
            _ => AbsInfo::new(0, 1919, 0),
        },
        0x054c,
        "playstation",
    )
}

/// "AT Translated Set 2 keyboard": PROP=0, EV=120013,
/// KEY=402000000 3803078f800d001 feffffdfffefffff fffffffffffffffe, MSC=10, LED=7.
fn keyboard() -> Capabilities {
    device(
        "402000000 3803078f800d001 feffffdfffefffff fffffffffffffffe",
        "0",
        "0",
        |_| AbsInfo::default(),
        0x0001,
        "atkbd",
    )
}

/// "Logitech USB Optical Mouse": PROP=0, EV=17, KEY=ff0000 0 0 0 0, REL=903, MSC=10.
fn mouse() -> Capabilities {
    device(
        "ff0000 0 0 0 0",
        "0",
        "0",
        |_| AbsInfo::default(),
        0x046d,
        "usbhid",
    )
}

fn layout(caps: &Capabilities) -> PadLayout {
    classify(caps).expect("a gamepad")
}

// ---------------------------------------------------------------------------------------------

#[test]
fn the_capability_bits_parse_as_the_kernel_prints_them() {
    // The 360 pad's keys: A, B, X, Y, the shoulders, Back, Start, Guide, the sticks' buttons.
    let expected: BTreeSet<u16> = [
        0x130, 0x131, 0x133, 0x134, 0x136, 0x137, 0x13a, 0x13b, 0x13c, 0x13d, 0x13e,
    ]
    .into_iter()
    .collect();
    assert_eq!(xbox_360().keys, expected);
    // The axes: x, y, z, rx, ry, rz and the hat.
    assert_eq!(
        bits("3003f").into_iter().collect::<Vec<_>>(),
        vec![0, 1, 2, 3, 4, 5, 0x10, 0x11]
    );
    // The DualShock adds L2 and R2 as buttons.
    let ds4 = dualshock_4().keys;
    assert_eq!(
        ds4.difference(&expected).copied().collect::<Vec<_>>(),
        [0x138, 0x139]
    );
    // 32-bit words, the highest first, and a word that is not hexadecimal.
    assert_eq!(
        parse_bitmask("2608000 3", 32).map(|b| b.into_iter().collect::<Vec<_>>()),
        Some(vec![0, 1, 0x2f, 0x35, 0x36, 0x39])
    );
    assert_eq!(
        bits("260800000000003"),
        parse_bitmask("2608000 3", 32).expect("bits")
    );
    assert_eq!(parse_bitmask("12 zz", 64), None);
    assert_eq!(parse_bitmask("", 64), Some(BTreeSet::new()));
    // FF=107030000 0: FF_RUMBLE among the effects of xpad and hid-playstation.
    assert!(bits("107030000 0").contains(&FF_RUMBLE));
}

#[test]
fn xbox_and_dualshock_pads_are_gamepads_and_the_rest_are_not() {
    let x360 = layout(&xbox_360());
    let one = layout(&xbox_one());
    let ds4 = layout(&dualshock_4());
    for pad in [&x360, &one] {
        assert!(pad.xbox_letters(), "xpad names X and Y by their letters");
        assert_eq!(pad.analogue_triggers(), (true, true));
        assert_eq!(pad.axis(ABS_RX).map(|a| a.0), Some(Axis::RightStickX));
        assert_eq!(pad.axis(ABS_RY).map(|a| a.0), Some(Axis::RightStickY));
        assert_eq!(pad.axis(ABS_Z).map(|a| a.0), Some(Axis::LeftZ));
        assert_eq!(pad.axis(ABS_RZ).map(|a| a.0), Some(Axis::RightZ));
        assert_eq!(pad.axis(ABS_HAT0X).map(|a| a.0), Some(Axis::DPadX));
        // xpad's BTN_X (0x133, = BTN_NORTH) is the X button, on the left; BTN_Y is Y, on top.
        assert_eq!(pad.button(BTN_NORTH), Some(Button::West));
        assert_eq!(pad.button(BTN_WEST), Some(Button::North));
    }
    assert_eq!(
        one.axis(ABS_RZ).map(|a| a.1),
        Some(AbsInfo::new(0, 1023, 0))
    );
    assert!(!ds4.xbox_letters());
    assert_eq!(ds4.analogue_triggers(), (true, true));
    assert_eq!(ds4.button(BTN_NORTH), Some(Button::North), "triangle");
    assert_eq!(ds4.button(BTN_WEST), Some(Button::West), "square");
    assert_eq!(ds4.button(BTN_TL2), Some(Button::LeftTrigger2));

    assert_eq!(classify(&keyboard()), Err(NotAPad::NoGamepadButtons));
    assert_eq!(classify(&mouse()), Err(NotAPad::NoGamepadButtons));
    assert_eq!(classify(&dualshock_4_motion()), Err(NotAPad::Accelerometer));
    assert_eq!(
        classify(&dualshock_4_touchpad()),
        Err(NotAPad::NoGamepadButtons)
    );
    // Without the accelerometer property, the motion sensors are still no pad: no buttons.
    let mut motion = dualshock_4_motion();
    motion.props.clear();
    assert_eq!(classify(&motion), Err(NotAPad::NoGamepadButtons));
    // Gamepad buttons but no stick.
    let mut no_stick = xbox_360();
    no_stick.abs.remove(&ABS_Y);
    assert_eq!(classify(&no_stick), Err(NotAPad::NoStick));
}

#[test]
fn the_standard_codes_map_to_the_buttons_and_axes() {
    let ds4 = layout(&dualshock_4());
    let buttons = [
        (BTN_SOUTH, Button::South),
        (BTN_EAST, Button::East),
        (BTN_NORTH, Button::North),
        (BTN_WEST, Button::West),
        (BTN_TL, Button::LeftTrigger),
        (BTN_TR, Button::RightTrigger),
        (BTN_TL2, Button::LeftTrigger2),
        (BTN_TR2, Button::RightTrigger2),
        (BTN_SELECT, Button::Select),
        (BTN_START, Button::Start),
        (BTN_MODE, Button::Mode),
        (BTN_THUMBL, Button::LeftThumb),
        (BTN_THUMBR, Button::RightThumb),
        (BTN_DPAD_UP, Button::DPadUp),
        (BTN_DPAD_DOWN, Button::DPadDown),
        (BTN_DPAD_LEFT, Button::DPadLeft),
        (BTN_DPAD_RIGHT, Button::DPadRight),
    ];
    for (code, b) in buttons {
        assert_eq!(ds4.button(code), Some(b), "{code:#x}");
    }
    assert_eq!(ds4.button(0x132), None, "BTN_C");
    assert_eq!(ds4.button(0x110), None, "BTN_LEFT");
    let axes = [
        (ABS_X, Axis::LeftStickX),
        (ABS_Y, Axis::LeftStickY),
        (ABS_Z, Axis::LeftZ),
        (ABS_RX, Axis::RightStickX),
        (ABS_RY, Axis::RightStickY),
        (ABS_RZ, Axis::RightZ),
        (ABS_HAT0X, Axis::DPadX),
        (ABS_HAT0Y, Axis::DPadY),
    ];
    for (code, a) in axes {
        assert_eq!(ds4.axis(code).map(|x| x.0), Some(a), "{code:#x}");
    }
    // An Xbox pad over Bluetooth (hid-microsoft): the right stick on Z/RZ, the triggers on
    // BRAKE/GAS.
    let bt = Capabilities {
        keys: xbox_360().keys,
        abs: [
            (ABS_X, AbsInfo::new(0, 65535, 0)),
            (ABS_Y, AbsInfo::new(0, 65535, 0)),
            (ABS_Z, AbsInfo::new(0, 65535, 0)),
            (ABS_RZ, AbsInfo::new(0, 65535, 0)),
            (ABS_GAS, AbsInfo::new(0, 1023, 0)),
            (ABS_BRAKE, AbsInfo::new(0, 1023, 0)),
            (ABS_HAT0X, AbsInfo::new(-1, 1, 0)),
            (ABS_HAT0Y, AbsInfo::new(-1, 1, 0)),
        ]
        .into_iter()
        .collect::<BTreeMap<_, _>>(),
        vendor: VENDOR_MICROSOFT,
        driver: Some("microsoft".to_owned()),
        ..Capabilities::default()
    };
    let bt = layout(&bt);
    assert_eq!(bt.axis(ABS_Z).map(|a| a.0), Some(Axis::RightStickX));
    assert_eq!(bt.axis(ABS_RZ).map(|a| a.0), Some(Axis::RightStickY));
    assert_eq!(bt.axis(ABS_BRAKE).map(|a| a.0), Some(Axis::LeftZ));
    assert_eq!(bt.axis(ABS_GAS).map(|a| a.0), Some(Axis::RightZ));
    assert!(bt.xbox_letters());
}

#[test]
fn axes_normalise_by_their_ranges_and_flat_zones() {
    // xpad's stick: centre 0, flat 128; the rest of each half scaled to 0..1.
    let xpad = AbsInfo::new(-32768, 32767, 128);
    assert_eq!(normalise_stick(0, xpad), 0.0);
    assert_eq!(normalise_stick(128, xpad), 0.0);
    assert_eq!(normalise_stick(-128, xpad), 0.0);
    assert_eq!(normalise_stick(129, xpad), 1.0 / 32639.0);
    assert_eq!(normalise_stick(-129, xpad), -1.0 / 32640.0);
    assert_eq!(normalise_stick(16384, xpad), 16256.0 / 32639.0);
    assert_eq!(normalise_stick(32767, xpad), 1.0);
    assert_eq!(normalise_stick(-32768, xpad), -1.0);
    // The DualShock's: 0..255, centre 128.
    let ds4 = AbsInfo::new(0, 255, 0);
    assert_eq!(normalise_stick(128, ds4), 0.0);
    assert_eq!(normalise_stick(255, ds4), 1.0);
    assert_eq!(normalise_stick(0, ds4), -1.0);
    assert_eq!(normalise_stick(64, ds4), -0.5);
    assert_eq!(normalise_stick(192, ds4), 64.0 / 127.0);
    assert_eq!(normalise_stick(127, ds4), -1.0 / 128.0);
    // The hat.
    let hat = AbsInfo::new(-1, 1, 0);
    assert_eq!(
        [-1, 0, 1].map(|v| normalise_stick(v, hat)),
        [-1.0, 0.0, 1.0]
    );
    // Triggers: 0..1023 (Xbox One), 0..255, and a flat zone.
    let one = AbsInfo::new(0, 1023, 0);
    assert_eq!(normalise_trigger(0, one), 0.0);
    assert_eq!(normalise_trigger(1023, one), 1.0);
    assert_eq!(normalise_trigger(512, one), 512.0 / 1023.0);
    assert_eq!(normalise_trigger(255, AbsInfo::new(0, 255, 0)), 1.0);
    let flat = AbsInfo::new(0, 255, 15);
    assert_eq!(normalise_trigger(15, flat), 0.0);
    assert_eq!(normalise_trigger(16, flat), 1.0 / 240.0);
    assert_eq!(normalise_trigger(255, flat), 1.0);
    // Out of range is clamped; an empty or inverted range is at rest.
    assert_eq!(normalise_stick(40000, xpad), 1.0);
    assert_eq!(normalise_stick(-40000, xpad), -1.0);
    assert_eq!(
        normalise_stick(i32::MIN, AbsInfo::new(i32::MIN, i32::MAX, 0)),
        -1.0
    );
    assert_eq!(
        normalise_stick(i32::MAX, AbsInfo::new(i32::MIN, i32::MAX, 0)),
        1.0
    );
    assert_eq!(normalise_trigger(2000, one), 1.0);
    assert_eq!(normalise_trigger(-5, one), 0.0);
    assert_eq!(normalise_stick(3, AbsInfo::new(5, 5, 0)), 0.0);
    assert_eq!(normalise_stick(3, AbsInfo::new(10, 0, 0)), 0.0);
    assert_eq!(normalise_trigger(3, AbsInfo::new(10, 0, 0)), 0.0);
    // A flat zone wider than the range.
    assert_eq!(normalise_stick(1, AbsInfo::new(-1, 1, 5)), 0.0);
    assert_eq!(normalise_trigger(1, AbsInfo::new(0, 1, 5)), 0.0);
}

#[test]
fn an_xbox_pad_presses_a_moves_the_stick_pulls_the_trigger_and_the_hat() {
    let mut pad = PadDecoder::new(layout(&xbox_one()));
    let out = decode(
        &mut pad,
        &[
            key(BTN_SOUTH, 1),
            SYN,
            key(BTN_SOUTH, 0),
            SYN,
            abs(ABS_X, 16384),
            abs(ABS_Y, -32768),
            SYN,
            abs(ABS_RZ, 512),
            SYN,
            abs(ABS_RZ, 1023),
            SYN,
            abs(ABS_HAT0X, -1),
            SYN,
            abs(ABS_HAT0X, 1),
            SYN,
            abs(ABS_HAT0X, 0),
            SYN,
            // The X and Y buttons (BTN_X = 0x133, BTN_Y = 0x134).
            key(0x133, 1),
            key(0x134, 1),
            SYN,
        ],
    );
    use PadEvent::*;
    assert_eq!(
        out,
        vec![
            Pressed(Button::South),
            Released(Button::South),
            Axis(carsim_app::input::Axis::LeftStickX, 16256.0 / 32639.0),
            // Up is positive.
            Axis(carsim_app::input::Axis::LeftStickY, 1.0),
            Axis(carsim_app::input::Axis::RightZ, 512.0 / 1023.0),
            Axis(carsim_app::input::Axis::RightZ, 1.0),
            Pressed(Button::DPadLeft),
            Axis(carsim_app::input::Axis::DPadX, -1.0),
            Released(Button::DPadLeft),
            Pressed(Button::DPadRight),
            Axis(carsim_app::input::Axis::DPadX, 1.0),
            Released(Button::DPadRight),
            Axis(carsim_app::input::Axis::DPadX, 0.0),
            Pressed(Button::West),
            Pressed(Button::North),
        ]
    );
    // What the game makes of it: A chooses, the hat moves in the menus, X puts the car back,
    // Y changes the camera; the stick steers right and the trigger is full throttle.
    let mut state = Pad::default();
    let mut commands = Vec::new();
    for e in out {
        e.apply(&mut state, &mut commands);
    }
    assert_eq!(
        commands,
        [
            Command::Select,
            Command::Left,
            Command::Right,
            Command::Reset,
            Command::Camera
        ]
    );
    assert_eq!(state.stick_x, 16256.0 / 32639.0);
    assert_eq!(state.right_trigger, 1.0);
    assert_eq!(state.left_trigger, 0.0);
    let c = state.controls();
    assert_eq!(c.throttle, 1.0);
    assert!(c.steer < 0.0, "stick right steers right");
}

#[test]
fn a_dualshock_4_centres_on_128_and_its_trigger_buttons_do_not_override_the_axes() {
    let mut pad = PadDecoder::new(layout(&dualshock_4()));
    let out = decode(
        &mut pad,
        &[
            abs(ABS_X, 128),
            abs(ABS_Y, 128),
            SYN,
            abs(ABS_X, 255),
            SYN,
            abs(ABS_X, 0),
            SYN,
            abs(ABS_X, 192),
            abs(ABS_RY, 64),
            SYN,
            // L2 pulled half way (the button reports on its own) then full.
            abs(ABS_Z, 128),
            key(BTN_TL2, 1),
            SYN,
            abs(ABS_Z, 255),
            SYN,
            // The hat up: the kernel's −1.
            abs(ABS_HAT0Y, -1),
            SYN,
            // Triangle, square.
            key(BTN_NORTH, 1),
            SYN,
            key(BTN_WEST, 1),
            SYN,
        ],
    );
    use PadEvent::*;
    use carsim_app::input::Axis as A;
    assert_eq!(
        out,
        vec![
            Axis(A::LeftStickX, 0.0),
            Axis(A::LeftStickY, 0.0),
            Axis(A::LeftStickX, 1.0),
            Axis(A::LeftStickX, -1.0),
            Axis(A::LeftStickX, 64.0 / 127.0),
            // 64 is half way up from the centre.
            Axis(A::RightStickY, 0.5),
            Axis(A::LeftZ, 128.0 / 255.0),
            Pressed(Button::LeftTrigger2),
            Axis(A::LeftZ, 1.0),
            Pressed(Button::DPadUp),
            Axis(A::DPadY, 1.0),
            Pressed(Button::North),
            Pressed(Button::West),
        ]
    );
    let mut state = Pad::default();
    let mut commands = Vec::new();
    for e in out {
        e.apply(&mut state, &mut commands);
    }
    assert_eq!(commands, [Command::Up, Command::Camera, Command::Reset]);
    assert_eq!(state.left_trigger, 1.0);
    assert_eq!(state.stick_x, 64.0 / 127.0);
}

#[test]
fn a_pad_without_analogue_triggers_brakes_with_its_trigger_buttons() {
    // A Switch Pro controller (hid-nintendo): ZL and ZR are buttons, the D-pad buttons too.
    let caps = Capabilities {
        keys: [
            BTN_SOUTH,
            BTN_EAST,
            BTN_NORTH,
            BTN_WEST,
            BTN_TL,
            BTN_TR,
            BTN_TL2,
            BTN_TR2,
            BTN_SELECT,
            BTN_START,
            BTN_MODE,
            BTN_DPAD_UP,
            BTN_DPAD_DOWN,
            BTN_DPAD_LEFT,
            BTN_DPAD_RIGHT,
        ]
        .into_iter()
        .collect(),
        abs: [ABS_X, ABS_Y, ABS_RX, ABS_RY]
            .into_iter()
            .map(|c| (c, AbsInfo::new(-32767, 32767, 500)))
            .collect(),
        vendor: 0x057e,
        driver: Some("nintendo".to_owned()),
        ..Capabilities::default()
    };
    let l = layout(&caps);
    assert_eq!(l.analogue_triggers(), (false, false));
    let mut pad = PadDecoder::new(l);
    let out = decode(
        &mut pad,
        &[
            key(BTN_TL2, 1),
            SYN,
            key(BTN_DPAD_DOWN, 1),
            SYN,
            key(BTN_TL2, 0),
            SYN,
        ],
    );
    use PadEvent::*;
    use carsim_app::input::Axis as A;
    assert_eq!(
        out,
        vec![
            Pressed(Button::LeftTrigger2),
            Axis(A::LeftZ, 1.0),
            Pressed(Button::DPadDown),
            Released(Button::LeftTrigger2),
            Axis(A::LeftZ, 0.0),
        ]
    );
    // Centre −32767..32767 is 0; past the flat zone of 500, (1000 − 500) / (32767 − 500).
    assert_eq!(
        decode(&mut pad, &[abs(ABS_X, 1000), SYN]),
        vec![Axis(A::LeftStickX, 500.0 / 32267.0)]
    );
}

#[test]
fn events_wait_for_their_frames_report_and_key_repeats_are_no_presses() {
    let mut pad = PadDecoder::new(layout(&xbox_360()));
    // A frame split across two reads.
    assert_eq!(decode(&mut pad, &[key(BTN_START, 1), abs(ABS_Z, 255)]), []);
    let out = decode(&mut pad, &[key(BTN_START, 2), SYN]);
    use PadEvent::*;
    assert_eq!(
        out,
        vec![
            Pressed(Button::Start),
            Axis(carsim_app::input::Axis::LeftZ, 1.0)
        ]
    );
    // Events of other types, and unknown codes, are nothing.
    assert_eq!(
        decode(
            &mut pad,
            &[(0x04, 0x04, 589_825), key(0x2c0, 1), abs(0x28, 3), SYN]
        ),
        []
    );
}

#[test]
fn after_syn_dropped_events_are_thrown_away_until_the_next_report_and_a_resync_is_asked() {
    let mut pad = PadDecoder::new(layout(&xbox_one()));
    let mut out = Vec::new();
    let bytes = stream(&[
        abs(ABS_X, 32767),
        SYN,
        // A frame begun, then the buffer overran: this frame and the next are lost.
        abs(ABS_X, -32768),
        DROPPED,
        key(BTN_SOUTH, 1),
        abs(ABS_RZ, 1023),
        abs(ABS_HAT0X, -1),
        SYN,
        abs(ABS_RZ, 0),
        SYN,
    ]);
    pad.feed_bytes(&bytes, RecordFormat::LINUX_64_LE, &mut out)
        .expect("whole records");
    use PadEvent::*;
    use carsim_app::input::Axis as A;
    assert_eq!(out, vec![Axis(A::LeftStickX, 1.0), Axis(A::RightZ, 0.0)]);
    assert!(pad.take_resync(), "the state must be read again");
    assert!(!pad.take_resync(), "once");
    // The resync: the device's axes now (the hat held left), A held; no press comes of it.
    out.clear();
    let keys: BTreeSet<u16> = [BTN_SOUTH].into_iter().collect();
    pad.resync(
        &[(ABS_X, 0), (ABS_RZ, 1023), (ABS_HAT0X, -1)],
        &keys,
        &mut out,
    );
    assert_eq!(
        out,
        vec![
            Axis(A::LeftStickX, 0.0),
            Axis(A::RightZ, 1.0),
            Axis(A::DPadX, -1.0)
        ]
    );
    // The hat's release after the resync is the left's.
    assert_eq!(
        decode(&mut pad, &[abs(ABS_HAT0X, 0), SYN]),
        vec![Released(Button::DPadLeft), Axis(A::DPadX, 0.0)]
    );
    // A drop at the very end of a read: nothing until the report after it.
    assert_eq!(decode(&mut pad, &[abs(ABS_X, 100), DROPPED]), []);
    assert_eq!(decode(&mut pad, &[key(BTN_EAST, 1), SYN]), []);
    assert!(pad.take_resync());
    assert_eq!(
        decode(&mut pad, &[key(BTN_EAST, 1), SYN]),
        vec![Pressed(Button::East)]
    );
}

#[test]
fn a_pad_without_analogue_triggers_resyncs_its_pedals_from_the_keys_held() {
    let caps = Capabilities {
        keys: [BTN_SOUTH, BTN_TL2, BTN_TR2].into_iter().collect(),
        abs: [ABS_X, ABS_Y]
            .into_iter()
            .map(|c| (c, AbsInfo::new(-100, 100, 0)))
            .collect(),
        ..Capabilities::default()
    };
    let mut pad = PadDecoder::new(layout(&caps));
    let mut out = Vec::new();
    let keys: BTreeSet<u16> = [BTN_TR2].into_iter().collect();
    pad.resync(&[(ABS_X, -50)], &keys, &mut out);
    use carsim_app::input::Axis as A;
    assert_eq!(
        out,
        vec![
            PadEvent::Axis(A::LeftStickX, -0.5),
            PadEvent::Axis(A::LeftZ, 0.0),
            PadEvent::Axis(A::RightZ, 1.0),
        ]
    );
}

#[test]
fn a_truncated_record_is_reported_and_ignored() {
    let mut bytes = stream(&[key(BTN_SOUTH, 1), SYN]);
    let whole = bytes.len();
    bytes.extend(&record(1, 2, EV_KEY, BTN_EAST, 1)[..10]);
    let mut raw = Vec::new();
    assert_eq!(
        parse_records(&bytes, RecordFormat::LINUX_64_LE, &mut raw),
        Err(Truncated { got: 10, want: 24 })
    );
    assert_eq!(
        raw,
        vec![
            RawEvent::new(EV_KEY, BTN_SOUTH, 1),
            RawEvent::new(EV_SYN, SYN_REPORT, 0)
        ]
    );
    // Through the decoder: the whole records decoded, the part ignored, and a whole record
    // after it is read as it should be.
    let mut pad = PadDecoder::new(layout(&xbox_360()));
    let mut out = Vec::new();
    let e = pad.feed_bytes(&bytes, RecordFormat::LINUX_64_LE, &mut out);
    assert_eq!(e, Err(Truncated { got: 10, want: 24 }));
    assert!(e.is_err_and(|t| t.to_string().contains("10 of 24 bytes")));
    assert_eq!(out, vec![PadEvent::Pressed(Button::South)]);
    out.clear();
    pad.feed_bytes(
        &stream(&[key(BTN_EAST, 1), SYN]),
        RecordFormat::LINUX_64_LE,
        &mut out,
    )
    .expect("whole");
    assert_eq!(out, vec![PadEvent::Pressed(Button::East)]);
    // Less than one record, and nothing.
    assert_eq!(
        parse_records(&bytes[..whole][..23], RecordFormat::LINUX_64_LE, &mut raw),
        Err(Truncated { got: 23, want: 24 })
    );
    assert_eq!(
        parse_records(&[], RecordFormat::LINUX_64_LE, &mut raw),
        Ok(())
    );
}

#[test]
fn records_are_read_in_the_layout_asked() {
    assert_eq!(RecordFormat::LINUX_64_LE.size(), 24);
    #[cfg(all(
        target_os = "linux",
        target_pointer_width = "64",
        target_endian = "little"
    ))]
    assert_eq!(RecordFormat::NATIVE, RecordFormat::LINUX_64_LE);
    // 32-bit little endian: 16-byte records.
    let format = RecordFormat {
        time_bytes: 4,
        little_endian: true,
    };
    assert_eq!(format.size(), 16);
    let mut r = Vec::new();
    r.extend_from_slice(&7u32.to_le_bytes());
    r.extend_from_slice(&9u32.to_le_bytes());
    r.extend_from_slice(&EV_ABS.to_le_bytes());
    r.extend_from_slice(&ABS_RZ.to_le_bytes());
    r.extend_from_slice(&(-3i32).to_le_bytes());
    // And big endian.
    let big = RecordFormat {
        time_bytes: 8,
        little_endian: false,
    };
    let mut b = Vec::new();
    b.extend_from_slice(&7i64.to_be_bytes());
    b.extend_from_slice(&9i64.to_be_bytes());
    b.extend_from_slice(&EV_KEY.to_be_bytes());
    b.extend_from_slice(&BTN_MODE.to_be_bytes());
    b.extend_from_slice(&1i32.to_be_bytes());
    let mut raw = Vec::new();
    parse_records(&r, format, &mut raw).expect("whole");
    parse_records(&b, big, &mut raw).expect("whole");
    assert_eq!(
        raw,
        vec![
            RawEvent::new(EV_ABS, ABS_RZ, -3),
            RawEvent::new(EV_KEY, BTN_MODE, 1)
        ]
    );
}

#[test]
fn a_flood_of_events_without_a_report_is_treated_as_a_drop() {
    let mut pad = PadDecoder::new(layout(&xbox_360()));
    let flood: Vec<_> = (0..carsim_app::pad::decode::MAX_FRAME + 5)
        .map(|i| abs(ABS_X, i as i32))
        .chain([SYN])
        .collect();
    assert_eq!(decode(&mut pad, &flood), []);
    assert!(pad.take_resync());
    assert_eq!(
        decode(&mut pad, &[key(BTN_SOUTH, 1), SYN]),
        vec![PadEvent::Pressed(Button::South)]
    );
}

#[test]
fn the_pads_open_poll_and_rumble_without_any_pad() {
    // Whatever this machine has (no /dev/input at all, in a container), nothing panics.
    let mut notices = Vec::new();
    let mut pads = Pads::open(|m| notices.push(m));
    let mut commands = Vec::new();
    pads.poll(|m| notices.push(m), &mut commands);
    pads.rumble(30.0);
    pads.rumble(f64::NAN);
    #[cfg(not(target_os = "linux"))]
    assert_eq!(
        notices,
        ["no gamepad support on this system: keyboard only"]
    );
    if !std::path::Path::new("/dev/input").exists() {
        assert_eq!(commands, []);
        assert_eq!(pads.state, Pad::default());
    }
}
