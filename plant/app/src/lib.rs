//! The `plant` process: a thin bus wrapper (PX4 simulator pattern) around a pure plant model.
//!
//! Per frame k the plant publishes sensor frame k (and its truth, recorded), waits for the
//! FSW's answer to frame k, and integrates frame k with it:
//! * lockstep: it waits as long as the FSW takes (busy-poll; naps between polls when paced,
//!   `run.lockstep_speedup_max`), so the flight is a pure function of the config;
//! * real time: frame k starts at `epoch + k dt` on CLOCK_MONOTONIC; a command that is not
//!   back before the next frame is a deadline miss and the last command is held.
//!
//! A silent FSW (no valid answer for `peer_timeout_frames` frame lengths) is reported. In
//! real time the last command is held, as actuator hardware would; in lockstep the plant
//! keeps waiting for the answer (integrating without it would make the flight depend on
//! wall-clock stalls) and offers the frame again, so a restarted FSW is picked up.
//! Commands that fail [`command_check::check_command`] or the model's own limits
//! ([`PlantModel::refuses`], the check its step makes) are rejected and counted by cause.
//! A frame is never integrated below ground: the flight ends there, named.

pub mod command_check;
pub mod cycle;
mod error;
#[cfg(test)]
mod loop_tests;
mod run;
pub mod wait;

pub use error::PlantAppError;
pub use run::{run_plant, run_plant_clocked, run_plant_tapped, ForeignFromFsw, PlantStats};

use zulu_msgs::{ActuatorCommand, PlantTruth, SensorFrame};
/// The model's error ([`PlantModel::step_frame`]), re-exported for models outside the plant
/// crates.
pub use zulu_plant::PlantError;

/// What the process needs of a plant model.
pub trait PlantModel {
    /// Simulation time since release (s).
    fn time_s(&self) -> f64;
    /// What the sensors read now (its `seq` is the frame number).
    fn sensors(&self) -> SensorFrame;
    /// The true state now.
    fn truth(&self) -> PlantTruth;
    /// Both, as published each frame; a model that shares their work overrides this.
    fn sensors_and_truth(&self) -> (SensorFrame, PlantTruth) {
        (self.sensors(), self.truth())
    }
    /// The model's own limits on `cmd` now: the very check its [`PlantModel::step_frame`]
    /// makes first, so that a command the process takes is never refused by the step. The
    /// process calls it after [`command_check::check_command`]; default: no limits beyond
    /// that check.
    fn refuses(&self, cmd: &ActuatorCommand) -> Option<command_check::Rejection> {
        let _ = cmd;
        None
    }
    /// Integrates one frame with `cmd` applied. An `Err` leaves the model as it was: the
    /// process counts it (`PlantStats::step_refusals`) and integrates the frame with the
    /// last command the model took instead.
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError>;
}

/// The 6-DOF library (`zulu_plant::Plant`) as the process's plant model: its own command
/// check ([`zulu_plant::Plant::check_command`], the one its step makes) is
/// [`PlantModel::refuses`].
pub struct SixDof(pub zulu_plant::Plant);

impl PlantModel for SixDof {
    fn time_s(&self) -> f64 {
        self.0.time_s()
    }
    fn sensors(&self) -> SensorFrame {
        self.0.sensors()
    }
    fn truth(&self) -> PlantTruth {
        self.0.truth()
    }
    fn sensors_and_truth(&self) -> (SensorFrame, PlantTruth) {
        self.0.sensors_and_truth()
    }
    fn refuses(&self, cmd: &ActuatorCommand) -> Option<command_check::Rejection> {
        match self.0.check_command(cmd) {
            Ok(()) => None,
            Err(PlantError::NonFiniteCommand { .. }) => Some(command_check::Rejection::NonFinite),
            Err(_) => Some(command_check::Rejection::OutOfRange),
        }
    }
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        self.0.step_frame(cmd)
    }
}
