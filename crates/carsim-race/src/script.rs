//! A controls script: time-stamped raw controls for a headless player.
//!
//! CSV with a header line `time,throttle,brake,steer` (seconds from GO, then the raw pedal and
//! steering values; the columns in any order); each line holds until the next one. Blank lines
//! and lines starting with `#` are skipped. What spreadsheets write is read too: a byte-order
//! mark, quoted fields, `;` or tab separators (with `;`, decimal commas). The controls still pass through the car's weighted-input shaping.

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
        // What spreadsheets write: a UTF-8 byte-order mark, `;` (with decimal commas) or tabs
        // between fields, quoted headers.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let first = text
            .lines()
            .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some(header) = first else {
            return Err(fail(
                1,
                "the script is empty; it needs the header time,throttle,brake,steer".to_owned(),
            ));
        };
        let delimiter = if header.contains(';') {
            b';'
        } else if header.contains('\t') && !header.contains(',') {
            b'\t'
        } else {
            b','
        };
        let decimal_comma = delimiter != b',';
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let line_of = |pos: Option<&csv::Position>| pos.map_or(1, |p| p.line() as usize);
        let names: Vec<String> = reader
            .headers()
            .map_err(|e| {
                fail(
                    line_of(e.position()),
                    format!("cannot read the header: {e}"),
                )
            })?
            .iter()
            .map(|h| h.to_ascii_lowercase())
            .collect();
        let header_line = text.lines().position(|l| l == header).map_or(1, |i| i + 1);
        // The four columns in any order.
        const COLUMNS: [&str; 4] = ["time", "throttle", "brake", "steer"];
        let mut index = [0usize; 4];
        let mut sorted = names.clone();
        sorted.sort();
        let mut wanted = COLUMNS.map(str::to_owned).to_vec();
        wanted.sort();
        if sorted != wanted {
            return Err(fail(
                header_line,
                format!(
                    "the header is {header:?}; expected time,throttle,brake,steer (in any order)"
                ),
            ));
        }
        for (k, name) in COLUMNS.iter().enumerate() {
            index[k] = names.iter().position(|n| n == name).unwrap_or(k);
        }
        let mut entries: Vec<(f64, Controls)> = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| fail(line_of(e.position()), e.to_string()))?;
            let n = line_of(record.position());
            if record.len() != 4 {
                return Err(fail(
                    n,
                    format!(
                        "{} fields; expected 4 (time,throttle,brake,steer)",
                        record.len()
                    ),
                ));
            }
            let mut values = [0.0; 4];
            for (k, name) in COLUMNS.iter().enumerate() {
                let field = &record[index[k]];
                let number = if decimal_comma {
                    field.replace(',', ".")
                } else {
                    field.to_owned()
                };
                let v: f64 = number
                    .parse()
                    .map_err(|_| fail(n, format!("{name} {field:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(fail(n, format!("{name} is {v}, not a finite number")));
                }
                values[k] = v;
            }
            let [time, throttle, brake, steer] = values;
            if !(0.0..=1.0).contains(&throttle)
                || !(0.0..=1.0).contains(&brake)
                || !(-1.0..=1.0).contains(&steer)
            {
                return Err(fail(
                    n,
                    "throttle and brake must lie in 0..1 and steer in −1..1".to_owned(),
                ));
            }
            if entries.last().is_some_and(|(t, _)| time < *t) {
                return Err(fail(
                    n,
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
