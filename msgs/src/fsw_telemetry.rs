use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_flags, check_padding, WireCheck, WireFault};
use crate::{Flag, Padding, Time};

/// FSW to ground, once per FSW frame (decimated for ROS 2): estimates, commands, demands,
/// mode and the counters a flight-computer qualification asks for.
#[repr(C)]
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Serialize,
    Deserialize,
    FromBytes,
    IntoBytes,
    Immutable,
    KnownLayout,
)]
#[cfg_attr(
    feature = "iceoryx2",
    derive(ZeroCopySend),
    type_name("zulu_msgs::FswTelemetry")
)]
pub struct FswTelemetry {
    /// Sequence number of the last sensor frame accepted.
    pub seq: u64,
    /// Stamp of that frame.
    pub stamp: Time,
    /// [`crate::FlightPhase`] as u8.
    pub phase: u8,
    /// True while in safe mode.
    pub safe_mode: Flag,
    /// Alignment gap before the first f64 (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<6>,
    /// Angle-of-attack estimate (rad).
    pub alpha_est_rad: f64,
    /// Sideslip estimate (rad).
    pub beta_est_rad: f64,
    /// Guidance pitch-attitude command (rad).
    pub theta_cmd_rad: f64,
    /// Guidance flight-path-angle command (rad).
    pub gamma_cmd_rad: f64,
    /// Lateral-guidance roll-attitude command (rad).
    pub phi_cmd_rad: f64,
    /// Lateral-guidance yaw-attitude command (rad).
    pub psi_cmd_rad: f64,
    /// Commanded flight direction (rad from north).
    pub heading_cmd_rad: f64,
    /// Integral of the gamma error (rad s).
    pub gamma_err_int_rad_s: f64,
    /// Roll, pitch, yaw angular-acceleration demands of the FCS (rad/s^2).
    pub accel_demand_rad_s2: [f64; 3],
    /// Frames accepted.
    pub frames_accepted: u64,
    /// Frames rejected for NaN/Inf values.
    pub rejected_non_finite: u64,
    /// Frames rejected for values outside their physical range.
    pub rejected_out_of_range: u64,
    /// Frames rejected because `seq` repeated the last accepted one.
    pub rejected_duplicate: u64,
    /// Frames rejected because `seq` went backwards.
    pub rejected_out_of_order: u64,
    /// Frames rejected because their stamp did not advance, or jumped.
    pub rejected_stale: u64,
    /// Bad cycles in a row right now (safe mode after the configured number).
    pub consecutive_bad: u32,
    /// Alignment gap before the next u64 (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad1: Padding<4>,
    /// Cycles that ended after their next release time (real-time mode).
    pub overruns: u64,
    /// Frames skipped: a newer sensor frame replaced one the FSW never processed.
    pub frames_skipped: u64,
    /// Telemetry samples the real-time loop could not queue (queue full).
    pub telemetry_dropped: u64,
    /// Compute time of the last cycle (ns).
    pub cycle_time_ns: u64,
    /// Largest cycle compute time so far (ns).
    pub max_cycle_time_ns: u64,
    /// Commands the FSW sent after the time their frame was due back at the plant (real
    /// time; its own view on the shared CLOCK_MONOTONIC; the plant's count is authoritative).
    pub deadline_misses: u64,
    /// Releases that got no cycle of their own (overruns, late wake-ups; real time).
    pub missed_releases: u64,
    /// Publishes of the FSW's own messages that the transport refused (counted, not fatal).
    pub publish_failures: u64,
    /// Ground commands accepted (each applied at the frame boundary after it arrived).
    pub ground_accepted: u64,
    /// `seq` of the last accepted ground command (0 before the first).
    pub ground_last_seq: u64,
    /// Ground commands rejected for a NaN/Inf value.
    pub ground_rejected_non_finite: u64,
    /// Ground commands rejected for a code that is none of the known ones.
    pub ground_rejected_unknown_code: u64,
    /// Ground commands rejected for a value or stamp outside its allowed range.
    pub ground_rejected_out_of_range: u64,
    /// Ground commands rejected because `seq` repeated the last accepted one.
    pub ground_rejected_duplicate: u64,
    /// Ground commands rejected because `seq` was below the last accepted one.
    pub ground_rejected_out_of_order: u64,
    /// Ground commands rejected because `seq` jumped more than the window ahead of the last
    /// accepted one (of 0, before the first).
    pub ground_rejected_seq_jump: u64,
    /// Ground commands rejected because their stamp was too far from the FSW's time.
    pub ground_rejected_stale: u64,
    /// True while a ground command holds safe mode (until the ground releases it).
    pub ground_safe_hold: Flag,
    /// Alignment gap to the 8-byte size (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad2: Padding<7>,
}

impl WireCheck for FswTelemetry {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_flags(&[self.safe_mode, self.ground_safe_hold])?;
        check_padding(self._pad0.is_zero() && self._pad1.is_zero() && self._pad2.is_zero())
    }
}
