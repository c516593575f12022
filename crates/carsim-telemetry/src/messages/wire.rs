//! The protobuf wire format of the per-step messages, written and read by hand.
//!
//! Why by hand and not with `prost`'s derive: proto3 leaves a field out when it equals its
//! default, and `-0.0 == 0.0`, so a prost struct would drop the sign of a negative zero and a
//! verification would no longer be bit for bit. Here every field is always written, in field
//! order, so a message's bytes are a function of its values (a verification compares bytes).
//! Any protobuf reader decodes these messages with the schema in the file: the tests run
//! Python's, Node's and prost's.
//!
//! Reading follows protobuf's rules, so that messages from other writers read too: a missing
//! field has its default value (other writers leave out zeros), and a field the reader does not
//! know is skipped (a later carsim may add fields). Anything else that is wrong — a value cut
//! short, a length past the end, a known field with the wrong wire type, a value out of its
//! range — is an error that says what and where, never a panic.

use std::borrow::Cow;

use crate::write::json_write::JsonLine;

/// A protobuf wire type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WireType {
    Varint = 0,
    Fixed64 = 1,
    Len = 2,
    Fixed32 = 5,
}

impl WireType {
    fn of(bits: u64) -> Option<WireType> {
        Some(match bits {
            0 => WireType::Varint,
            1 => WireType::Fixed64,
            2 => WireType::Len,
            5 => WireType::Fixed32,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            WireType::Varint => "a varint",
            WireType::Fixed64 => "64-bit",
            WireType::Len => "length-delimited",
            WireType::Fixed32 => "32-bit",
        }
    }
}

/// What is wrong with a protobuf message, at which byte.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    /// The message ends inside a value.
    #[error("it ends inside {what} at byte {at} (a truncated message)")]
    Truncated {
        /// What was being read.
        what: &'static str,
        /// Where, from the message's start.
        at: usize,
    },
    /// A varint longer than ten bytes.
    #[error("the varint at byte {at} runs past ten bytes")]
    VarintTooLong {
        /// Where.
        at: usize,
    },
    /// A length that runs past the end of the message.
    #[error("field {number} at byte {at} says {length} bytes follow, but only {left} do")]
    LengthPastEnd {
        /// The field's number.
        number: u32,
        /// Where its value starts.
        at: usize,
        /// The length it claims.
        length: u64,
        /// The bytes left.
        left: usize,
    },
    /// A wire type protobuf does not have (or the deprecated groups).
    #[error(
        "field {number} at byte {at} has wire type {bits}, which is not one protobuf messages use"
    )]
    UnknownWireType {
        /// The field's number.
        number: u64,
        /// Where its key is.
        at: usize,
        /// The wire type's bits.
        bits: u64,
    },
    /// A field number outside protobuf's range (0, or past 2²⁹−1).
    #[error("field number {number} at byte {at} is not a valid protobuf field number")]
    BadNumber {
        /// The number.
        number: u64,
        /// Where its key is.
        at: usize,
    },
    /// A known field with another wire type than its schema's.
    #[error("field `{field}` is {found}, but its schema says {expected}")]
    WrongWireType {
        /// The field.
        field: &'static str,
        /// What the message has.
        found: &'static str,
        /// What the schema says.
        expected: &'static str,
    },
    /// A value outside its field's range.
    #[error("field `{field}` is {value}, outside its range")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The value, as read.
        value: i128,
    },
    /// A string that is not UTF-8.
    #[error("field `{field}` is not UTF-8 text")]
    NotUtf8 {
        /// The field.
        field: &'static str,
    },
}

/// One message's protobuf, written into a slice sized for it beforehand (as
/// [`JsonLine`] does for JSON): no capacity check per byte, on the hot path of recording.
pub(crate) struct ProtoLine<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl ProtoLine<'_> {
    /// Writes a message of at most `room` bytes at the end of `out`, then cuts `out` to its
    /// length.
    #[inline(always)]
    pub(crate) fn append(out: &mut Vec<u8>, room: usize, write: impl FnOnce(&mut ProtoLine<'_>)) {
        let start = out.len();
        out.resize(start + room, 0);
        let mut line = ProtoLine {
            buf: &mut out[start..],
            len: 0,
        };
        write(&mut line);
        let len = line.len;
        out.truncate(start + len);
    }

    #[inline(always)]
    fn byte(&mut self, byte: u8) {
        self.buf[self.len] = byte;
        self.len += 1;
    }

    #[inline(always)]
    fn bytes(&mut self, bytes: &[u8]) {
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }

    /// A varint (at most ten bytes).
    #[inline(always)]
    fn varint(&mut self, mut value: u64) {
        while value >= 0x80 {
            self.byte((value as u8) | 0x80);
            value >>= 7;
        }
        self.byte(value as u8);
    }

    /// A field's key: its number and wire type (at most five bytes).
    #[inline(always)]
    fn key(&mut self, number: u32, wire: WireType) {
        self.varint((u64::from(number) << 3) | wire as u64);
    }
}

/// The most bytes a field of a fixed-size type takes: a key of up to five bytes and a value of
/// up to ten.
pub(crate) const FIELD_ROOM: usize = 15;

/// A position in a message's bytes.
pub(crate) struct WireReader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The number of the field being read.
    number: u32,
}

impl<'a> WireReader<'a> {
    /// A reader of `bytes` from their start.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        WireReader {
            bytes,
            at: 0,
            number: 0,
        }
    }

    fn varint(&mut self, what: &'static str) -> Result<u64, WireError> {
        let start = self.at;
        let mut value = 0u64;
        for shift in (0..70).step_by(7) {
            let Some(&byte) = self.bytes.get(self.at) else {
                return Err(WireError::Truncated { what, at: start });
            };
            self.at += 1;
            if shift == 63 && byte > 1 {
                return Err(WireError::VarintTooLong { at: start });
            }
            value |= u64::from(byte & 0x7f) << shift;
            if byte < 0x80 {
                return Ok(value);
            }
        }
        Err(WireError::VarintTooLong { at: start })
    }

    /// The next field's number and wire type; `None` at the end of the message.
    pub(crate) fn key(&mut self) -> Result<Option<(u32, WireType)>, WireError> {
        if self.at == self.bytes.len() {
            return Ok(None);
        }
        let at = self.at;
        let key = self.varint("a field's key")?;
        let number = key >> 3;
        if number == 0 || number >= 1 << 29 {
            return Err(WireError::BadNumber { number, at });
        }
        let bits = key & 7;
        let wire = WireType::of(bits).ok_or(WireError::UnknownWireType { number, at, bits })?;
        self.number = number as u32;
        Ok(Some((self.number, wire)))
    }

    fn fixed<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], WireError> {
        let bytes = self
            .bytes
            .get(self.at..self.at + N)
            .ok_or(WireError::Truncated { what, at: self.at })?;
        self.at += N;
        // The slice is exactly N bytes long.
        Ok(bytes.try_into().unwrap_or([0; N]))
    }

    fn length_delimited(&mut self) -> Result<&'a [u8], WireError> {
        let length = self.varint("a length")?;
        let left = self.bytes.len() - self.at;
        if length > left as u64 {
            return Err(WireError::LengthPastEnd {
                number: self.number,
                at: self.at,
                length,
                left,
            });
        }
        let value = &self.bytes[self.at..self.at + length as usize];
        self.at += length as usize;
        Ok(value)
    }

    /// Skips the value of the field just keyed, one this reader does not know.
    pub(crate) fn skip(&mut self, wire: WireType) -> Result<(), WireError> {
        match wire {
            WireType::Varint => self.varint("a varint").map(drop),
            WireType::Fixed64 => self.fixed::<8>("a 64-bit value").map(drop),
            WireType::Fixed32 => self.fixed::<4>("a 32-bit value").map(drop),
            WireType::Len => self.length_delimited().map(drop),
        }
    }
}

/// The protobuf type of a field, as the schema declares it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ProtoType {
    Double,
    Uint64,
    Uint32,
    Sint32,
    Bool,
    String,
}

impl ProtoType {
    /// Its name in a `.proto` file.
    #[cfg(test)]
    pub(crate) fn name(self) -> &'static str {
        match self {
            ProtoType::Double => "double",
            ProtoType::Uint64 => "uint64",
            ProtoType::Uint32 => "uint32",
            ProtoType::Sint32 => "sint32",
            ProtoType::Bool => "bool",
            ProtoType::String => "string",
        }
    }

    fn wire(self) -> WireType {
        match self {
            ProtoType::Double => WireType::Fixed64,
            ProtoType::String => WireType::Len,
            _ => WireType::Varint,
        }
    }
}

/// A Rust type that a recorded message's field may have, and how it is recorded: in protobuf
/// (its type, writing and reading) and in JSON (its schema type, writing and the fast reader).
pub(crate) trait FieldValue: Sized {
    /// Its protobuf type.
    const PROTO: ProtoType;
    /// Whether it may be absent (protobuf's `optional`, JSON's `null`).
    const OPTIONAL: bool = false;
    /// Its JSON Schema type.
    const JSON: &'static str;

    /// Writes it as field `number`.
    fn put(&self, number: u32, out: &mut ProtoLine<'_>);
    /// The most bytes [`FieldValue::put`] writes for it.
    #[inline(always)]
    fn room(&self) -> usize {
        FIELD_ROOM
    }
    /// Reads it; the key, of wire type `wire`, has been read.
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError>;
    /// Its value when the field is missing: protobuf's default.
    fn absent() -> Self;

    /// Appends its JSON value.
    fn write_json(&self, json: &mut JsonLine<'_>);
    /// Reads the JSON value that [`FieldValue::write_json`] writes; `None` for anything else.
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self>;

    /// Its value, if it is a quantity that must be finite and bounded.
    fn quantity(&self) -> Option<f64> {
        None
    }
}

fn check_wire(found: WireType, ty: ProtoType, field: &'static str) -> Result<(), WireError> {
    if found == ty.wire() {
        Ok(())
    } else {
        Err(WireError::WrongWireType {
            field,
            found: found.name(),
            expected: ty.wire().name(),
        })
    }
}

/// Reads an unsigned varint field and converts it to `T`.
fn take_unsigned<T: TryFrom<u64>>(
    reader: &mut WireReader<'_>,
    wire: WireType,
    ty: ProtoType,
    field: &'static str,
) -> Result<T, WireError> {
    check_wire(wire, ty, field)?;
    let value = reader.varint("a varint")?;
    T::try_from(value).map_err(|_| WireError::OutOfRange {
        field,
        value: i128::from(value),
    })
}

impl FieldValue for f64 {
    const PROTO: ProtoType = ProtoType::Double;
    const JSON: &'static str = "number";

    fn absent() -> Self {
        0.0
    }

    #[inline(always)]
    fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
        out.key(number, WireType::Fixed64);
        out.bytes(&self.to_bits().to_le_bytes());
    }
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError> {
        check_wire(wire, Self::PROTO, field)?;
        Ok(f64::from_bits(u64::from_le_bytes(
            reader.fixed::<8>("a 64-bit value")?,
        )))
    }
    fn write_json(&self, json: &mut JsonLine<'_>) {
        json.float(b"", *self);
    }
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
        cursor.float(b"")
    }
    fn quantity(&self) -> Option<f64> {
        Some(*self)
    }
}

impl FieldValue for Option<f64> {
    const PROTO: ProtoType = ProtoType::Double;
    const OPTIONAL: bool = true;
    const JSON: &'static str = "number|null";

    #[inline(always)]
    fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
        if let Some(value) = self {
            value.put(number, out);
        }
    }
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError> {
        f64::take(reader, wire, field).map(Some)
    }
    fn absent() -> Self {
        None
    }
    fn write_json(&self, json: &mut JsonLine<'_>) {
        match self {
            Some(value) => json.float(b"", *value),
            None => json.put(b"null"),
        }
    }
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
        if cursor.expect(b"null").is_some() {
            Some(None)
        } else {
            cursor.float(b"").map(Some)
        }
    }
    fn quantity(&self) -> Option<f64> {
        Some(self.unwrap_or(0.0))
    }
}

/// The unsigned integers: a varint in protobuf (of `$proto`), a number in JSON, each read
/// back only when it fits the type.
macro_rules! unsigned_field {
    ($($ty:ty => $proto:expr),+ $(,)?) => {$(
        impl FieldValue for $ty {
            const PROTO: ProtoType = $proto;
            const JSON: &'static str = "integer";

            fn absent() -> Self {
                0
            }

            #[inline(always)]
            fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
                out.key(number, WireType::Varint);
                out.varint(*self as u64);
            }
            fn take(
                reader: &mut WireReader<'_>,
                wire: WireType,
                field: &'static str,
            ) -> Result<Self, WireError> {
                take_unsigned(reader, wire, Self::PROTO, field)
            }
            fn write_json(&self, json: &mut JsonLine<'_>) {
                json.int(*self as u64);
            }
            fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
                <$ty>::try_from(cursor.int(b"")?).ok()
            }
        }
    )+};
}

unsigned_field!(u64 => ProtoType::Uint64, usize => ProtoType::Uint64, u32 => ProtoType::Uint32);

impl FieldValue for i8 {
    const PROTO: ProtoType = ProtoType::Sint32;
    const JSON: &'static str = "integer";

    fn absent() -> Self {
        0
    }

    #[inline(always)]
    fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
        // sint32's zigzag: 0, −1, 1, −2 … as 0, 1, 2, 3 …
        let value = i32::from(*self);
        out.key(number, WireType::Varint);
        out.varint(u64::from(((value << 1) ^ (value >> 31)) as u32));
    }
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError> {
        check_wire(wire, Self::PROTO, field)?;
        // A sint32 is the low 32 bits of the varint, zigzagged.
        let zigzag = reader.varint("a varint")? as u32;
        let value = ((zigzag >> 1) as i32) ^ -((zigzag & 1) as i32);
        i8::try_from(value).map_err(|_| WireError::OutOfRange {
            field,
            value: i128::from(value),
        })
    }
    fn write_json(&self, json: &mut JsonLine<'_>) {
        if *self < 0 {
            json.put(b"-");
        }
        json.int(u64::from(self.unsigned_abs()));
    }
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
        let negative = cursor.expect(b"-").is_some();
        let magnitude = i16::try_from(cursor.int(b"")?).ok()?;
        i8::try_from(if negative { -magnitude } else { magnitude }).ok()
    }
}

impl FieldValue for bool {
    const PROTO: ProtoType = ProtoType::Bool;
    const JSON: &'static str = "boolean";

    fn absent() -> Self {
        false
    }

    #[inline(always)]
    fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
        out.key(number, WireType::Varint);
        out.byte(u8::from(*self));
    }
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError> {
        check_wire(wire, Self::PROTO, field)?;
        // Protobuf reads any non-zero varint as true.
        Ok(reader.varint("a varint")? != 0)
    }
    fn write_json(&self, json: &mut JsonLine<'_>) {
        json.put(if *self { b"true" } else { b"false" });
    }
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
        cursor.flag(b"")
    }
}

/// Short texts that recordings repeat in every message (gear labels), kept without allocating.
fn static_text(text: &str) -> Cow<'static, str> {
    const KNOWN: [&str; 11] = ["R", "N", "1", "2", "3", "4", "5", "6", "7", "8", "9"];
    match KNOWN.iter().find(|k| **k == text) {
        Some(known) => Cow::Borrowed(known),
        None => Cow::Owned(text.to_owned()),
    }
}

impl FieldValue for Cow<'static, str> {
    const PROTO: ProtoType = ProtoType::String;
    const JSON: &'static str = "string";

    fn absent() -> Self {
        Cow::Borrowed("")
    }

    #[inline(always)]
    fn put(&self, number: u32, out: &mut ProtoLine<'_>) {
        out.key(number, WireType::Len);
        out.varint(self.len() as u64);
        out.bytes(self.as_bytes());
    }
    #[inline(always)]
    fn room(&self) -> usize {
        FIELD_ROOM + self.len()
    }
    fn take(
        reader: &mut WireReader<'_>,
        wire: WireType,
        field: &'static str,
    ) -> Result<Self, WireError> {
        check_wire(wire, Self::PROTO, field)?;
        let bytes = reader.length_delimited()?;
        let text = std::str::from_utf8(bytes).map_err(|_| WireError::NotUtf8 { field })?;
        Ok(static_text(text))
    }
    fn write_json(&self, json: &mut JsonLine<'_>) {
        json.string(self);
    }
    fn read_json(cursor: &mut crate::read::json_read::Cursor<'_>) -> Option<Self> {
        // Only plain letters and digits; anything with escapes is left to serde.
        cursor.expect(b"\"")?;
        let text = cursor.run(|b| b.is_ascii_alphanumeric())?;
        cursor.expect(b"\"")?;
        Some(static_text(text))
    }
}
