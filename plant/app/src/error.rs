//! The `plant` process's errors: each carries its source, up to `main`.

use std::io;
use std::path::PathBuf;

use zulu_bus::BusError;
use zulu_plant::PlantError;
use zulu_runtime::config::ConfigError;
use zulu_runtime::record::RecordError;
use zulu_runtime::stats::StatsError;

/// Why the `plant` process (set-up, loop or teardown) failed.
#[derive(Debug, thiserror::Error)]
pub enum PlantAppError {
    /// Opening an endpoint, a publish the bus refused, a receive that failed.
    #[error("plant: {0}")]
    Bus(#[from] BusError),
    /// `why`: empty, or why no peer could be pinned ([`zulu_bus::unpinned_why`]).
    #[error("plant: the FSW did not connect within {timeout_s:.1} s{why}")]
    NotConnected { timeout_s: f64, why: String },
    /// A stop signal ended the start-up handshake (not a timeout).
    #[error("plant: {reason} before the FSW connected")]
    StoppedBeforeConnect { reason: String },
    #[error("plant: event log: {0}")]
    EventLog(#[source] io::Error),
    #[error("plant: cannot record {what} into {}: {source}", dir.display())]
    RecordOpen {
        what: &'static str,
        dir: PathBuf,
        #[source]
        source: io::Error,
    },
    /// A recorder did not write its file in full (the error names the file); the flight
    /// had reached `stopped_at_t_s` (the plant's time when the loop ended).
    #[error("plant: {what} record: {source} (flight stopped at t = {stopped_at_t_s:.2} s)")]
    RecordFinish {
        what: &'static str,
        stopped_at_t_s: f64,
        #[source]
        source: RecordError,
    },
    #[error("plant: {0}")]
    Stats(#[from] StatsError),
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Loading the vehicle data set (embedded, or `vehicle_dir`): the error names it.
    #[error("{0}")]
    VehicleData(#[source] PlantError),
    /// Building the plant model from the vehicle data and the config.
    #[error("plant model: {0}")]
    Model(#[source] PlantError),
    /// The model refused to integrate a frame even with the held command (the one it last
    /// took): a refusal of a taken command alone is counted (`step_refusals`), not fatal.
    #[error("plant: frame {frame}: even the held command: {source}")]
    Step {
        frame: u64,
        #[source]
        source: PlantError,
    },
    /// The ROS 2 side (zulu_runtime::Ros2Side) could not be set up or started.
    #[error("{0}")]
    Ros2Side(#[source] zulu_runtime::Ros2SideError),
    /// The run's iceoryx2 prefix (zulu_bus::iox2::RunPrefix) was refused.
    #[error("{0}")]
    RunPrefix(#[source] zulu_bus::iox2::PrefixError),
}
