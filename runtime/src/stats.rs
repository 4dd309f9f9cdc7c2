//! The processes' stats files: what each process did, written at its end into the run
//! directory and read back, typed, by the launcher. One definition each, on both sides: a
//! renamed field or a lost file is a loud failure of the run, never a silent zero.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::RtStatus;
use zulu_bus::BusRejects;

/// The FSW's stats file in the run directory.
pub const FSW_STATS_FILE: &str = "fsw_stats.json";
/// The plant's stats file in the run directory.
pub const PLANT_STATS_FILE: &str = "plant_stats.json";

/// What the FSW did, written to `fsw_stats.json` for the launcher.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FswStats {
    pub cycles: u64,
    pub frames_stepped: u64,
    pub safe_mode_entries: u64,
    pub peer_timeouts: u64,
    pub peer_recoveries: u64,
    pub frames_skipped: u64,
    /// Lockstep: copies of the frame last stepped (the plant's watchdog offers a frame again
    /// when the answer is late) answered again with the command already sent for it, not
    /// stepped again (the FSW's `Reoffers`).
    pub frames_reoffered: u64,
    pub overruns: u64,
    /// Real time: releases that got no cycle of their own (an overrun, a late wake-up).
    pub missed_releases: u64,
    /// Real time: commands sent after the time their frame was due back at the plant (the
    /// FSW's own view; the plant's `deadline_misses` is authoritative).
    pub deadline_misses: u64,
    /// Publishes the transport refused: counted, said once, not fatal (a lockstep command
    /// excepted).
    pub publish_failures: u64,
    pub records_dropped: u64,
    /// Heartbeats the health recorder could not take (real time only; lockstep waits).
    pub health_records_dropped: u64,
    /// Ground-command records the recorder could not take (real time only).
    pub ground_records_dropped: u64,
    /// Samples the ROS 2 monitor could not take (its queue was full).
    pub monitor_dropped: u64,
    /// What the process's ROS 2 side lost (written by the process after the side stopped).
    pub side: SideCounts,
    /// Real time: frames whose seq names a frame the plant cannot have sent yet by the shared
    /// clock (its release is still to come): refused before anything of them is used (the
    /// FSW's `frame_slot`).
    pub frames_ahead_of_clock: u64,
    /// Samples dropped because a publisher other than the plant's pinned one sent them (or
    /// before the pin), per topic ("Peers" in the zulu_bus docs).
    pub foreign_samples: ForeignFromPlant,
    /// Times a restarted plant's publishers were pinned in place of the gone ones.
    pub peer_repins: u64,
    pub max_cycle_time_ns: u64,
    /// Samples the bus refused before the loop saw them, per topic (`sensor_frame`,
    /// `plant/health`, and `ground_command` when subscribed) and cause: malformed bytes
    /// (flag, padding, CDR), and failed receive calls. Never fatal; the frames' values are
    /// checked and counted apart (`FswTelemetry::rejected_*`). docs/bus_messages.md.
    pub bus_rejected: BTreeMap<String, BusRejects>,
    /// Sum of `bus_rejected`, every topic and cause.
    pub bus_rejected_total: u64,
    /// The stamp of the last frame the FSW stepped (s): how far the plant got, even when
    /// the plant's own records end earlier (a killed plant).
    pub last_frame_t_s: f64,
    pub end_reason: String,
    /// The stop signal (SIGINT, SIGTERM, SIGHUP) this process received, if any: the launcher
    /// fails a run whose process was stopped by a signal it did not send itself.
    pub stop_signal: Option<i32>,
    pub rt: RtStatus,
}

/// What the plant did, written to `plant_stats.json` for the launcher.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantStats {
    pub frames: u64,
    pub commands_accepted: u64,
    /// Commands refused by their values (`command_check`), by cause.
    pub rejected: RejectCounts,
    pub rejected_total: u64,
    /// Samples the bus refused before the loop saw them, per topic (`actuator_command`,
    /// `fsw/health`) and cause: malformed bytes (flag, padding, CDR), and failed receive
    /// calls. Never fatal. docs/bus_messages.md.
    pub bus_rejected: BTreeMap<String, BusRejects>,
    /// Sum of `bus_rejected`, every topic and cause.
    pub bus_rejected_total: u64,
    /// Frames integrated with the held last command (FSW silent or late).
    pub held_frames: u64,
    /// Real time: commands that were not back before the next frame.
    pub deadline_misses: u64,
    /// Real time: commands that arrived after their frame (also counted as misses).
    pub late_commands: u64,
    pub peer_timeouts: u64,
    pub peer_recoveries: u64,
    /// Lockstep: answers equal to the command last taken (the FSW answers a frame the
    /// watchdog offered again with the command it already sent): passed over.
    pub answers_repeated: u64,
    /// Commands taken (they passed every check) that the model's step still refused: the
    /// frame was integrated with the last command it took instead.
    pub step_refusals: u64,
    /// Lockstep at `run.lockstep_speedup_max`: the wall-clock period of a paced frame (ns;
    /// 0: unpaced), and the times the flight fell so far behind its pace that the schedule
    /// restarted instead of catching up in a burst.
    pub pace_period_ns: u64,
    pub pace_reanchors: u64,
    pub insertion_time_s: Option<f64>,
    pub end_time_s: f64,
    pub end_reason: String,
    /// The stop signal (SIGINT, SIGTERM, SIGHUP) this process received, if any: the launcher
    /// fails a run whose process was stopped by a signal it did not send itself.
    pub stop_signal: Option<i32>,
    pub truth_records_dropped: u64,
    /// Sensor frames / heartbeats the recorders could not take (real time only; lockstep waits).
    pub sensor_records_dropped: u64,
    pub health_records_dropped: u64,
    /// Truth samples the ROS 2 monitor could not take (its queue was full).
    pub monitor_dropped: u64,
    /// What the process's ROS 2 side lost (written by the process after the side stopped).
    pub side: SideCounts,
    /// Samples dropped because a publisher other than the FSW's pinned one sent them (or
    /// before the pin), per topic ("Peers" in the zulu_bus docs).
    pub foreign_samples: ForeignFromFsw,
    /// Times a restarted FSW's publishers were pinned in place of the gone ones.
    pub peer_repins: u64,
    pub rt: RtStatus,
}

/// Foreign samples on the FSW's two subscriptions (see [`FswStats::foreign_samples`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForeignFromPlant {
    pub sensor_frame: u64,
    pub plant_health: u64,
}

/// Foreign samples on the plant's two subscriptions (see [`PlantStats::foreign_samples`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForeignFromFsw {
    pub actuator_command: u64,
    pub fsw_health: u64,
}

/// The losses of a process's ROS 2 side thread (zero without one).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideCounts {
    /// Monitoring samples the DDS publishers refused (full reliable window).
    pub outlet_refused: u64,
    /// Inbound samples (ground commands) dropped because the loop's inbox was full.
    pub inbound_dropped: u64,
    /// DDS receive errors on the inbound subscriptions.
    pub inbound_errors: u64,
}

/// Rejected commands by cause.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RejectCounts {
    pub non_finite: u64,
    pub out_of_range: u64,
    pub duplicate: u64,
    pub out_of_order: u64,
    pub stale: u64,
}

impl RejectCounts {
    /// Every rejected command, whatever its cause.
    pub fn total(&self) -> u64 {
        self.non_finite + self.out_of_range + self.duplicate + self.out_of_order + self.stale
    }
}

/// Why a stats file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: cannot write: {source}")]
    Write {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: not a valid stats file: {source}")]
    Format {
        file: PathBuf,
        #[source]
        source: serde_json::Error,
    },
}

/// Writes `stats` as `dir/name` (pretty JSON).
pub fn write_stats<T: Serialize>(dir: &Path, name: &str, stats: &T) -> Result<(), StatsError> {
    let file = dir.join(name);
    let json = serde_json::to_string_pretty(stats).map_err(|source| StatsError::Format {
        file: file.clone(),
        source,
    })?;
    std::fs::write(&file, json).map_err(|source| StatsError::Write { file, source })
}

/// Reads `dir/name` as `T`: a missing file, a missing field or an unknown one is an error.
pub fn read_stats<T: DeserializeOwned>(dir: &Path, name: &str) -> Result<T, StatsError> {
    let file = dir.join(name);
    let text = std::fs::read_to_string(&file).map_err(|source| StatsError::Read {
        file: file.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| StatsError::Format { file, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_round_trip_and_a_missing_or_renamed_field_is_refused() {
        let dir = std::env::temp_dir().join(format!("zulu_stats_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stats = FswStats {
            safe_mode_entries: 3,
            end_reason: "plant finished".into(),
            ..Default::default()
        };
        write_stats(&dir, FSW_STATS_FILE, &stats).unwrap();
        let back: FswStats = read_stats(&dir, FSW_STATS_FILE).unwrap();
        assert_eq!(back, stats);
        let text = std::fs::read_to_string(dir.join(FSW_STATS_FILE)).unwrap();
        std::fs::write(
            dir.join(FSW_STATS_FILE),
            text.replace("safe_mode_entries", "safe_entries"),
        )
        .unwrap();
        assert!(matches!(
            read_stats::<FswStats>(&dir, FSW_STATS_FILE),
            Err(StatsError::Format { .. })
        ));
        assert!(matches!(
            read_stats::<PlantStats>(&dir, PLANT_STATS_FILE),
            Err(StatsError::Read { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
