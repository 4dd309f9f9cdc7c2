//! `flight.mcap`: the run's bus messages and telemetry samples, one MCAP channel per topic
//! (`/zulu/plant_truth`, ...), in the encodings ROS 2 tools read (rosbag2, Foxglove Studio,
//! PlotJuggler):
//! * schema encoding `ros2msg`: the `.msg` text of `msgs/msg/<Type>.msg` with
//!   `builtin_interfaces/Time` appended in the ros2msg dependency format;
//! * message encoding `cdr`: little-endian CDR behind the 4-byte encapsulation header
//!   `00 01 00 00` (CDR_LE), the bytes ros2-client (RustDDS 0.15.1, cdr-encoding 0.11) puts on
//!   the wire for the same struct;
//! * log time = publish time = the message's simulation stamp (ns since release).
//!
//! The messages come from the processes' record files (one row per message sent, see
//! `record.rs`), turned back into the structs bit-exactly by [`super::unflatten`].

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use serde::Serialize;
use zulu_bus::{BusMessage, Topic};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, Health, PlantTruth, SensorFrame, Time,
};

use super::unflatten::Unflattener;

/// The ros2msg dependency block every Zulu message needs (each has a `stamp`).
pub const TIME_DEPENDENCY: &str = "\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";

/// The `.msg` definition of `T` (compiled in from `msgs/msg/`).
pub fn msg_definition<T: BusMessage>() -> &'static str {
    match T::TYPE_NAME {
        "SensorFrame" => include_str!("../../../msgs/msg/SensorFrame.msg"),
        "ActuatorCommand" => include_str!("../../../msgs/msg/ActuatorCommand.msg"),
        "FswTelemetry" => include_str!("../../../msgs/msg/FswTelemetry.msg"),
        "PlantTruth" => include_str!("../../../msgs/msg/PlantTruth.msg"),
        "Health" => include_str!("../../../msgs/msg/Health.msg"),
        "GroundCommand" => include_str!("../../../msgs/msg/GroundCommand.msg"),
        _ => "",
    }
}

/// The ros2msg schema text of `T`: its `.msg` plus the `builtin_interfaces/Time` block.
pub fn ros2msg_schema<T: BusMessage>() -> String {
    format!("{}{TIME_DEPENDENCY}", msg_definition::<T>().trim_end())
}

/// CDR_LE encapsulation header (RTPS RepresentationIdentifier 0x0001, options 0).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// `msg` as a ROS 2 serialized message: CDR_LE header, then little-endian CDR.
pub fn cdr_bytes<T: Serialize>(msg: &T) -> Result<Vec<u8>, String> {
    let body =
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// The full ROS 2 topic name of `topic` (`/zulu/...`, as the ROS 2 transport names it).
pub fn ros_topic(topic: Topic) -> String {
    format!("/zulu/{}", topic.name())
}

/// Where a topic's messages are recorded: file in the run directory and column prefix.
#[derive(Debug, Clone, Copy)]
pub struct RecordSource {
    pub topic: Topic,
    pub file: &'static str,
    pub prefix: &'static str,
}

/// Every bus topic ([`Topic::BUS`]) and the record that holds it (the processes record each
/// message they send, `plant/app/src/run.rs`, `fsw/app/src/run.rs`). Ground commands are not
/// bus traffic and are not recorded here: the FSW's verdict on each is in its stderr log and
/// its counters in `fsw_record.csv` (`telemetry.ground_*`). A run without one of these files has
/// lost a channel: [`write_mcap`] fails rather than write a file that silently lacks it.
pub const SOURCES: [RecordSource; 6] = [
    RecordSource {
        topic: Topic::SensorFrame,
        file: "plant_sensors.csv",
        prefix: "",
    },
    RecordSource {
        topic: Topic::ActuatorCommand,
        file: "fsw_record.csv",
        prefix: "command.",
    },
    RecordSource {
        topic: Topic::FswTelemetry,
        file: "fsw_record.csv",
        prefix: "telemetry.",
    },
    RecordSource {
        topic: Topic::PlantTruth,
        file: "plant_truth.csv",
        prefix: "",
    },
    RecordSource {
        topic: Topic::FswHealth,
        file: "fsw_health.csv",
        prefix: "",
    },
    RecordSource {
        topic: Topic::PlantHealth,
        file: "plant_health.csv",
        prefix: "",
    },
];

/// One encoded message: (log time ns, sequence, CDR bytes with the encapsulation header).
type Encoded = (u64, u32, Vec<u8>);

/// What [`write_mcap`] wrote.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct McapReport {
    /// Messages per channel (ROS topic name).
    pub messages: BTreeMap<String, u64>,
    pub bytes: u64,
}

struct Pending {
    log_time: u64,
    order: u32,
    channel: u16,
    sequence: u32,
    data: Vec<u8>,
}

/// Messages of type `T` from `file` (under `prefix`), as (stamp, seq, CDR bytes).
fn read_source<T: BusMessage>(
    text: &str,
    prefix: &str,
    stamp_seq: fn(&T) -> (Time, u64),
) -> Result<Vec<Encoded>, String> {
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut lines = complete.lines();
    let Some(header) = lines.next() else {
        return Ok(Vec::new());
    };
    let names: Vec<String> = header.split(',').map(str::to_string).collect();
    let u = Unflattener::<T>::new(&names, prefix)?;
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let m = u
            .message(&cells)
            .map_err(|e| format!("line {}: {e}", i + 2))?;
        let (stamp, seq) = stamp_seq(&m);
        out.push((stamp.as_nanos().max(0) as u64, seq as u32, cdr_bytes(&m)?));
    }
    Ok(out)
}

fn source_messages(dir: &Path, src: &RecordSource) -> Result<Vec<Encoded>, String> {
    let path = dir.join(src.file);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "no record of {} ({}): {e}",
            ros_topic(src.topic),
            path.display()
        )
    })?;
    match src.topic {
        Topic::SensorFrame => read_source::<SensorFrame>(&text, src.prefix, |m| (m.stamp, m.seq)),
        Topic::ActuatorCommand => {
            read_source::<ActuatorCommand>(&text, src.prefix, |m| (m.stamp, m.seq))
        }
        Topic::FswTelemetry => read_source::<FswTelemetry>(&text, src.prefix, |m| (m.stamp, m.seq)),
        Topic::PlantTruth => read_source::<PlantTruth>(&text, src.prefix, |m| (m.stamp, m.seq)),
        Topic::FswHealth | Topic::PlantHealth => {
            read_source::<Health>(&text, src.prefix, |m| (m.stamp, m.seq))
        }
        Topic::GroundCommand => {
            read_source::<GroundCommand>(&text, src.prefix, |m| (m.stamp, m.seq))
        }
    }
    .map_err(|e| format!("{}: {e}", path.display()))
}

fn schema_of(topic: Topic) -> (&'static str, String) {
    fn s<T: BusMessage>() -> (&'static str, String) {
        (T::ROS_TYPE, ros2msg_schema::<T>())
    }
    match topic {
        Topic::SensorFrame => s::<SensorFrame>(),
        Topic::ActuatorCommand => s::<ActuatorCommand>(),
        Topic::FswTelemetry => s::<FswTelemetry>(),
        Topic::PlantTruth => s::<PlantTruth>(),
        Topic::FswHealth | Topic::PlantHealth => s::<Health>(),
        Topic::GroundCommand => s::<GroundCommand>(),
    }
}

/// Writes `dir/flight.mcap` from the record files in `dir`.
pub fn write_mcap(dir: &Path) -> Result<McapReport, String> {
    let path = dir.join("flight.mcap");
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mcap_err = |e: mcap::McapError| format!("{}: {e}", path.display());
    // zstd level 1 (the crate's default is 3): ~2x faster to write, ~10 % larger file.
    let mut w = mcap::WriteOptions::new()
        .compression_level(1)
        .create(BufWriter::with_capacity(1 << 20, file))
        .map_err(mcap_err)?;
    let mut report = McapReport::default();
    let mut pending: Vec<Pending> = Vec::new();
    for (order, src) in SOURCES.iter().enumerate() {
        let topic = ros_topic(src.topic);
        let msgs = source_messages(dir, src)?;
        let (type_name, schema) = schema_of(src.topic);
        let schema_id = w
            .add_schema(type_name, "ros2msg", schema.as_bytes())
            .map_err(mcap_err)?;
        let channel = w
            .add_channel(schema_id, &topic, "cdr", &BTreeMap::new())
            .map_err(mcap_err)?;
        report.messages.insert(topic, msgs.len() as u64);
        pending.extend(msgs.into_iter().map(|(log_time, sequence, data)| Pending {
            log_time,
            order: order as u32,
            channel,
            sequence,
            data,
        }));
    }
    // Time order (then topic order within one stamp), so players stream it as it flew.
    pending.sort_by_key(|p| (p.log_time, p.order));
    for p in &pending {
        let header = mcap::records::MessageHeader {
            channel_id: p.channel,
            sequence: p.sequence,
            log_time: p.log_time,
            publish_time: p.log_time,
        };
        w.write_to_known_channel(&header, &p.data)
            .map_err(mcap_err)?;
    }
    w.finish().map_err(mcap_err)?;
    drop(w);
    report.bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_has_the_time_dependency_block() {
        let s = ros2msg_schema::<PlantTruth>();
        assert!(s.contains("builtin_interfaces/Time stamp"));
        assert!(s.ends_with(
            "\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec"
        ));
        for t in Topic::ALL {
            assert!(!schema_of(t).1.starts_with('\n'), "{t:?} has a .msg text");
        }
    }

    /// Writes `n` rows of `msg` (seq 0..n) into `dir/<stem>.rec` as a process records them.
    fn record<T: crate::record_file::RecordRow>(
        dir: &Path,
        stem: &str,
        n: u64,
        msg: impl Fn(u64) -> T,
    ) {
        let path = dir.join(format!("{stem}.rec"));
        let mut sink = crate::record::RecordSink::<T>::spawn(&path, 16, true).unwrap();
        for k in 0..n {
            assert!(sink.push(msg(k)));
        }
        assert_eq!(sink.finish().unwrap(), n);
    }

    #[test]
    fn every_topic_has_a_channel_and_a_missing_record_fails() {
        assert_eq!(SOURCES.len(), Topic::BUS.len());
        for t in Topic::BUS {
            assert_eq!(
                SOURCES.iter().filter(|s| s.topic == t).count(),
                1,
                "{t:?} has one record source"
            );
        }
        let dir = std::env::temp_dir().join(format!("zulu_mcap_sources_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let stamp = |k: u64| Time::from_secs_f64(k as f64 * 0.01);
        record(&dir, "plant_sensors", 5, |k| SensorFrame {
            seq: k,
            stamp: stamp(k),
            ..Default::default()
        });
        record(&dir, "plant_truth", 5, |k| PlantTruth {
            seq: k,
            stamp: stamp(k),
            ..Default::default()
        });
        record(&dir, "fsw_record", 5, |k| crate::record_types::FswRecord {
            telemetry: FswTelemetry {
                seq: k,
                stamp: stamp(k),
                ..Default::default()
            },
            command: ActuatorCommand {
                seq: k,
                stamp: stamp(k),
                ..Default::default()
            },
        });
        for stem in ["fsw_health", "plant_health"] {
            record(&dir, stem, 2, |k| Health {
                seq: k + 1,
                stamp: stamp(5 * k),
                ..Default::default()
            });
        }
        crate::record_csv::convert_run_records(&dir).unwrap();
        let report = write_mcap(&dir).unwrap();
        assert_eq!(report.messages.len(), 6, "{report:?}");
        for t in Topic::BUS {
            let want = if matches!(t, Topic::FswHealth | Topic::PlantHealth) {
                2
            } else {
                5
            };
            assert_eq!(report.messages[&ros_topic(t)], want, "{t:?}");
        }
        std::fs::remove_file(dir.join("plant_health.csv")).unwrap();
        let err = write_mcap(&dir).unwrap_err();
        assert!(
            err.contains("/zulu/plant/health") && err.contains("plant_health.csv"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn cdr_layout_is_little_endian_with_header_and_alignment() {
        let m = ActuatorCommand {
            seq: 0x0102,
            stamp: Time { sec: 3, nanosec: 4 },
            gimbal_pitch_cmd_rad: [1.0, 0.0, 0.0],
            cutoff: true,
            ..Default::default()
        };
        let b = cdr_bytes(&m).unwrap();
        assert_eq!(&b[..4], &CDR_LE_HEADER);
        let body = &b[4..];
        assert_eq!(&body[..8], &0x0102u64.to_le_bytes());
        assert_eq!(&body[8..12], &3i32.to_le_bytes());
        assert_eq!(&body[12..16], &4u32.to_le_bytes());
        // float64[3] aligned on 8 after the 16 bytes of seq + stamp.
        assert_eq!(&body[16..24], &1.0f64.to_le_bytes());
        // 8 doubles of gimbals and RCS end at 16 + 64 = 80; then 6 bools, phase, safe_mode.
        assert_eq!(body.len(), 80 + 8);
        assert_eq!(body[80 + 5], 1, "cutoff");
        let (back, _) =
            cdr_encoding::from_bytes::<ActuatorCommand, byteorder::LittleEndian>(body).unwrap();
        assert_eq!(back, m);
    }
}
