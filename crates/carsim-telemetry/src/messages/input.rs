//! A car's raw controls for each step, as recorded.

use carsim_core::Controls;
use carsim_world::CarInput;
use serde::{Deserialize, Serialize};

use crate::write::json_write::JsonLine;

/// A car's raw controls for a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputMessage {
    /// The step these controls drove (0 = the first after GO).
    pub step: u64,
    /// Throttle pedal, 0..1.
    pub throttle: f64,
    /// Brake pedal, 0..1.
    pub brake: f64,
    /// Steering, −1..1.
    pub steer: f64,
    /// Shift up (manual gearbox).
    pub shift_up: bool,
    /// Shift down (manual gearbox).
    pub shift_down: bool,
    /// Put the car back on the road at its last gate.
    #[serde(default)]
    pub reset: bool,
    /// The pedals are analogue (a gamepad's triggers): not ramped.
    #[serde(default)]
    pub analog: bool,
}

impl InputMessage {
    /// The message of a car's input at a step.
    pub fn new(step: u64, input: &CarInput) -> Self {
        let c = &input.controls;
        InputMessage {
            step,
            throttle: c.throttle,
            brake: c.brake,
            steer: c.steer,
            shift_up: c.shift_up,
            shift_down: c.shift_down,
            reset: input.reset,
            analog: c.analog,
        }
    }

    /// Appends the message's JSON to `out`: the document serde writes, written directly like
    /// [`CarStateMessage::write_json`](crate::CarStateMessage::write_json) (the player's inputs are a message every step).
    pub fn write_json(&self, out: &mut Vec<u8>) {
        JsonLine::append(out, |json| {
            json.put(b"{\"step\":");
            json.int(self.step);
            json.float(b",\"throttle\":", self.throttle);
            json.float(b",\"brake\":", self.brake);
            json.float(b",\"steer\":", self.steer);
            json.flag(b",\"shift_up\":", self.shift_up);
            json.flag(b",\"shift_down\":", self.shift_down);
            json.flag(b",\"reset\":", self.reset);
            json.flag(b",\"analog\":", self.analog);
            json.put(b"}");
        });
    }

    /// The input: controls and reset request.
    pub fn input(&self) -> CarInput {
        CarInput {
            controls: Controls {
                throttle: self.throttle,
                brake: self.brake,
                steer: self.steer,
                shift_up: self.shift_up,
                shift_down: self.shift_down,
                analog: self.analog,
            },
            reset: self.reset,
        }
    }
}
