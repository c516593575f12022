//! One list per per-step message, from which everything that must agree is made: the Rust
//! struct and its documentation, the protobuf encoding and its schema (the `.proto` file and
//! the descriptor a recording carries), the JSON writer and its fast reader, and the JSON
//! Schema. Adding a field is one line in `state.rs` or `input.rs`.

use crate::messages::wire::ProtoType;

/// One field of a recorded message, as its schemas describe it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Field {
    /// Its protobuf field number.
    pub(crate) number: u32,
    /// Its name, the same in Rust, protobuf and JSON.
    pub(crate) name: &'static str,
    /// Its protobuf type.
    pub(crate) proto: ProtoType,
    /// Whether it may be absent.
    pub(crate) optional: bool,
    /// Its JSON Schema type (`number|null` for an optional number).
    pub(crate) json: &'static str,
    /// Its documentation: what it is, and its unit.
    pub(crate) doc: &'static str,
}

impl Field {
    /// Its documentation as one line.
    pub(crate) fn description(&self) -> String {
        self.doc.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}

/// Defines a recorded message from its list of fields: `docs [attributes] name: Type = number`.
/// Field numbers are protobuf's, and never change once a recording has used them.
macro_rules! recorded_message {
    (
        $(#[$meta:meta])*
        pub struct $name:ident as $schema:literal {
            $(
                $(#[doc = $doc:literal])+
                $([$($attr:tt)*])?
                $field:ident: $ty:ty = $number:literal,
            )+
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                $(#[doc = $doc])+
                $(#[$($attr)*])?
                pub $field: $ty,
            )+
        }

        impl $name {
            /// The fields in order, as the schemas describe them.
            pub(crate) const FIELDS: &'static [$crate::messages::fields::Field] = &[$(
                $crate::messages::fields::Field {
                    number: $number,
                    name: stringify!($field),
                    proto: <$ty as $crate::messages::wire::FieldValue>::PROTO,
                    optional: <$ty as $crate::messages::wire::FieldValue>::OPTIONAL,
                    json: <$ty as $crate::messages::wire::FieldValue>::JSON,
                    doc: concat!($($doc),+),
                },
            )+];

            /// The schemas' name for the message, with its protobuf package.
            pub const SCHEMA_NAME: &'static str = $schema;

            /// Appends the message in `format`.
            pub fn encode(&self, format: $crate::RecordFormat, out: &mut Vec<u8>) {
                match format {
                    $crate::RecordFormat::Protobuf => self.write_protobuf(out),
                    $crate::RecordFormat::Json => self.write_json(out),
                }
            }

            /// Appends the message in protobuf: every field, in field order, so that equal
            /// values give equal bytes.
            pub fn write_protobuf(&self, out: &mut Vec<u8>) {
                use $crate::messages::wire::{FieldValue, ProtoLine};
                let room = 0 $( + FieldValue::room(&self.$field) )+;
                ProtoLine::append(out, room, |line| {
                    $( FieldValue::put(&self.$field, $number, line); )+
                });
            }

            /// The message in protobuf `bytes`, as protobuf's rules read it: fields in any
            /// order, a missing one at its default, unknown ones skipped.
            ///
            /// # Errors
            /// What is wrong with the bytes and where (see [`WireError`](crate::file_format::WireError)).
            pub fn read_protobuf(
                bytes: &[u8],
            ) -> Result<Self, $crate::messages::wire::WireError> {
                use $crate::messages::wire::{FieldValue, WireReader};
                $( let mut $field: Option<$ty> = None; )+
                let mut reader = WireReader::new(bytes);
                while let Some((number, wire)) = reader.key()? {
                    match number {
                        $(
                            $number => {
                                $field = Some(<$ty as FieldValue>::take(
                                    &mut reader,
                                    wire,
                                    stringify!($field),
                                )?);
                            }
                        )+
                        _ => reader.skip(wire)?,
                    }
                }
                Ok($name {
                    $( $field: $field.unwrap_or_else(<$ty as FieldValue>::absent), )+
                })
            }

            /// Appends the message's JSON: the document serde writes (the same field order,
            /// shortest round-trip floats), written directly because it is the hot path of a
            /// JSON recording.
            pub fn write_json(&self, out: &mut Vec<u8>) {
                $crate::write::json_write::JsonLine::append(out, |json| {
                    json.object(|json| {
                        $(
                            json.put(concat!(",\"", stringify!($field), "\":").as_bytes());
                            $crate::messages::wire::FieldValue::write_json(&self.$field, json);
                        )+
                    });
                });
            }

            /// The message as [`Self::write_json`] writes it, read directly; `None` for any
            /// other layout (which serde then reads).
            pub(crate) fn read_json_layout(bytes: &[u8]) -> Option<Self> {
                use $crate::messages::wire::FieldValue;
                let mut cursor = $crate::read::json_read::Cursor::new(bytes);
                cursor.expect(b"{")?;
                let message = $name {
                    $(
                        $field: {
                            cursor.key(concat!("\"", stringify!($field), "\":").as_bytes())?;
                            <$ty as FieldValue>::read_json(&mut cursor)?
                        },
                    )+
                };
                cursor.end()?;
                Some(message)
            }

            /// The first field that is a quantity (a number) and not finite or beyond `most`
            /// in magnitude: its name and value.
            #[allow(dead_code)] // not every message has its quantities checked
            pub(crate) fn first_beyond(&self, most: f64) -> Option<(&'static str, f64)> {
                $(
                    if let Some(value) = $crate::messages::wire::FieldValue::quantity(&self.$field)
                        && (value.is_nan() || value.abs() > most)
                    {
                        return Some((stringify!($field), value));
                    }
                )+
                None
            }
        }
    };
}

pub(crate) use recorded_message;
