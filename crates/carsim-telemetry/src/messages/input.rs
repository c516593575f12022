//! A car's raw controls for each step, as recorded.

use carsim_core::Controls;
use carsim_world::CarInput;
use serde::{Deserialize, Serialize};

use super::fields::recorded_message;

recorded_message! {
    /// A car's raw controls for a step.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct InputMessage as "carsim.Inputs" {
        /// The step these controls drove (0 = the first after GO).
        step: u64 = 1,
        /// Raw throttle pedal, 0..1.
        throttle: f64 = 2,
        /// Raw brake pedal, 0..1.
        brake: f64 = 3,
        /// Raw steering, −1..1, positive left.
        steer: f64 = 4,
        /// Shift up (manual gearbox).
        shift_up: bool = 5,
        /// Shift down (manual gearbox).
        shift_down: bool = 6,
        /// Put the car back on the road at its last gate.
        [serde(default)]
        reset: bool = 7,
        /// The pedals are analogue (a gamepad's triggers): not ramped.
        [serde(default)]
        analog: bool = 8,
    }
}

impl InputMessage {
    /// The message of a car's input at a step.
    pub fn of(step: u64, input: &CarInput) -> Self {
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

    /// The message in JSON `bytes`: the fast path for what [`InputMessage::write_json`]
    /// writes, serde for anything else.
    pub(crate) fn read_json(bytes: &[u8]) -> Result<Self, serde_json::Error> {
        match Self::read_json_layout(bytes) {
            Some(input) => Ok(input),
            None => serde_json::from_slice(bytes),
        }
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

impl InputMessage {
    /// The message in `bytes`, encoded in `format`; the error says what is wrong.
    pub(crate) fn decode(bytes: &[u8], format: super::RecordFormat) -> Result<Self, String> {
        match format {
            super::RecordFormat::Protobuf => Self::read_protobuf(bytes).map_err(|e| e.to_string()),
            super::RecordFormat::Json => Self::read_json(bytes).map_err(|e| e.to_string()),
        }
    }
}
