//! The `fsw` process: the flight computer on the avionics bus, a thin real-time wrapper
//! around the pure flight-software library.
//!
//! * Lockstep: the FSW steps exactly once per sensor frame, as soon as it arrives
//!   (busy-poll, pinned), and answers it; nothing else paces it.
//! * Real time: an absolute-time periodic loop on CLOCK_MONOTONIC (`clock_nanosleep`,
//!   `TIMER_ABSTIME`), pinned, SCHED_FIFO + mlockall when permitted; each cycle takes the
//!   newest sensor frame without blocking (older ones are counted as skipped, and one
//!   numbered beyond what the clock says the plant has released is refused and counted:
//!   [`frame_slot`]) and measures its release jitter, compute time and overrun.
//!
//! The loop never blocks on recording or telemetry: records go through a bounded lock-free
//! SPSC queue (rtrb) to a non-real-time writer thread; a full queue drops and counts
//! (`FswTelemetry::telemetry_dropped`), except in lockstep, where records must be lossless
//! and the loop has no deadline. A plant silent for `peer_timeout_frames` frame lengths puts
//! the FSW in safe mode, said on stderr and in its `Health`.

pub mod cycle;
mod error;
mod ground;
#[cfg(test)]
mod loop_tests;
mod reoffer;
mod run;
mod slot;
pub mod wait;

pub use error::FswAppError;
pub use ground::{
    verdict_code, GroundInbox, GroundVerdict, WithGroundCommands, GROUND_COMMANDS_PER_FRAME,
    GROUND_QUEUE_CAPACITY,
};
pub use reoffer::{Reoffers, ANSWERS_AGAIN_MAX};
pub use run::{run_fsw, run_fsw_clocked, run_fsw_tapped, ForeignFromPlant, FswStats};
pub use slot::{frame_slot, FrameSlot};

use zulu_msgs::{ActuatorCommand, FswTelemetry, GroundCommand, SensorFrame};

/// What the process needs of the flight software.
pub trait FlightComputer {
    /// One control cycle on one sensor frame.
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand;
    /// The telemetry snapshot after the last cycle. The loop uses a frame's `seq` and
    /// `stamp` (its health reports, logs, the test stall) only once the flight computer has
    /// validated the frame: when `frames_accepted` went up in its `step`, the `seq` and
    /// `stamp` here (the last accepted frame's). In real time the `seq` that chooses the frame
    /// and moves the schedule is checked first against the clock ([`frame_slot`]).
    fn telemetry(&self) -> FswTelemetry;
    /// The plant went silent: enter safe mode.
    fn peer_lost(&mut self);
    /// A real-time cycle whose sensor frame did not come by the release time (the flight
    /// software counts it and holds its command). Stand-ins may ignore it.
    fn step_without_frame(&mut self) {}
    /// A ground command, at a frame boundary (before the next `step`; see
    /// [`WithGroundCommands`]). The flight software validates, counts and applies it.
    /// Returns its verdict; stand-ins that take no ground commands ignore it (`None`).
    fn ground_command(&mut self, _cmd: &GroundCommand) -> Option<GroundVerdict> {
        None
    }
    /// Ground-command records dropped so far (real time; see [`WithGroundCommands`]), for
    /// `fsw_stats.json`.
    fn ground_records_dropped(&self) -> u64 {
        0
    }
    /// What the subscriptions feeding it outside the loop (the ground commands' inbox) have
    /// refused so far, by topic, for `fsw_stats.json`'s `bus_rejected`.
    fn inbound_rejected(&self) -> Option<(&'static str, zulu_bus::BusRejects)> {
        None
    }
}
