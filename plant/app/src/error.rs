//! The `plant` process's errors: each carries its source, up to `main`.

use std::io;
use std::path::PathBuf;

use zulu_bus::BusError;
use zulu_plant::PlantError;
use zulu_runtime::config::ConfigError;
use zulu_runtime::stats::StatsError;
use zulu_vehicle::VehicleDataError;

/// Why the `plant` process (set-up, loop or teardown) failed.
#[derive(Debug, thiserror::Error)]
pub enum PlantAppError {
    /// Opening an endpoint, a publish the bus refused, a receive that failed.
    #[error("plant: {0}")]
    Bus(#[from] BusError),
    #[error("plant: the FSW did not connect within {timeout_s:.1} s")]
    NotConnected { timeout_s: f64 },
    #[error("plant: event log: {0}")]
    EventLog(#[source] io::Error),
    #[error("plant: cannot record {what} into {}: {source}", dir.display())]
    RecordOpen {
        what: &'static str,
        dir: PathBuf,
        #[source]
        source: io::Error,
    },
    #[error("plant: {what} record: {source}")]
    RecordFinish {
        what: &'static str,
        #[source]
        source: io::Error,
    },
    #[error("plant: {0}")]
    Stats(#[from] StatsError),
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("vehicle data: {0}")]
    VehicleData(#[from] VehicleDataError),
    /// Building the plant model from the vehicle data and the config.
    #[error("plant model: {0}")]
    Model(#[source] PlantError),
    /// The model refused to integrate a frame (a non-finite state, a command it cannot take).
    #[error("plant: frame {frame}: {source}")]
    Step {
        frame: u64,
        #[source]
        source: PlantError,
    },
    /// The ROS 2 side (zulu_runtime::Ros2Side) reports its failures as text.
    #[error("{0}")]
    Ros2Side(String),
    /// The run's iceoryx2 prefix (zulu_bus::iox2::RunPrefix) reports its failures as text.
    #[error("{0}")]
    RunPrefix(String),
}
