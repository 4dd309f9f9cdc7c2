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
//! Commands that fail [`command_check::check_command`] are rejected and counted by cause.

pub mod command_check;
pub mod cycle;
mod error;
#[cfg(test)]
mod loop_tests;
mod run;
pub mod wait;

pub use error::PlantAppError;
pub use run::{run_plant, run_plant_clocked, run_plant_tapped, PlantStats};

use zulu_msgs::{ActuatorCommand, PlantTruth, SensorFrame};
use zulu_plant::PlantError;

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
    /// Integrates one frame with `cmd` applied; the model's own error if it cannot (a
    /// non-finite state, a command it refuses).
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError>;
}
