//! A controls script: time-stamped raw controls for a headless player.
//!
//! CSV with a header line `time,throttle,brake,steer` (seconds from GO, then the raw pedal and
//! steering values); each line holds until the next one. Blank lines and lines starting with `#`
//! are skipped. The controls still pass through the car's weighted-input shaping.

use carsim_core::Controls;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The largest script accepted, bytes.
pub const MAX_SCRIPT_BYTES: usize = 16 << 20;

/// Why a script was refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{origin}:{line}: {message}")]
pub struct ScriptError {
    /// The file.
    pub origin: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// A parsed script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlsScript {
    entries: Vec<(f64, Controls)>,
}

impl ControlsScript {
    /// Parses script text; `origin` is named in errors.
    ///
    /// # Errors
    /// [`ScriptError`] with the line: a missing or wrong header, a field that is not a number,
    /// a pedal out of 0..1, steering out of −1..1, a time that goes back, an oversized text.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScriptError> {
        let fail = |line: usize, message: String| ScriptError {
            origin: origin.to_owned(),
            line,
            message,
        };
        if text.len() > MAX_SCRIPT_BYTES {
            return Err(fail(
                1,
                format!(
                    "the script is {} bytes; at most {MAX_SCRIPT_BYTES} are accepted",
                    text.len()
                ),
            ));
        }
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((n, header)) = lines.next() else {
            return Err(fail(
                1,
                "the script is empty; it needs the header time,throttle,brake,steer".to_owned(),
            ));
        };
        let columns: Vec<&str> = header.split(',').map(str::trim).collect();
        if columns != ["time", "throttle", "brake", "steer"] {
            return Err(fail(
                n + 1,
                format!("the header is {header:?}; expected time,throttle,brake,steer"),
            ));
        }
        let mut entries: Vec<(f64, Controls)> = Vec::new();
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != 4 {
                return Err(fail(
                    n + 1,
                    format!(
                        "{} fields; expected 4 (time,throttle,brake,steer)",
                        fields.len()
                    ),
                ));
            }
            let mut values = [0.0; 4];
            for (k, (field, name)) in fields
                .iter()
                .zip(["time", "throttle", "brake", "steer"])
                .enumerate()
            {
                let v: f64 = field
                    .parse()
                    .map_err(|_| fail(n + 1, format!("{name} {field:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(fail(n + 1, format!("{name} is {v}, not a finite number")));
                }
                values[k] = v;
            }
            let [time, throttle, brake, steer] = values;
            if !(0.0..=1.0).contains(&throttle)
                || !(0.0..=1.0).contains(&brake)
                || !(-1.0..=1.0).contains(&steer)
            {
                return Err(fail(
                    n + 1,
                    "throttle and brake must lie in 0..1 and steer in −1..1".to_owned(),
                ));
            }
            if entries.last().is_some_and(|(t, _)| time < *t) {
                return Err(fail(
                    n + 1,
                    format!("time {time} goes back before the previous line"),
                ));
            }
            entries.push((
                time,
                Controls {
                    throttle,
                    brake,
                    steer,
                    ..Controls::default()
                },
            ));
        }
        Ok(ControlsScript { entries })
    }

    /// The controls in force at `time` (released before the first line).
    pub fn controls_at(&self, time: f64) -> Controls {
        let i = self.entries.partition_point(|(t, _)| *t <= time);
        if i == 0 {
            Controls::default()
        } else {
            self.entries[i - 1].1
        }
    }
}
