//! The Zulu plant: the 6-DOF truth model the flight software flies against, flying the
//! vehicle data set of [`zulu_vehicle`] (seed section 3.1, "6-DOF Simulation Model").
//!
//! Everything here is pure: no I/O in a step, no allocation per step, no panic on any input.
//!
//! * [`env`]: US 1976 atmosphere, WGS-84 Earth (rotating), J2 gravity, winds.
//! * [`dynamics`]: variable-mass rigid body in ECI, quaternion attitude, RK4 substep
//!   ([`dynamics::step`]), with aero, propulsion, RCS and disturbance loads.
//! * [`events`]: ignition, separation and cutoff, only when the FSW commands them.
//! * [`sensors`]: the sensor frame and the truth record of a state.
//! * [`Plant`]: the frame-level API the plant process calls.

#![forbid(unsafe_code)]
// `!(x > 0.0)` on purpose: it is true for NaN, which must take the same branch as "not positive".
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops walk several fixed arrays in step by engine slot / axis; iterators would hide that.
#![allow(clippy::needless_range_loop)]

pub mod actuators;
pub mod analytic_vehicle;
pub mod config;
pub mod dynamics;
pub mod env;
pub mod error;
pub mod events;
pub mod faults;
pub mod from_vehicle_data;
pub mod model;
pub mod plant;
pub mod point_mass;
pub mod rng;
pub mod sensors;
pub mod state;
pub mod vehicle_model;

pub use config::PlantConfig;
pub use error::{ConfigError, PlantError};
pub use model::Model;
pub use plant::Plant;
pub use state::PlantState;
pub use vehicle_model::VehicleModel;
