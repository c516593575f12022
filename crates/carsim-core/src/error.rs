//! Errors of the car model: bad parameter files and impossible values.

use thiserror::Error;

/// Why a set of car parameters was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamsError {
    /// The TOML text could not be parsed or does not have the expected fields.
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// Where the text came from (a file path, or a name such as `<built-in>`).
        origin: String,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column of the offending text.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A value is out of its physical range.
    #[error("{origin}: invalid car parameter `{field}`: {reason}")]
    Invalid {
        /// Where the parameters came from.
        origin: String,
        /// The dotted path of the field, such as `drivetrain.gear_ratios[2]`.
        field: String,
        /// Why the value is impossible.
        reason: String,
    },
}

impl ParamsError {
    /// The same error with a different origin (used when the caller knows the file name).
    pub fn with_origin(self, new_origin: &str) -> Self {
        match self {
            ParamsError::Syntax {
                line,
                column,
                message,
                ..
            } => ParamsError::Syntax {
                origin: new_origin.to_owned(),
                line,
                column,
                message,
            },
            ParamsError::Invalid { field, reason, .. } => ParamsError::Invalid {
                origin: new_origin.to_owned(),
                field,
                reason,
            },
        }
    }
}

/// Converts a byte offset in `text` into a 1-based (line, column) pair (for parse errors).
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit('\n')
        .next()
        .map_or(0, |tail| tail.chars().count())
        + 1;
    (line, column)
}

/// A number as messages show it: as written for everyday magnitudes, in scientific notation
/// beyond them, so `1e300` reads as `1e300` and not as 301 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let everyday = x == 0.0 || (1e-4..1e9).contains(&x.abs());
        if !x.is_finite() || everyday {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Short;

    #[test]
    fn short_numbers_stay_short() {
        assert_eq!(Short(1e300).to_string(), "1e300");
        assert_eq!(Short(-2.5e-300).to_string(), "-2.5e-300");
        assert_eq!(
            Short(f64::MAX).to_string().len(),
            "1.7976931348623157e308".len()
        );
        assert_eq!(Short(1352.5).to_string(), "1352.5");
        assert_eq!(Short(0.0).to_string(), "0");
        assert_eq!(Short(f64::NAN).to_string(), "NaN");
        assert_eq!(Short(123456789.0).to_string(), "123456789");
        assert_eq!(Short(2e9).to_string(), "2e9");
    }
}
