//! The protobuf schema of the per-step messages, made from their field lists: the
//! `FileDescriptorSet` a recording carries for each channel (what Foxglove and the official
//! MCAP readers decode with), and the text of `proto/carsim.proto`, committed for third
//! parties and checked against the field lists by a test.

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
    OneofDescriptorProto,
};

use super::fields::Field;
use super::wire::ProtoType;
use super::{CarStateMessage, InputMessage};

/// The `.proto` file's name, as descriptors and imports name it.
pub const PROTO_FILE: &str = "carsim.proto";
/// The protobuf package of carsim's messages.
const PACKAGE: &str = "carsim";

/// Each message: its name without the package, its documentation and its fields.
fn messages() -> [(&'static str, &'static str, &'static [Field]); 2] {
    let short = |name: &'static str| name.trim_start_matches("carsim.");
    [
        (
            short(CarStateMessage::SCHEMA_NAME),
            "A car's state after a physics step.",
            CarStateMessage::FIELDS,
        ),
        (
            short(InputMessage::SCHEMA_NAME),
            "A car's raw controls for a step.",
            InputMessage::FIELDS,
        ),
    ]
}

fn descriptor_type(ty: ProtoType) -> Type {
    match ty {
        ProtoType::Double => Type::Double,
        ProtoType::Uint64 => Type::Uint64,
        ProtoType::Uint32 => Type::Uint32,
        ProtoType::Sint32 => Type::Sint32,
        ProtoType::Bool => Type::Bool,
        ProtoType::String => Type::String,
    }
}

fn message_descriptor(name: &str, fields: &[Field]) -> DescriptorProto {
    let mut oneofs = Vec::new();
    let field = fields
        .iter()
        .map(|f| {
            // proto3's `optional` is a oneof of one field, named `_field` (as protoc writes it).
            let oneof_index = f.optional.then(|| {
                oneofs.push(OneofDescriptorProto {
                    name: Some(format!("_{}", f.name)),
                    options: None,
                });
                (oneofs.len() - 1) as i32
            });
            FieldDescriptorProto {
                name: Some(f.name.to_owned()),
                number: Some(f.number as i32),
                label: Some(Label::Optional as i32),
                r#type: Some(descriptor_type(f.proto) as i32),
                json_name: Some(json_name(f.name)),
                oneof_index,
                proto3_optional: f.optional.then_some(true),
                ..FieldDescriptorProto::default()
            }
        })
        .collect();
    DescriptorProto {
        name: Some(name.to_owned()),
        field,
        oneof_decl: oneofs,
        ..DescriptorProto::default()
    }
}

/// The JSON name protoc gives a field: lower camel case.
fn json_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut upper = false;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// The serialised `FileDescriptorSet` of carsim's messages: the schema data of a protobuf
/// channel (one file, both messages; the schema's name says which message a channel holds).
pub fn file_descriptor_set() -> Vec<u8> {
    let file = FileDescriptorProto {
        name: Some(PROTO_FILE.to_owned()),
        package: Some(PACKAGE.to_owned()),
        message_type: messages()
            .iter()
            .map(|(name, _, fields)| message_descriptor(name, fields))
            .collect(),
        syntax: Some("proto3".to_owned()),
        ..FileDescriptorProto::default()
    };
    FileDescriptorSet { file: vec![file] }.encode_to_vec()
}

/// Wraps `text` into `//` comment lines of at most 96 columns, indented by `indent`.
#[cfg(test)]
fn comment(out: &mut String, indent: &str, text: &str) {
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && indent.len() + 3 + line.len() + 1 + word.len() > 96 {
            out.push_str(&format!("{indent}// {line}\n"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&format!("{indent}// {line}\n"));
    }
}

/// The text of `proto/carsim.proto` (made here only to check the committed file).
#[cfg(test)]
fn proto_text() -> String {
    let mut out = String::new();
    comment(
        &mut out,
        "",
        "carsim's per-step messages, as its MCAP recordings and its live server carry them \
         (channels /car/N/state and /car/N/inputs, message encoding \"protobuf\"). Each \
         recording also carries this schema as a FileDescriptorSet, so readers need not \
         have this file. Made from the messages' field lists in carsim-telemetry \
         (src/messages/state.rs and input.rs); a test checks that it is up to date.",
    );
    out.push_str("//\n");
    comment(
        &mut out,
        "",
        "carsim writes every field of every message, in field order, even those equal to \
         their default (a negative zero keeps its sign), so values read back bit for bit; \
         rubber_band is written only for cars the AI drives.",
    );
    out.push_str(&format!("\nsyntax = \"proto3\";\n\npackage {PACKAGE};\n"));
    for (name, doc, fields) in messages() {
        out.push('\n');
        comment(&mut out, "", doc);
        out.push_str(&format!("message {name} {{\n"));
        for field in fields {
            comment(&mut out, "  ", &field.description());
            let optional = if field.optional { "optional " } else { "" };
            out.push_str(&format!(
                "  {optional}{} {} = {};\n",
                field.proto.name(),
                field.name,
                field.number
            ));
        }
        out.push_str("}\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_proto_file_is_the_one_the_field_lists_make() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/proto/carsim.proto");
        let made = proto_text();
        // After a deliberate change to the messages, CARSIM_WRITE_PROTO=1 writes it.
        if std::env::var_os("CARSIM_WRITE_PROTO").is_some() {
            std::fs::write(path, &made).unwrap();
        }
        let committed = std::fs::read_to_string(path).unwrap();
        assert!(
            committed == made,
            "proto/carsim.proto is out of date (CARSIM_WRITE_PROTO=1 rewrites it); it should \
             be:\n{made}"
        );
    }

    #[test]
    fn the_descriptor_declares_every_field_with_its_number_and_type() {
        let set = FileDescriptorSet::decode(&file_descriptor_set()[..]).unwrap();
        let file = &set.file[0];
        assert_eq!(file.package(), "carsim");
        assert_eq!(file.syntax(), "proto3");
        let state = &file.message_type[0];
        assert_eq!(state.name(), "CarState");
        let speed = state.field.iter().find(|f| f.name() == "speed").unwrap();
        assert_eq!((speed.number(), speed.r#type()), (9, Type::Double));
        let gear = state.field.iter().find(|f| f.name() == "gear").unwrap();
        assert_eq!(gear.r#type(), Type::Sint32);
        let band = state
            .field
            .iter()
            .find(|f| f.name() == "rubber_band")
            .unwrap();
        assert!(band.proto3_optional());
        assert_eq!(
            state.oneof_decl[band.oneof_index() as usize].name(),
            "_rubber_band"
        );
        assert_eq!(json_name("wheel_angle"), "wheelAngle");
        assert_eq!(file.message_type[1].name(), "Inputs");
        assert_eq!(file.message_type[1].field.len(), 8);
    }
}
