//! The Zulu flight software as a pure library: one call per control cycle, sensor frame in,
//! actuator command out, no I/O and no allocation in the cycle.
//!
//! Design source: the Flixan "Air Launched Booster to Orbit" example (the seed), sections 2-4.
//! * parameters: [`FswParams`] (gain table, guidance profile, estimator table, constants, all
//!   from `fsw/data`), configuration: [`FswConfig`] (the `[fsw]` launch-config table);
//! * per cycle ([`FlightSoftware::step`]): [`frame_validation`], [`sequencer`], the alpha/beta
//!   [`angle_estimator`] with its [`washout`], [`lateral_fcs`] guidance, the [`pitch_fcs`] and
//!   [`lateral_fcs`] state feedback, and the [`mixing`] logic to gimbals and RCS jets.
//!
//! Units: ft, slug, lbf, s inside; angles in rad everywhere inside the FSW (the tables' degree
//! columns are converted at load); demands are angular accelerations in rad/s^2.

#![forbid(unsafe_code)]
// `!(x > y)` is written on purpose: it is true for a NaN, which must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod angle_estimator;
pub mod atmosphere;
mod config;
mod constants;
mod error;
mod estimator_table;
mod flight_software;
pub mod frame_validation;
mod gain_table;
pub mod ground_command;
mod guidance_profile;
pub mod kinematics;
pub mod lateral_fcs;
pub mod mixing;
mod params;
pub mod pitch_fcs;
pub mod sequencer;
mod time_table;
pub mod washout;

pub use config::{FswConfig, SensorLimits};
pub use constants::{
    CgBelief, DriftHold, Estimator, FswConstants, Geometry, Insertion, LateralGuidance, Rcs,
    Timeline, Tvc,
};
pub use error::FswError;
pub use estimator_table::{EstimatorCoefficients, EstimatorTable, ESTIMATOR_COLUMNS};
pub use flight_software::{FlightSoftware, PhaseTransition};
pub use gain_table::{FcsGains, GainTable, GAIN_COLUMNS};
pub use guidance_profile::{GuidanceProfile, GuidanceSample, COMMAND_COLUMNS, THRUST3_COL};
pub use params::{
    FswParams, ParamTexts, COMMANDS_FILE, CONSTANTS_FILE, EMBEDDED, EMBEDDED_DIR, ESTIMATOR_FILE,
    GAINS_FILE, PARAM_FILES,
};
pub use time_table::TimeTable;
pub use washout::Washout;
