//! The `fsw` process's errors: each carries its source, up to `main`.

use std::io;
use std::path::PathBuf;

use zulu_bus::BusError;
use zulu_fsw::FswError;
use zulu_runtime::config::ConfigError;
use zulu_runtime::record::RecordError;
use zulu_runtime::stats::StatsError;

/// Why the `fsw` process (set-up, loop or teardown) failed.
#[derive(Debug, thiserror::Error)]
pub enum FswAppError {
    /// Opening an endpoint, a lockstep command the bus refused, a receive that failed.
    #[error("fsw: {0}")]
    Bus(#[from] BusError),
    /// `why`: empty, or why no peer could be pinned ([`zulu_bus::unpinned_why`]).
    #[error("fsw: the plant did not connect within {timeout_s:.1} s{why}")]
    NotConnected { timeout_s: f64, why: String },
    /// A stop signal ended the start-up handshake (not a timeout).
    #[error("fsw: {reason} before the plant connected")]
    StoppedBeforeConnect { reason: String },
    #[error("fsw: event log: {0}")]
    EventLog(#[source] io::Error),
    #[error("fsw: cannot record {what} into {}: {source}", dir.display())]
    RecordOpen {
        what: &'static str,
        dir: PathBuf,
        #[source]
        source: io::Error,
    },
    /// A recorder did not write its file in full (the error names the file); the flight
    /// had reached `stopped_at_t_s` (the stamp of the last frame the FSW stepped).
    #[error("fsw: {what} record: {source} (flight stopped at t = {stopped_at_t_s:.2} s)")]
    RecordFinish {
        what: &'static str,
        stopped_at_t_s: f64,
        #[source]
        source: RecordError,
    },
    #[error("fsw: {0}")]
    Stats(#[from] StatsError),
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The FSW cycles once per bus frame: its process file must say one rate twice.
    #[error(
        "{}: fsw.rate_hz = {fsw_rate_hz} but process.frame_rate_hz = {frame_rate_hz}: the FSW cycles once per frame",
        file.display()
    )]
    RateMismatch {
        file: PathBuf,
        fsw_rate_hz: u32,
        frame_rate_hz: f64,
    },
    #[error("FSW parameters: {0}")]
    Params(#[source] FswError),
    #[error("flight software: {0}")]
    FlightSoftware(#[source] FswError),
    #[error("ground-command log or record: {0}")]
    GroundOpen(#[source] io::Error),
    #[error("fsw: ground-command record: {0}")]
    GroundRecord(#[source] RecordError),
    /// The ROS 2 side (zulu_runtime::Ros2Side) could not be set up or started.
    #[error("{0}")]
    Ros2Side(#[source] zulu_runtime::Ros2SideError),
    /// The run's iceoryx2 prefix (zulu_bus::iox2::RunPrefix) was refused.
    #[error("{0}")]
    RunPrefix(#[source] zulu_bus::iox2::PrefixError),
    /// A test key asks for a fault this build cannot inject: refused, never ignored.
    #[error(
        "fsw: timing.inject_stall_* is set but this fsw was built without the `fault-injection` feature (the flight build)"
    )]
    FaultInjectionNotBuilt,
}
