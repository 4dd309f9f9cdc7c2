//! What the processes record, row type by row type: the bus messages they send, the FSW's
//! cycle row (telemetry + command), and the real-time timing rows, and the names of their
//! files. One definition for both sides: the processes write them, the launcher decodes every
//! record file after the flight (the harness's `record_csv.rs`); the serde field names are the
//! CSV columns (`fsw_timing.csv`: `seq,release_jitter_ns,...`).
//! Parts that are ROS 2 messages are recorded as their serialized messages, so `flight.mcap`
//! takes the bytes as they are.

use serde::{Deserialize, Serialize};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame,
};

use crate::record_file::{append_message, decode_message, RecordError, RecordRow};

/// The extension of a binary record file.
pub const RECORD_EXT: &str = "rec";

/// The record files of a run, by stem: `<stem>.rec` in flight, `<stem>.csv` on the ground.
pub mod stem {
    /// The plant's truth, one row per frame.
    pub const PLANT_TRUTH: &str = "plant_truth";
    /// The plant's sensor frames as sent.
    pub const PLANT_SENSORS: &str = "plant_sensors";
    /// The plant's heartbeats.
    pub const PLANT_HEALTH: &str = "plant_health";
    /// The plant's real-time timing rows.
    pub const PLANT_TIMING: &str = "plant_timing";
    /// The FSW's record, telemetry and command per cycle.
    pub const FSW_RECORD: &str = "fsw_record";
    /// The FSW's heartbeats.
    pub const FSW_HEALTH: &str = "fsw_health";
    /// The FSW's real-time timing rows.
    pub const FSW_TIMING: &str = "fsw_timing";
    /// The FSW's ground-command record: written only with `[ros2] ground_commands = true`.
    pub const GROUND_COMMANDS: &str = "fsw_ground_commands";
}

/// `dir/<stem>.rec`.
pub fn record_path(dir: &std::path::Path, stem: &str) -> std::path::PathBuf {
    dir.join(format!("{stem}.{RECORD_EXT}"))
}

/// One row of `fsw_record.csv`: what the FSW sent in one cycle. Recorded as two messages,
/// the telemetry then the command, each as on the bus.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct FswRecord {
    pub telemetry: FswTelemetry,
    pub command: ActuatorCommand,
}

/// One row of `fsw_ground_commands.csv` (only with `[ros2] ground_commands = true`): a ground
/// command the FSW took from its inbox, exactly as received, then what the FSW made of it
/// (the frame time it was applied at, the verdict code). Recorded as two messages, the
/// `GroundCommand` then the `GroundCommandVerdict`, each a ROS 2 serialized message.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GroundCommandRecord {
    pub command: GroundCommand,
    pub verdict: GroundCommandVerdict,
}

/// One row of `fsw_timing.csv` (real time).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct FswTiming {
    pub seq: u64,
    pub release_jitter_ns: u64,
    /// Sensor frame taken to command sent (ns); 0 when no frame was there.
    pub compute_ns: u64,
    /// The control law's share of it (`step`, ns): the rest is the command's publish.
    pub step_ns: u64,
    pub overrun: bool,
    pub had_frame: bool,
    /// The command left after its frame's due time (or could not be sent).
    pub deadline_miss: bool,
}

/// One row of `plant_timing.csv` (real time).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct PlantTiming {
    pub seq: u64,
    /// Sensor publish time after the frame's release (ns).
    pub publish_late_ns: u64,
    /// Sensor publish to receipt of the matching command (ns); -1: not back in time.
    pub sensor_to_command_ns: i64,
    pub deadline_miss: bool,
}

/// Row types recorded as one message of their own type.
macro_rules! single_message_row {
    ($($t:ty => $name:expr),* $(,)?) => {$(
        impl RecordRow for $t {
            const ROW_TYPE: &'static str = $name;
            const PARTS: &'static [&'static str] = &[$name];
            fn encode(&self, out: &mut Vec<u8>) -> Result<(), RecordError> {
                append_message(out, self)
            }
            fn decode(parts: &[&[u8]]) -> Result<Self, RecordError> {
                decode_message(parts[0])
            }
        }
    )*};
}

single_message_row!(
    PlantTruth => "zulu_msgs/msg/PlantTruth",
    SensorFrame => "zulu_msgs/msg/SensorFrame",
    Health => "zulu_msgs/msg/Health",
    FswTiming => "zulu/FswTiming",
    PlantTiming => "zulu/PlantTiming",
);

impl RecordRow for FswRecord {
    const ROW_TYPE: &'static str = "zulu/FswRecord";
    const PARTS: &'static [&'static str] = &[
        "zulu_msgs/msg/FswTelemetry",
        "zulu_msgs/msg/ActuatorCommand",
    ];
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), RecordError> {
        append_message(out, &self.telemetry)?;
        append_message(out, &self.command)
    }
    fn decode(parts: &[&[u8]]) -> Result<Self, RecordError> {
        Ok(Self {
            telemetry: decode_message(parts[0]).map_err(|e| e.in_part("telemetry"))?,
            command: decode_message(parts[1]).map_err(|e| e.in_part("command"))?,
        })
    }
}

impl RecordRow for GroundCommandRecord {
    const ROW_TYPE: &'static str = "zulu/GroundCommandRecord";
    const PARTS: &'static [&'static str] = &[
        "zulu_msgs/msg/GroundCommand",
        "zulu_msgs/msg/GroundCommandVerdict",
    ];
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), RecordError> {
        append_message(out, &self.command)?;
        append_message(out, &self.verdict)
    }
    fn decode(parts: &[&[u8]]) -> Result<Self, RecordError> {
        Ok(Self {
            command: decode_message(parts[0]).map_err(|e| e.in_part("command"))?,
            verdict: decode_message(parts[1]).map_err(|e| e.in_part("verdict"))?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_bus::BusMessage;

    /// The part names of the bus messages are their ROS 2 type names (what flight.mcap and
    /// `ros2 topic list -t` call them).
    #[test]
    fn bus_parts_are_named_by_their_ros2_type() {
        assert_eq!(PlantTruth::PARTS, [<PlantTruth as BusMessage>::ROS_TYPE]);
        assert_eq!(SensorFrame::PARTS, [<SensorFrame as BusMessage>::ROS_TYPE]);
        assert_eq!(Health::PARTS, [<Health as BusMessage>::ROS_TYPE]);
        assert_eq!(
            FswRecord::PARTS,
            [
                <FswTelemetry as BusMessage>::ROS_TYPE,
                <ActuatorCommand as BusMessage>::ROS_TYPE
            ]
        );
        assert_eq!(
            GroundCommandRecord::PARTS,
            [
                <GroundCommand as BusMessage>::ROS_TYPE,
                <GroundCommandVerdict as BusMessage>::ROS_TYPE
            ]
        );
    }
}
