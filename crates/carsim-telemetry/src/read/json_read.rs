//! Reading back the state and input messages that [`CarStateMessage::write_json`] and
//! [`InputMessage::write_json`] write, directly (each message's reader is made from its field
//! list, with this cursor): the keys in their order, numbers parsed with
//! the standard library's exact float parser. serde's JSON reader took three quarters of a
//! verification's time (about 4 µs a state message); this takes a fraction of it. Anything
//! else — other key orders, spaces, escapes, files from other writers — gives `None`, and
//! the caller falls back to serde, so the result is always the one serde gives.

#[cfg(doc)]
use crate::messages::{CarStateMessage, InputMessage};

/// A position in a message's bytes.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `bytes`.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Cursor { bytes, at: 0 }
    }

    /// Expects the key `key` (its quotes and colon included), after a comma unless it is the
    /// object's first.
    #[inline(always)]
    pub(crate) fn key(&mut self, key: &[u8]) -> Option<()> {
        if self.at > 0 && self.bytes.get(self.at - 1) != Some(&b'{') {
            self.expect(b",")?;
        }
        self.expect(key)
    }

    /// Expects exactly `text` next.
    #[inline(always)]
    pub(crate) fn expect(&mut self, text: &[u8]) -> Option<()> {
        let end = self.at + text.len();
        (self.bytes.get(self.at..end)? == text).then(|| self.at = end)
    }

    /// The run of bytes from here that `accept` accepts (whatever follows is checked by
    /// the next key or the end).
    #[inline(always)]
    pub(crate) fn run(&mut self, accept: impl Fn(u8) -> bool) -> Option<&'a str> {
        let start = self.at;
        while self.bytes.get(self.at).is_some_and(|&b| accept(b)) {
            self.at += 1;
        }
        let text = self.bytes.get(start..self.at).filter(|t| !t.is_empty())?;
        // ASCII only, so always UTF-8; checked anyway rather than assumed.
        std::str::from_utf8(text).ok()
    }

    /// A JSON number: only its characters (so `NaN` or `inf`, which Rust would parse, are
    /// refused as JSON refuses them).
    #[inline(always)]
    pub(crate) fn float(&mut self, key: &[u8]) -> Option<f64> {
        self.expect(key)?;
        let start = self.at;
        if let Some((value, end)) = exact_decimal(self.bytes, start) {
            self.at = end;
            return Some(value);
        }
        self.run(|b| matches!(b, b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E'))?
            .parse()
            .ok()
    }

    #[inline(always)]
    pub(crate) fn int(&mut self, key: &[u8]) -> Option<u64> {
        self.expect(key)?;
        let start = self.at;
        let mut value: u64 = 0;
        while let Some(digit) = self.bytes.get(self.at).filter(|b| b.is_ascii_digit()) {
            value = value
                .checked_mul(10)?
                .checked_add(u64::from(digit - b'0'))?;
            self.at += 1;
        }
        (self.at > start).then_some(value)
    }

    #[inline(always)]
    pub(crate) fn flag(&mut self, key: &[u8]) -> Option<bool> {
        self.expect(key)?;
        if self.expect(b"true").is_some() {
            Some(true)
        } else {
            self.expect(b"false").map(|()| false)
        }
    }

    /// The end of the message.
    pub(crate) fn end(&mut self) -> Option<()> {
        self.expect(b"}")?;
        (self.at == self.bytes.len()).then_some(())
    }
}

/// The largest integer below which every integer is a double, 2^53.
const EXACT_INTEGERS: u64 = 1 << 53;
/// Powers of ten that are doubles exactly.
const EXACT_POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A plain decimal (`-123.456`, no exponent) whose digits form an integer below 2^53, read
/// at `start`: then digits / 10^k is one correctly rounded division of two exact doubles
/// (Clinger's fast path), the very value a correct parser gives. `None` for anything else,
/// which the standard parser then reads.
#[inline(always)]
fn exact_decimal(bytes: &[u8], start: usize) -> Option<(f64, usize)> {
    let mut at = start;
    let negative = bytes.get(at) == Some(&b'-');
    if negative {
        at += 1;
    }
    let mut digits: u64 = 0;
    let mut count = 0;
    let mut fraction = None;
    loop {
        match bytes.get(at) {
            Some(&b @ b'0'..=b'9') => {
                digits = digits * 10 + u64::from(b - b'0');
                count += 1;
                if count > 16 {
                    return None;
                }
            }
            Some(b'.') if fraction.is_none() => fraction = Some(count),
            Some(b'e' | b'E' | b'+' | b'-' | b'.') => return None,
            _ => break,
        }
        at += 1;
    }
    let decimals = count - fraction.unwrap_or(count);
    if count == 0 || digits >= EXACT_INTEGERS || fraction == Some(count) {
        return None;
    }
    let magnitude = digits as f64 / EXACT_POWERS[decimals];
    Some((if negative { -magnitude } else { magnitude }, at))
}

#[cfg(test)]
mod tests {
    use std::borrow::Cow;

    use super::*;
    use crate::messages::{CarStateMessage, InputMessage};

    fn state(bytes: &[u8]) -> Option<CarStateMessage> {
        CarStateMessage::read_json_layout(bytes)
    }

    fn input(bytes: &[u8]) -> Option<InputMessage> {
        InputMessage::read_json_layout(bytes)
    }

    fn sample() -> CarStateMessage {
        CarStateMessage {
            step: 12,
            time: 0.12,
            x: -3.25,
            y: 1e-7,
            z: 1234.5678,
            heading: -0.0,
            pitch: 0.1 + 0.2,
            roll: f64::MIN_POSITIVE,
            speed: 65.3,
            acceleration: -9.81,
            rpm: 7199.999999999,
            gear: -1,
            gear_label: Cow::Borrowed("R"),
            throttle: 1.0,
            brake: 0.0,
            steer: -1.0,
            wheel_angle: 0.523,
            grounded: true,
            lateral_slip: 1e300,
            wheelspin: false,
            lap: 3,
            gate: 7,
            distance: 2980.0,
            position: 2,
            rubber_band: Some(1.05),
            ..CarStateMessage::default()
        }
    }

    fn same_bits(a: &CarStateMessage, b: &CarStateMessage) -> bool {
        serde_json::to_string(a).unwrap() == serde_json::to_string(b).unwrap()
            && a.heading.to_bits() == b.heading.to_bits()
    }

    #[test]
    fn what_the_writer_writes_reads_back_as_serde_reads_it() {
        for rubber_band in [Some(1.05), None] {
            let m = CarStateMessage {
                rubber_band,
                ..sample()
            };
            let mut bytes = Vec::new();
            m.write_json(&mut bytes);
            let fast = state(&bytes).expect("the writer's own layout");
            let serde: CarStateMessage = serde_json::from_slice(&bytes).unwrap();
            assert!(same_bits(&fast, &serde) && same_bits(&fast, &m), "{fast:?}");
        }
        let i = InputMessage {
            step: 4,
            throttle: 0.25,
            brake: 1.0,
            steer: -0.3,
            shift_up: true,
            shift_down: false,
            reset: true,
            analog: false,
        };
        let mut bytes = Vec::new();
        i.write_json(&mut bytes);
        assert_eq!(input(&bytes), Some(i));
    }

    #[test]
    fn the_fast_decimal_path_gives_the_standard_parsers_bits() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut buffer = zmij::Buffer::new();
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let scale = [1e-3, 0.1, 1.0, 100.0, 1e4, 1e7][(state % 6) as usize];
            let v = (state >> 11) as f64 / (1u64 << 53) as f64 * scale - scale / 2.0;
            for text in [buffer.format_finite(v).to_owned(), format!("{v:.3}")] {
                let parsed: f64 = text.parse().unwrap();
                if let Some((fast, end)) = exact_decimal(text.as_bytes(), 0) {
                    assert_eq!(fast.to_bits(), parsed.to_bits(), "{text}");
                    assert_eq!(end, text.len());
                }
            }
        }
        for text in ["0", "-0.0", "1.5", "12345678901234.5", "0.000001"] {
            let (fast, _) = exact_decimal(text.as_bytes(), 0).unwrap();
            assert_eq!(
                fast.to_bits(),
                text.parse::<f64>().unwrap().to_bits(),
                "{text}"
            );
        }
        for text in [
            "1e5",
            "1.2.3",
            "-",
            ".",
            "1.",
            "12345678901234567",
            "9007199254740993",
        ] {
            assert!(exact_decimal(text.as_bytes(), 0).is_none(), "{text}");
        }
    }

    #[test]
    fn anything_else_is_left_to_serde() {
        let mut bytes = Vec::new();
        sample().write_json(&mut bytes);
        let text = String::from_utf8(bytes).unwrap();
        for other in [
            text.replace("\"x\":-3.25", "\"x\": -3.25"),
            text.replace("\"x\":-3.25", "\"x\":NaN"),
            text.replace("\"x\":-3.25", "\"x\":inf"),
            text.replace("\"gear_label\":\"R\"", "\"gear_label\":\"\\u0052\""),
            text.replace("\"step\":12", "\"step\":-12"),
            format!("{text} "),
            text[..text.len() - 1].to_owned(),
        ] {
            assert!(state(other.as_bytes()).is_none(), "{other}");
        }
    }
}
