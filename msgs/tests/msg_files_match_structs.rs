//! The ament package's `msg/*.msg` files must describe the Rust structs exactly: the same
//! fields, in the same order (the CDR order), with the same types. The Rust side is read by
//! reflection: a recording serde `Serializer` walks a `Default` value of each struct and writes
//! down every field's name, primitive type and fixed-array length, so a field added, removed,
//! renamed, retyped or reordered in `src/` makes this test fail until the `.msg` follows.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::ser::{self, Serialize};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame, Time,
};

// ---------------------------------------------------------------------------------------------
// Rust side: a shape recorder.

/// The ROS IDL shape of a serialised Rust value.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    /// A ROS primitive (`uint64`, `float64`, `bool`, ...).
    Primitive(&'static str),
    /// A fixed-size array `T[N]`.
    Array(Box<Shape>, usize),
    /// A nested message, by its ROS type name (`builtin_interfaces/Time`).
    Message(String, Vec<(String, Shape)>),
}

impl Shape {
    /// The type as a `.msg` file spells it.
    fn msg_type(&self) -> String {
        match self {
            Shape::Primitive(p) => (*p).to_string(),
            Shape::Array(elem, n) => format!("{}[{n}]", elem.msg_type()),
            Shape::Message(name, _) => name.clone(),
        }
    }
}

#[derive(Debug)]
struct RecordError(String);

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for RecordError {}
impl ser::Error for RecordError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        RecordError(msg.to_string())
    }
}

/// The ROS type name of a nested Rust struct. Only `Time` is nested in the bus messages; any
/// other nested struct is an error until it gets a mapping here and a `.msg` of its own.
fn ros_message_name(rust_name: &'static str) -> Result<String, RecordError> {
    match rust_name {
        "Time" => Ok("builtin_interfaces/Time".to_string()),
        other => Err(RecordError(format!(
            "no ROS type mapped for nested struct {other}"
        ))),
    }
}

struct Recorder;

fn unsupported<T>(what: &str) -> Result<T, RecordError> {
    Err(RecordError(format!(
        "{what} has no fixed-size ROS 2 IDL equivalent on the Zulu bus"
    )))
}

impl ser::Serializer for Recorder {
    type Ok = Shape;
    type Error = RecordError;
    type SerializeSeq = ser::Impossible<Shape, RecordError>;
    type SerializeTuple = TupleRecorder;
    type SerializeTupleStruct = ser::Impossible<Shape, RecordError>;
    type SerializeTupleVariant = ser::Impossible<Shape, RecordError>;
    type SerializeMap = ser::Impossible<Shape, RecordError>;
    type SerializeStruct = StructRecorder;
    type SerializeStructVariant = ser::Impossible<Shape, RecordError>;

    fn serialize_bool(self, _: bool) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("bool"))
    }
    fn serialize_i8(self, _: i8) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("int8"))
    }
    fn serialize_i16(self, _: i16) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("int16"))
    }
    fn serialize_i32(self, _: i32) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("int32"))
    }
    fn serialize_i64(self, _: i64) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("int64"))
    }
    fn serialize_u8(self, _: u8) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("uint8"))
    }
    fn serialize_u16(self, _: u16) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("uint16"))
    }
    fn serialize_u32(self, _: u32) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("uint32"))
    }
    fn serialize_u64(self, _: u64) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("uint64"))
    }
    fn serialize_f32(self, _: f32) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("float32"))
    }
    fn serialize_f64(self, _: f64) -> Result<Shape, RecordError> {
        Ok(Shape::Primitive("float64"))
    }
    fn serialize_char(self, _: char) -> Result<Shape, RecordError> {
        unsupported("char")
    }
    fn serialize_str(self, _: &str) -> Result<Shape, RecordError> {
        unsupported("str")
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<Shape, RecordError> {
        unsupported("bytes")
    }
    fn serialize_none(self) -> Result<Shape, RecordError> {
        unsupported("Option")
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Shape, RecordError> {
        unsupported("Option")
    }
    fn serialize_unit(self) -> Result<Shape, RecordError> {
        unsupported("unit")
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result<Shape, RecordError> {
        unsupported(name)
    }
    fn serialize_unit_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<Shape, RecordError> {
        unsupported(name)
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        name: &'static str,
        _: &T,
    ) -> Result<Shape, RecordError> {
        unsupported(name)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Shape, RecordError> {
        unsupported(name)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
        unsupported("variable-length sequence")
    }
    fn serialize_tuple(self, len: usize) -> Result<TupleRecorder, RecordError> {
        Ok(TupleRecorder { len, elem: None })
    }
    fn serialize_tuple_struct(
        self,
        name: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RecordError> {
        unsupported(name)
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RecordError> {
        unsupported(name)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RecordError> {
        unsupported("map")
    }
    fn serialize_struct(self, name: &'static str, _: usize) -> Result<StructRecorder, RecordError> {
        Ok(StructRecorder {
            name,
            fields: Vec::new(),
        })
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RecordError> {
        unsupported(name)
    }
}

/// serde writes a Rust `[T; N]` as a tuple of N elements: a ROS fixed array `T[N]`.
struct TupleRecorder {
    len: usize,
    elem: Option<Shape>,
}

impl ser::SerializeTuple for TupleRecorder {
    type Ok = Shape;
    type Error = RecordError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), RecordError> {
        let shape = value.serialize(Recorder)?;
        match &self.elem {
            None => self.elem = Some(shape),
            Some(first) if *first == shape => {}
            Some(first) => {
                return Err(RecordError(format!(
                    "heterogeneous tuple ({first:?} then {shape:?}) is not a ROS array"
                )))
            }
        }
        Ok(())
    }
    fn end(self) -> Result<Shape, RecordError> {
        let elem = self.elem.ok_or_else(|| RecordError("empty array".into()))?;
        Ok(Shape::Array(Box::new(elem), self.len))
    }
}

struct StructRecorder {
    name: &'static str,
    fields: Vec<(String, Shape)>,
}

impl ser::SerializeStruct for StructRecorder {
    type Ok = Shape;
    type Error = RecordError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), RecordError> {
        self.fields
            .push((key.to_string(), value.serialize(Recorder)?));
        Ok(())
    }
    fn end(self) -> Result<Shape, RecordError> {
        Ok(Shape::Message(self.name.to_string(), self.fields))
    }
}

/// The fields of a top-level bus message, in serialisation order, with nested structs named by
/// their ROS type.
fn rust_fields<T: Serialize + Default>() -> Vec<(String, Shape)> {
    fn rename(shape: Shape) -> Shape {
        match shape {
            Shape::Message(name, fields) => {
                let name = ros_message_name(Box::leak(name.into_boxed_str()))
                    .unwrap_or_else(|e| panic!("{e}"));
                Shape::Message(name, fields)
            }
            Shape::Array(elem, n) => Shape::Array(Box::new(rename(*elem)), n),
            p => p,
        }
    }
    match T::default()
        .serialize(Recorder)
        .expect("bus message must record")
    {
        Shape::Message(_, fields) => fields.into_iter().map(|(n, s)| (n, rename(s))).collect(),
        other => panic!("a bus message must be a struct, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// .msg side: a parser for the subset of the ROS 2 IDL the bus uses.

#[derive(Debug, PartialEq)]
struct MsgField {
    ty: String,
    name: String,
    /// True if a comment line stands right above the field (its doc, with the unit).
    documented: bool,
}

/// Fields of a `.msg` text in order. Constants (`uint8 NAME=1`) are not fields (they do not go
/// on the wire) and are skipped; malformed lines are errors naming the line.
fn parse_msg(text: &str) -> Result<Vec<MsgField>, String> {
    let mut fields = Vec::new();
    let mut previous_was_comment = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('#') {
            previous_was_comment = true;
            continue;
        }
        let code = line.split('#').next().unwrap_or("").trim();
        if code.is_empty() {
            previous_was_comment = false;
            continue;
        }
        let mut parts = code.split_whitespace();
        let ty = parts
            .next()
            .ok_or_else(|| format!("line {}: no type", i + 1))?;
        let rest: Vec<&str> = parts.collect();
        let rest = rest.join(" ");
        if rest.contains('=') {
            previous_was_comment = false;
            continue; // constant
        }
        let mut words = rest.split_whitespace();
        let name = words
            .next()
            .ok_or_else(|| format!("line {}: '{code}' has no field name", i + 1))?;
        if words.next().is_some() {
            return Err(format!(
                "line {}: '{code}': default values are not used on the bus",
                i + 1
            ));
        }
        fields.push(MsgField {
            ty: ty.to_string(),
            name: name.to_string(),
            documented: previous_was_comment,
        });
        previous_was_comment = false;
    }
    Ok(fields)
}

/// Every difference between a `.msg` text and the Rust fields, as readable lines.
fn differences(msg_text: &str, rust: &[(String, Shape)]) -> Vec<String> {
    let msg = match parse_msg(msg_text) {
        Ok(m) => m,
        Err(e) => return vec![e],
    };
    let mut diffs = Vec::new();
    for i in 0..msg.len().max(rust.len()) {
        match (msg.get(i), rust.get(i)) {
            (Some(m), Some((name, shape))) => {
                let ty = shape.msg_type();
                if m.name != *name || m.ty != ty {
                    diffs.push(format!(
                        "field {i}: .msg has '{} {}', Rust has '{ty} {name}'",
                        m.ty, m.name
                    ));
                }
            }
            (Some(m), None) => {
                diffs.push(format!("field {i}: .msg has extra '{} {}'", m.ty, m.name))
            }
            (None, Some((name, shape))) => diffs.push(format!(
                "field {i}: .msg lacks '{} {name}'",
                shape.msg_type()
            )),
            (None, None) => unreachable!(),
        }
    }
    diffs
}

fn msg_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("msg")
}

fn read_msg(stem: &str) -> String {
    let path = msg_dir().join(format!("{stem}.msg"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// (file stem, Rust fields) of every bus message.
fn all_messages() -> Vec<(&'static str, Vec<(String, Shape)>)> {
    vec![
        ("SensorFrame", rust_fields::<SensorFrame>()),
        ("ActuatorCommand", rust_fields::<ActuatorCommand>()),
        ("FswTelemetry", rust_fields::<FswTelemetry>()),
        ("PlantTruth", rust_fields::<PlantTruth>()),
        ("Health", rust_fields::<Health>()),
        ("GroundCommand", rust_fields::<GroundCommand>()),
        (
            "GroundCommandVerdict",
            rust_fields::<GroundCommandVerdict>(),
        ),
    ]
}

// ---------------------------------------------------------------------------------------------
// Tests.

#[test]
fn every_msg_file_matches_its_rust_struct() {
    let mut report = Vec::new();
    for (stem, rust) in all_messages() {
        for d in differences(&read_msg(stem), &rust) {
            report.push(format!("msg/{stem}.msg: {d}"));
        }
    }
    assert!(
        report.is_empty(),
        "msg files differ from msgs/src:\n{}",
        report.join("\n")
    );
}

#[test]
fn every_msg_field_is_documented() {
    let mut undocumented = Vec::new();
    for (stem, _) in all_messages() {
        for f in parse_msg(&read_msg(stem)).unwrap() {
            if !f.documented {
                undocumented.push(format!("msg/{stem}.msg: {} {}", f.ty, f.name));
            }
        }
    }
    assert!(
        undocumented.is_empty(),
        "fields without a comment above them:\n{}",
        undocumented.join("\n")
    );
}

#[test]
fn msg_dir_and_cmake_list_exactly_the_bus_messages() {
    let mut on_disk: Vec<String> = std::fs::read_dir(msg_dir())
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "msg").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    on_disk.sort();
    let mut expected: Vec<String> = all_messages().iter().map(|(s, _)| s.to_string()).collect();
    expected.sort();
    assert_eq!(
        on_disk, expected,
        "msg/ must hold one .msg per bus message, no more"
    );

    let cmake =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("CMakeLists.txt"))
            .unwrap();
    for stem in &expected {
        assert!(
            cmake.contains(&format!("\"msg/{stem}.msg\"")),
            "CMakeLists.txt does not generate msg/{stem}.msg"
        );
    }
    let package =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("package.xml")).unwrap();
    assert!(package.contains("<name>zulu_msgs</name>"));
    assert!(package.contains("<member_of_group>rosidl_interface_packages</member_of_group>"));
}

/// The stamp type must be wire-identical to `builtin_interfaces/Time` (int32 sec, uint32 nanosec).
#[test]
fn time_is_builtin_interfaces_time() {
    let fields = rust_fields::<Time>();
    assert_eq!(
        fields,
        vec![
            ("sec".to_string(), Shape::Primitive("int32")),
            ("nanosec".to_string(), Shape::Primitive("uint32")),
        ]
    );
}

/// The recorder sees what the structs hold: fixed arrays with their lengths, nested stamps.
#[test]
fn recorder_reads_arrays_and_nested_stamp() {
    let sensor = rust_fields::<SensorFrame>();
    assert_eq!(sensor[0], ("seq".to_string(), Shape::Primitive("uint64")));
    assert_eq!(sensor[1].1.msg_type(), "builtin_interfaces/Time");
    let engine_on = sensor.iter().find(|(n, _)| n == "engine_on").unwrap();
    assert_eq!(engine_on.1.msg_type(), "bool[3]");
    let truth = rust_fields::<PlantTruth>();
    let quat = truth.iter().find(|(n, _)| n == "quat_body_to_eci").unwrap();
    assert_eq!(quat.1.msg_type(), "float64[4]");
}

/// Health's constants name the `NodeId` / `NodeState` wire values.
#[test]
fn health_constants_match_the_rust_enums() {
    use zulu_msgs::{NodeId, NodeState};
    let text = read_msg("Health");
    let expected = [
        ("NODE_FSW", NodeId::Fsw as u8),
        ("NODE_PLANT", NodeId::Plant as u8),
        ("STATE_STARTING", NodeState::Starting as u8),
        ("STATE_NOMINAL", NodeState::Nominal as u8),
        ("STATE_PEER_LOST", NodeState::PeerLost as u8),
        ("STATE_SAFE", NodeState::Safe as u8),
        ("STATE_FINISHED", NodeState::Finished as u8),
        ("STATE_FAILED", NodeState::Failed as u8),
    ];
    for (name, value) in expected {
        let line = format!("uint8 {name}={value}");
        assert!(
            text.lines().any(|l| l.trim() == line),
            "Health.msg lacks '{line}'"
        );
    }
}

/// GroundCommand's constants name exactly the `GroundCommandCode` wire values.
#[test]
fn ground_command_constants_match_the_rust_enum() {
    use zulu_msgs::GroundCommandCode;
    let text = read_msg("GroundCommand");
    for code in GroundCommandCode::ALL {
        let line = format!("uint8 CODE_{}={}", code.name(), code as u8);
        assert!(
            text.lines().any(|l| l.trim() == line),
            "GroundCommand.msg lacks '{line}'"
        );
    }
    let constants = text
        .lines()
        .filter(|l| l.trim_start().starts_with("uint8 CODE_"))
        .count();
    assert_eq!(
        constants,
        GroundCommandCode::ALL.len(),
        "GroundCommand.msg: stray CODE_ constants"
    );
    assert_eq!(
        GroundCommandCode::from_u8(0),
        None,
        "0 must command nothing"
    );
}

/// GroundCommandVerdict's constants name exactly the `GroundVerdictCode` wire values.
#[test]
fn ground_verdict_constants_match_the_rust_enum() {
    use zulu_msgs::GroundVerdictCode;
    let text = read_msg("GroundCommandVerdict");
    for code in GroundVerdictCode::ALL {
        let line = format!("uint8 VERDICT_{}={}", code.name(), code as u8);
        assert!(
            text.lines().any(|l| l.trim() == line),
            "GroundCommandVerdict.msg lacks '{line}'"
        );
    }
    let constants = text
        .lines()
        .filter(|l| l.trim_start().starts_with("uint8 VERDICT_"))
        .count();
    assert_eq!(
        constants,
        GroundVerdictCode::ALL.len(),
        "GroundCommandVerdict.msg: stray VERDICT_ constants"
    );
}

// Negative tests: the comparison must catch every kind of drift.

/// Applies `edit` to SensorFrame.msg and returns the differences it causes.
fn diffs_after(edit: impl Fn(&str) -> String) -> Vec<String> {
    let altered = edit(&read_msg("SensorFrame"));
    differences(&altered, &rust_fields::<SensorFrame>())
}

#[test]
fn catches_a_renamed_field() {
    let d = diffs_after(|t| t.replace("float64 nav_alt_ft", "float64 nav_altitude_ft"));
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0].contains("nav_altitude_ft"), "{d:?}");
}

#[test]
fn catches_a_changed_type() {
    assert!(!diffs_after(|t| t.replace("uint8 stage", "uint16 stage")).is_empty());
    assert!(!diffs_after(|t| t.replace("bool[3] engine_on", "bool[2] engine_on")).is_empty());
    assert!(
        !diffs_after(|t| t.replace("float64[3] gyro_rate_rad_s", "float32[3] gyro_rate_rad_s"))
            .is_empty()
    );
    assert!(
        !diffs_after(|t| t.replace("builtin_interfaces/Time stamp", "float64 stamp")).is_empty()
    );
}

#[test]
fn catches_swapped_fields() {
    let d = diffs_after(|t| {
        t.replace("float64 nav_lat_rad", "@@")
            .replace("float64 nav_lon_rad", "float64 nav_lat_rad")
            .replace("@@", "float64 nav_lon_rad")
    });
    assert_eq!(d.len(), 2, "{d:?}");
}

#[test]
fn catches_a_missing_and_an_extra_field() {
    assert!(!diffs_after(|t| t.replace("uint8 stage\n", "")).is_empty());
    assert!(!diffs_after(|t| format!("{t}float64 spare\n")).is_empty());
}

#[test]
fn constants_and_comments_are_not_fields() {
    let d = diffs_after(|t| format!("# a comment\nuint8 SPARE_CONSTANT=7\n{t}"));
    assert!(d.is_empty(), "{d:?}");
}

/// ActuatorCommand and FswTelemetry name every `FlightPhase` wire value as a constant.
#[test]
fn phase_constants_match_the_rust_enum() {
    for stem in ["ActuatorCommand", "FswTelemetry"] {
        let text = read_msg(stem);
        for phase in zulu_msgs::FlightPhase::ALL {
            let line = format!(
                "uint8 PHASE_{}={}",
                phase.name().to_uppercase(),
                phase as u8
            );
            assert!(
                text.lines().any(|l| l.trim() == line),
                "{stem}.msg lacks '{line}'"
            );
        }
        let constants = text
            .lines()
            .filter(|l| l.trim_start().starts_with("uint8 PHASE_"))
            .count();
        assert_eq!(
            constants,
            zulu_msgs::FlightPhase::ALL.len(),
            "{stem}.msg: stray PHASE_ constants"
        );
    }
}
