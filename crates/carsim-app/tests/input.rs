//! Every key and gamepad binding to raw controls and commands, and how keys and pads combine.

use carsim_app::input::{
    Axis, Button, Command, DEAD_ZONE, Hold, Keyboard, Pad, Rumble, button, combine, key, rumble_for,
};
use carsim_core::Controls;
use winit::keyboard::KeyCode;

#[test]
fn every_key_binding() {
    use Command::*;
    use KeyCode::*;
    let table: &[(KeyCode, Option<Hold>, Option<Command>)] = &[
        (KeyW, Some(Hold::Throttle), None),
        (ArrowUp, Some(Hold::Throttle), Some(Up)),
        (KeyS, Some(Hold::Brake), None),
        (ArrowDown, Some(Hold::Brake), Some(Down)),
        (KeyA, Some(Hold::Left), None),
        (ArrowLeft, Some(Hold::Left), Some(Left)),
        (KeyD, Some(Hold::Right), None),
        (ArrowRight, Some(Hold::Right), Some(Right)),
        (Space, None, Some(Restart)),
        (Escape, None, Some(Command::Pause)),
        (Enter, None, Some(Command::Select)),
        (NumpadEnter, None, Some(Command::Select)),
        (Backspace, None, Some(Back)),
        (KeyC, None, Some(Camera)),
        (KeyQ, None, Some(ShiftDown)),
        (KeyE, None, Some(ShiftUp)),
        (KeyR, None, Some(Reset)),
        (KeyX, None, None),
        (F1, None, None),
    ];
    for &(code, hold, command) in table {
        assert_eq!(key(code), (hold, command), "{code:?}");
    }
}

#[test]
fn every_gamepad_button() {
    use Command::*;
    let table = [
        (Button::Start, Some(Pause)),
        (Button::Select, Some(Restart)),
        (Button::North, Some(Camera)),
        (Button::West, Some(Reset)),
        (Button::RightTrigger, Some(ShiftUp)),
        (Button::LeftTrigger, Some(ShiftDown)),
        (Button::DPadUp, Some(Up)),
        (Button::DPadDown, Some(Down)),
        (Button::DPadLeft, Some(Left)),
        (Button::DPadRight, Some(Right)),
        (Button::South, Some(Select)),
        (Button::East, Some(Back)),
        // The analogue triggers are pedals, not commands.
        (Button::RightTrigger2, None),
        (Button::LeftTrigger2, None),
    ];
    for (b, command) in table {
        assert_eq!(button(b), command, "{b:?}");
    }
}

#[test]
fn held_keys_give_full_pedals_and_steering_and_release_cleanly() {
    let mut keys = Keyboard::default();
    assert_eq!(keys.controls(), Controls::default());
    keys.set(Hold::Throttle, true);
    keys.set(Hold::Left, true);
    let c = keys.controls();
    assert_eq!(
        (c.throttle, c.brake, c.steer, c.analog),
        (1.0, 0.0, 1.0, false)
    );
    keys.set(Hold::Right, true);
    assert_eq!(keys.controls().steer, 0.0, "both ways at once cancel");
    keys.set(Hold::Left, false);
    assert_eq!(keys.controls().steer, -1.0);
    // W and Up both held: releasing one keeps the throttle on.
    keys.set(Hold::Throttle, true);
    keys.set(Hold::Throttle, false);
    assert_eq!(keys.controls().throttle, 1.0);
    keys.set(Hold::Throttle, false);
    assert_eq!(keys.controls().throttle, 0.0);
    keys.set(Hold::Brake, true);
    assert_eq!(keys.controls().brake, 1.0);
    // Focus lost: nothing stays held; a stray release does not go negative.
    keys.release_all();
    keys.set(Hold::Brake, false);
    assert_eq!(keys.controls(), Controls::default());
}

#[test]
fn a_pad_gives_analogue_pedals_and_stick_steering_outside_its_dead_zone() {
    let mut pad = Pad::default();
    pad.trigger(Button::RightTrigger2, 0.25);
    pad.trigger(Button::LeftTrigger2, 0.5);
    pad.axis(Axis::LeftStickX, DEAD_ZONE * 0.9);
    let c = pad.controls();
    assert_eq!(
        (c.throttle, c.brake, c.steer, c.analog),
        (0.25, 0.5, 0.0, true)
    );
    // Stick right is steering right (negative): the dead zone taken off, full at the end.
    pad.axis(Axis::LeftStickX, 1.0);
    assert_eq!(pad.controls().steer, -1.0);
    pad.axis(Axis::LeftStickX, -1.0);
    assert_eq!(pad.controls().steer, 1.0);
    pad.axis(Axis::LeftStickX, -(DEAD_ZONE + (1.0 - DEAD_ZONE) / 2.0));
    assert!((pad.controls().steer - 0.5).abs() < 1e-12);
    // Out-of-range values are clamped; triggers reported as axes count too.
    pad.axis(Axis::RightZ, 1.7);
    pad.axis(Axis::LeftZ, -0.3);
    pad.axis(Axis::LeftStickY, 1.0);
    let c = pad.controls();
    assert_eq!((c.throttle, c.brake), (1.0, 0.0));
}

#[test]
fn keys_and_a_pad_combine() {
    let keys = Controls {
        throttle: 1.0,
        steer: 1.0,
        ..Controls::default()
    };
    let idle_pad = Pad::default().controls();
    // No triggers pressed: the keys' pedals, ramped (not analogue).
    let c = combine(&keys, &idle_pad);
    assert_eq!((c.throttle, c.steer, c.analog), (1.0, 1.0, false));
    // A trigger pressed: the pad's pedals, straight through.
    let mut pad = Pad::default();
    pad.trigger(Button::LeftTrigger2, 0.4);
    pad.axis(Axis::LeftStickX, 1.0);
    let c = combine(&keys, &pad.controls());
    assert_eq!((c.throttle, c.brake, c.analog), (0.0, 0.4, true));
    assert_eq!(c.steer, 1.0, "a held steering key wins over the stick");
    let c = combine(&Controls::default(), &pad.controls());
    assert_eq!(c.steer, -1.0, "the stick steers when no key does");
}

#[test]
fn rumble_grows_with_the_impact_speed() {
    assert_eq!(rumble_for(0.5), None, "a scrape does not rumble");
    assert_eq!(rumble_for(f64::NAN), None);
    let soft = rumble_for(2.0).unwrap();
    let hard = rumble_for(15.0).unwrap();
    assert!((soft.strength - 0.1).abs() < 1e-12);
    assert!((hard.strength - 0.75).abs() < 1e-12);
    assert!(hard.ms > soft.ms);
    assert_eq!(
        rumble_for(40.0),
        Some(Rumble {
            strength: 1.0,
            ms: 300
        })
    );
}
