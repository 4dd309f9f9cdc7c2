//! `flight.mcap`: the run's bus messages and telemetry samples, one MCAP channel per topic
//! (`/zulu/plant_truth`, ...), in the encodings ROS 2 tools read (rosbag2, Foxglove Studio,
//! PlotJuggler):
//! * schema encoding `ros2msg`: the `.msg` text of `msgs/msg/<Type>.msg` with
//!   `builtin_interfaces/Time` appended in the ros2msg dependency format;
//! * message encoding `cdr`: little-endian CDR behind the 4-byte encapsulation header
//!   `00 01 00 00` (CDR_LE), the bytes ros2-client (RustDDS 0.15.1, cdr-encoding 0.11) puts on
//!   the wire for the same struct;
//! * log time = publish time = the message's simulation stamp (ns since release); a ground
//!   command is logged at the FSW frame time it was applied at (publish time: its own stamp,
//!   when the ground issued it).
//!
//! The messages come from the processes' binary record files (`*.rec`, `record_file.rs`):
//! each recorded message already is the ROS 2 serialized message (CDR_LE header + CDR), so
//! its bytes go into the mcap as they are; only its `stamp` and `seq` are decoded, for the
//! log time and the sequence.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use serde::Serialize;
use zulu_bus::{BusMessage, Topic};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame, Time,
};

pub use crate::error::McapError;
use crate::error::MessagesError;
use crate::record_csv::{FSW_RECORD_STEM, PLANT_TRUTH_STEM};
use zulu_runtime::record_file::{decode_message, RecordError, RecordFile};
use zulu_runtime::record_types::GroundCommandRecord;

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
        "GroundCommandVerdict" => include_str!("../../../msgs/msg/GroundCommandVerdict.msg"),
        _ => "",
    }
}

/// The ros2msg schema text of `T`: its `.msg` plus the `builtin_interfaces/Time` block.
pub fn ros2msg_schema<T: BusMessage>() -> String {
    format!("{}{TIME_DEPENDENCY}", msg_definition::<T>().trim_end())
}

pub use zulu_runtime::record_file::CDR_LE_HEADER;

/// `msg` as a ROS 2 serialized message: CDR_LE header, then little-endian CDR (the bytes a
/// record file holds per message).
pub fn cdr_bytes<T: Serialize>(msg: &T) -> Result<Vec<u8>, RecordError> {
    let mut out = Vec::new();
    zulu_runtime::record_file::append_cdr(&mut out, msg)?;
    Ok(out)
}

/// The full ROS 2 topic name of `topic` (`/zulu/...`, as the ROS 2 transport names it).
pub fn ros_topic(topic: Topic) -> String {
    format!("/zulu/{}", topic.name())
}

/// Where a topic's messages are recorded: the record file `<stem>.rec` in the run directory
/// and the part of its rows that is this topic's message.
#[derive(Debug, Clone, Copy)]
pub struct RecordSource {
    pub topic: Topic,
    pub stem: &'static str,
    pub part: usize,
}

/// Every bus topic ([`Topic::BUS`]) and the record that holds it (the processes record each
/// message they send, `plant/app/src/run.rs`, `fsw/app/src/run.rs`). A run without one of
/// these files has lost a channel: [`write_mcap`] fails rather than write a file that silently
/// lacks it. Ground commands come from their own record ([`GROUND_TOPICS`]), when there is one.
pub const SOURCES: [RecordSource; 6] = [
    RecordSource {
        topic: Topic::SensorFrame,
        stem: "plant_sensors",
        part: 0,
    },
    RecordSource {
        topic: Topic::ActuatorCommand,
        stem: FSW_RECORD_STEM,
        part: 1,
    },
    RecordSource {
        topic: Topic::FswTelemetry,
        stem: FSW_RECORD_STEM,
        part: 0,
    },
    RecordSource {
        topic: Topic::PlantTruth,
        stem: PLANT_TRUTH_STEM,
        part: 0,
    },
    RecordSource {
        topic: Topic::FswHealth,
        stem: "fsw_health",
        part: 0,
    },
    RecordSource {
        topic: Topic::PlantHealth,
        stem: "plant_health",
        part: 0,
    },
];

/// The channels of the FSW's ground-command record (`fsw_ground_commands.rec`, rows of
/// [`GroundCommandRecord`]): part 0, each command as received, on `/zulu/ground_command`
/// (`zulu_msgs/msg/GroundCommand`); part 1, the FSW's verdict on it, on
/// `/zulu/ground_command_verdict` (`zulu_msgs/msg/GroundCommandVerdict`). Both logged at the
/// FSW time the command was applied at (the verdict's stamp). The record exists only when
/// the FSW took ground commands (`[ros2] ground_commands = true`); without it the mcap has
/// neither channel (not an error: there was no such subscriber in the flight).
pub const GROUND_TOPICS: [&str; 2] = ["/zulu/ground_command", "/zulu/ground_command_verdict"];

/// One recorded message: (log time ns, publish time ns, sequence, its serialized bytes in the
/// record file).
type Recorded<'a> = (u64, u64, u32, &'a [u8]);

fn nanos(t: Time) -> u64 {
    t.as_nanos().max(0) as u64
}

/// What [`write_mcap`] wrote.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct McapReport {
    /// Messages per channel (ROS topic name).
    pub messages: BTreeMap<String, u64>,
    pub bytes: u64,
}

struct Pending<'a> {
    log_time: u64,
    publish_time: u64,
    order: u32,
    channel: u16,
    sequence: u32,
    data: &'a [u8],
}

/// Part `part` of every complete row of `file`, as messages of type `T`: (stamp, seq, bytes).
fn part_messages<'a, T: BusMessage>(
    file: &'a RecordFile,
    part: usize,
    stamp_seq: fn(&T) -> (Time, u64),
) -> Result<Vec<Recorded<'a>>, MessagesError> {
    match file.header.parts.get(part) {
        Some(p) if p == T::ROS_TYPE => {}
        other => {
            return Err(MessagesError::PartType {
                part,
                found: other.cloned(),
                expected: T::ROS_TYPE,
            })
        }
    }
    let (msgs, _) = file.row_messages();
    let k = file.header.parts.len();
    msgs.iter()
        .skip(part)
        .step_by(k)
        .enumerate()
        .map(|(i, &data)| {
            let m: T =
                decode_message(data).map_err(|source| MessagesError::Row { row: i, source })?;
            let (stamp, seq) = stamp_seq(&m);
            Ok((nanos(stamp), nanos(stamp), seq as u32, data))
        })
        .collect()
}

/// The ground-command record's two channels ([`GROUND_TOPICS`]), each message as recorded:
/// the command (sequence: its `seq`; publish time: its stamp) and the verdict (sequence and
/// publish time its own), both logged at the verdict's stamp.
fn ground_messages(file: &RecordFile) -> Result<[Vec<Recorded<'_>>; 2], MessagesError> {
    file.expect::<GroundCommandRecord>()
        .map_err(MessagesError::Layout)?;
    let (msgs, _) = file.row_messages();
    let (mut commands, mut verdicts) = (Vec::new(), Vec::new());
    for (i, row) in msgs.chunks_exact(2).enumerate() {
        let row_err = |source| MessagesError::Row { row: i, source };
        let c: GroundCommand = decode_message(row[0]).map_err(row_err)?;
        let v: GroundCommandVerdict = decode_message(row[1]).map_err(row_err)?;
        let at = nanos(v.stamp);
        commands.push((at, nanos(c.stamp), c.seq as u32, row[0]));
        verdicts.push((at, at, v.seq as u32, row[1]));
    }
    Ok([commands, verdicts])
}

fn source_messages<'a>(
    file: &'a RecordFile,
    src: &RecordSource,
) -> Result<Vec<Recorded<'a>>, MessagesError> {
    let p = src.part;
    match src.topic {
        Topic::SensorFrame => part_messages::<SensorFrame>(file, p, |m| (m.stamp, m.seq)),
        Topic::ActuatorCommand => part_messages::<ActuatorCommand>(file, p, |m| (m.stamp, m.seq)),
        Topic::FswTelemetry => part_messages::<FswTelemetry>(file, p, |m| (m.stamp, m.seq)),
        Topic::PlantTruth => part_messages::<PlantTruth>(file, p, |m| (m.stamp, m.seq)),
        Topic::FswHealth | Topic::PlantHealth => {
            part_messages::<Health>(file, p, |m| (m.stamp, m.seq))
        }
        Topic::GroundCommand => part_messages::<GroundCommand>(file, p, |m| (m.stamp, m.seq)),
    }
}

fn s<T: BusMessage>() -> (&'static str, String) {
    (T::ROS_TYPE, ros2msg_schema::<T>())
}

fn schema_of(topic: Topic) -> (&'static str, String) {
    match topic {
        Topic::SensorFrame => s::<SensorFrame>(),
        Topic::ActuatorCommand => s::<ActuatorCommand>(),
        Topic::FswTelemetry => s::<FswTelemetry>(),
        Topic::PlantTruth => s::<PlantTruth>(),
        Topic::FswHealth | Topic::PlantHealth => s::<Health>(),
        Topic::GroundCommand => s::<GroundCommand>(),
    }
}

/// Writes `dir/flight.mcap` from the binary record files in `dir` (each read once).
pub fn write_mcap(dir: &Path) -> Result<McapReport, McapError> {
    let rec_path = |stem: &str| dir.join(format!("{stem}.{}", crate::record_csv::RECORD_EXT));
    let mut files: BTreeMap<&str, RecordFile> = BTreeMap::new();
    for src in &SOURCES {
        if !files.contains_key(src.stem) {
            let file =
                RecordFile::read(&rec_path(src.stem)).map_err(|source| McapError::NoRecord {
                    topic: ros_topic(src.topic),
                    source,
                })?;
            files.insert(src.stem, file);
        }
    }
    let path = dir.join("flight.mcap");
    let io_err = |source| McapError::Io {
        path: path.clone(),
        source,
    };
    let file = std::fs::File::create(&path).map_err(io_err)?;
    let mcap_err = |source| McapError::Write {
        path: path.clone(),
        source,
    };
    // zstd level 1 (the crate's default is 3): ~2x faster to write, ~10 % larger file.
    let mut w = mcap::WriteOptions::new()
        .compression_level(1)
        .create(BufWriter::with_capacity(1 << 20, file))
        .map_err(mcap_err)?;
    let ground_path = rec_path(crate::record_csv::GROUND_COMMANDS_STEM);
    let ground = match ground_path.is_file() {
        true => Some(RecordFile::read(&ground_path).map_err(McapError::GroundRecord)?),
        false => None,
    };
    let mut channels: Vec<(String, (&str, String), Vec<Recorded>)> = Vec::new();
    for src in &SOURCES {
        let topic = ros_topic(src.topic);
        let msgs = source_messages(&files[src.stem], src).map_err(|source| McapError::Source {
            file: rec_path(src.stem),
            topic: topic.clone(),
            source: Box::new(source),
        })?;
        channels.push((topic, schema_of(src.topic), msgs));
    }
    if let Some(file) = &ground {
        let [commands, verdicts] = ground_messages(file).map_err(|source| McapError::Ground {
            file: ground_path.clone(),
            source: Box::new(source),
        })?;
        let [c, v] = GROUND_TOPICS.map(str::to_string);
        channels.push((c, s::<GroundCommand>(), commands));
        channels.push((v, s::<GroundCommandVerdict>(), verdicts));
    }
    let mut report = McapReport::default();
    let mut pending: Vec<Pending> = Vec::new();
    for (order, (topic, (type_name, schema), msgs)) in channels.into_iter().enumerate() {
        let schema_id = w
            .add_schema(type_name, "ros2msg", schema.as_bytes())
            .map_err(mcap_err)?;
        let channel = w
            .add_channel(schema_id, &topic, "cdr", &BTreeMap::new())
            .map_err(mcap_err)?;
        report.messages.insert(topic, msgs.len() as u64);
        pending.extend(
            msgs.into_iter()
                .map(|(log_time, publish_time, sequence, data)| Pending {
                    log_time,
                    publish_time,
                    order: order as u32,
                    channel,
                    sequence,
                    data,
                }),
        );
    }
    // Time order (then topic order within one stamp), so players stream it as it flew.
    pending.sort_by_key(|p| (p.log_time, p.order));
    for p in &pending {
        let header = mcap::records::MessageHeader {
            channel_id: p.channel,
            sequence: p.sequence,
            log_time: p.log_time,
            publish_time: p.publish_time,
        };
        w.write_to_known_channel(&header, p.data)
            .map_err(mcap_err)?;
    }
    w.finish().map_err(mcap_err)?;
    drop(w);
    // The file just written: its size must be there to be had.
    report.bytes = std::fs::metadata(&path).map_err(io_err)?.len();
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::Flag;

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
    fn record<T: zulu_runtime::record_file::RecordRow>(
        dir: &Path,
        stem: &str,
        n: u64,
        msg: impl Fn(u64) -> T,
    ) {
        let path = dir.join(format!("{stem}.rec"));
        let mut sink = zulu_runtime::record::RecordSink::<T>::spawn(&path, 16, true).unwrap();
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
        bus_records(&dir, 5, 2);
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
        std::fs::remove_file(dir.join("plant_health.rec")).unwrap();
        let err = write_mcap(&dir).unwrap_err();
        assert!(
            matches!(&err, McapError::NoRecord { topic, .. } if topic == "/zulu/plant/health"),
            "{err:?}"
        );
        let err = err.to_string();
        assert!(
            err.contains("/zulu/plant/health") && err.contains("plant_health.rec"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The mcap's messages are the recorded ones as a ROS 2 subscriber receives them: each
    /// message's bytes equal `cdr_bytes` of the message pushed into the recorder (what the
    /// writer encoded itself before), the FSW's two-message rows split onto their two
    /// channels, log time = stamp, sequence = seq, written in log-time order.
    #[test]
    fn messages_are_the_recorded_cdr_bytes_in_time_order() {
        let dir = std::env::temp_dir().join(format!("zulu_mcap_bytes_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // Stamps out of file order across topics: the writer must sort them.
        let stamp = |k: u64| Time::from_secs_f64(k as f64 * 0.01);
        let truth = |k: u64| PlantTruth {
            seq: k,
            stamp: stamp(k),
            alt_ft: 1000.0 + k as f64 * 0.1,
            quat_body_to_eci: [1.0, 1e-300, f64::NAN, -0.0],
            ..Default::default()
        };
        let fsw = |k: u64| zulu_runtime::record_types::FswRecord {
            telemetry: FswTelemetry {
                seq: k,
                stamp: stamp(k),
                alpha_est_rad: k as f64 * 1e-3,
                ..Default::default()
            },
            command: ActuatorCommand {
                seq: k,
                stamp: stamp(k),
                gimbal_pitch_cmd_rad: [k as f64 * -1e-4, 0.5, 0.25],
                cutoff: Flag::new(k == 6),
                ..Default::default()
            },
        };
        let health = |k: u64| Health {
            seq: k + 1,
            stamp: stamp(3 * k),
            state: 1,
            ..Default::default()
        };
        record(&dir, "plant_truth", 7, truth);
        record(&dir, "fsw_record", 7, fsw);
        record(&dir, "plant_sensors", 7, |k| SensorFrame {
            seq: k,
            stamp: stamp(k),
            ..Default::default()
        });
        record(&dir, "plant_health", 3, health);
        record(&dir, "fsw_health", 3, health);
        write_mcap(&dir).unwrap();
        let bytes = std::fs::read(dir.join("flight.mcap")).unwrap();
        let mut last_time = 0;
        let mut seen = 0;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            assert!(m.log_time >= last_time, "log-time order");
            last_time = m.log_time;
            assert_eq!(m.publish_time, m.log_time);
            let k = m.sequence as u64;
            let want = match m.channel.topic.as_str() {
                "/zulu/plant_truth" => cdr_bytes(&truth(k)),
                "/zulu/fsw_telemetry" => cdr_bytes(&fsw(k).telemetry),
                "/zulu/actuator_command" => cdr_bytes(&fsw(k).command),
                "/zulu/plant/health" | "/zulu/fsw/health" => cdr_bytes(&health(k - 1)),
                "/zulu/sensor_frame" => {
                    seen += 1;
                    continue;
                }
                t => panic!("unexpected channel {t}"),
            }
            .unwrap();
            assert!(
                m.data.as_ref() == want.as_slice(),
                "{} seq {k}",
                m.channel.topic
            );
            let stamp_ns = if m.channel.topic.ends_with("health") {
                stamp(3 * (k - 1))
            } else {
                stamp(k)
            };
            assert_eq!(m.log_time, stamp_ns.as_nanos() as u64);
            seen += 1;
        }
        assert_eq!(seen, 7 * 4 + 3 * 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The bus records every run has, `n` rows each and `heartbeats` heartbeats per process
    /// (every 5th frame).
    fn bus_records(dir: &Path, n: u64, heartbeats: u64) {
        let stamp = |k: u64| Time::from_secs_f64(k as f64 * 0.01);
        record(dir, "plant_sensors", n, |k| SensorFrame {
            seq: k,
            stamp: stamp(k),
            ..Default::default()
        });
        record(dir, "plant_truth", n, |k| PlantTruth {
            seq: k,
            stamp: stamp(k),
            ..Default::default()
        });
        record(dir, "fsw_record", n, |k| {
            zulu_runtime::record_types::FswRecord {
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
            }
        });
        for stem in ["fsw_health", "plant_health"] {
            record(dir, stem, heartbeats, |k| Health {
                seq: k + 1,
                stamp: stamp(5 * k),
                ..Default::default()
            });
        }
    }

    /// With a ground-command record: `/zulu/ground_command` holds each command's recorded
    /// bytes, logged at the verdict's stamp (the FSW frame it was applied at), published at
    /// its own stamp, sequence its seq; `/zulu/ground_command_verdict` each verdict's bytes.
    /// Without the record: neither channel, and no error.
    #[test]
    fn ground_commands_are_logged_at_the_frame_they_were_applied_at() {
        let dir = std::env::temp_dir().join(format!("zulu_mcap_ground_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        bus_records(&dir, 5, 1);
        let without = write_mcap(&dir).unwrap();
        assert_eq!(without.messages.len(), 6, "{without:?}");
        assert!(GROUND_TOPICS
            .iter()
            .all(|t| !without.messages.contains_key(*t)));

        let row = |k: u64| GroundCommandRecord {
            command: GroundCommand {
                seq: 10 + k,
                stamp: Time::from_secs_f64(0.005 * k as f64),
                code: 1 + k as u8,
                heading_change_rad: if k == 2 { f64::NAN } else { 0.01 },
                ..Default::default()
            },
            verdict: GroundCommandVerdict {
                seq: k + 1,
                stamp: Time::from_secs_f64(0.01 * (k + 1) as f64),
                command_seq: 10 + k,
                command_code: 1 + k as u8,
                code: (k % 2) as u8,
                ..Default::default()
            },
        };
        record(&dir, crate::record_csv::GROUND_COMMANDS_STEM, 3, row);
        let report = write_mcap(&dir).unwrap();
        assert_eq!(report.messages[GROUND_TOPICS[0]], 3);
        assert_eq!(report.messages[GROUND_TOPICS[1]], 3);
        let bytes = std::fs::read(dir.join("flight.mcap")).unwrap();
        let (mut commands, mut verdicts) = (0, 0);
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            match m.channel.topic.as_str() {
                "/zulu/ground_command" => {
                    let r = row(m.sequence as u64 - 10);
                    assert_eq!(
                        m.channel.schema.as_ref().unwrap().name,
                        "zulu_msgs/msg/GroundCommand"
                    );
                    assert!(m.data.as_ref() == cdr_bytes(&r.command).unwrap().as_slice());
                    assert_eq!(m.log_time, r.verdict.stamp.as_nanos() as u64);
                    assert_eq!(m.publish_time, r.command.stamp.as_nanos() as u64);
                    commands += 1;
                }
                "/zulu/ground_command_verdict" => {
                    let r = row(m.sequence as u64 - 1);
                    let schema = m.channel.schema.as_ref().unwrap();
                    assert_eq!(schema.name, "zulu_msgs/msg/GroundCommandVerdict");
                    assert!(std::str::from_utf8(&schema.data)
                        .unwrap()
                        .contains("uint8 VERDICT_STALE=6"));
                    assert!(m.data.as_ref() == cdr_bytes(&r.verdict).unwrap().as_slice());
                    assert_eq!(m.log_time, r.verdict.stamp.as_nanos() as u64);
                    assert_eq!(m.publish_time, m.log_time);
                    verdicts += 1;
                }
                _ => {}
            }
        }
        assert_eq!((commands, verdicts), (3, 3));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn cdr_layout_is_little_endian_with_header_and_alignment() {
        let m = ActuatorCommand {
            seq: 0x0102,
            stamp: Time { sec: 3, nanosec: 4 },
            gimbal_pitch_cmd_rad: [1.0, 0.0, 0.0],
            cutoff: Flag::TRUE,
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
