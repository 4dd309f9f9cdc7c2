//! The Zulu avionics bus messages.
//!
//! Every message is one `#[repr(C)]` struct that is, at the same time,
//! * an iceoryx2 `ZeroCopySend` payload (feature `iceoryx2`): plain old data, fixed size, no
//!   pointers, so the shared-memory bus moves it without serialising;
//! * valid for every bit pattern and free of implicit padding, proven by the compiler through
//!   zerocopy's `FromBytes` and `IntoBytes` derives: booleans are [`Flag`] bytes, alignment
//!   gaps are explicit [`Padding`] fields, so another process's bytes in shared memory are
//!   always *some* value of the type, and [`WireCheck`] says whether they are a message
//!   (module `wire`);
//! * a serde type whose field order is the CDR order of the ROS 2 message of the same name in
//!   the `zulu_msgs` ament package (`msg/*.msg` beside this crate). A test parses the `.msg`
//!   files and fails if a field name, type or order differs from the structs here.
//!
//! Units follow the seed (ft, slug, lbf, s); angles on the bus are radians. Each field name
//! carries its unit.

#![forbid(unsafe_code)]

mod actuator_command;
mod fsw_telemetry;
mod ground_command;
mod ground_command_verdict;
mod health;
pub mod input_file;
mod phase;
mod plant_truth;
mod sensor_frame;
mod time;
mod wire;

pub use actuator_command::ActuatorCommand;
pub use fsw_telemetry::FswTelemetry;
pub use ground_command::{GroundCommand, GroundCommandCode};
pub use ground_command_verdict::{GroundCommandVerdict, GroundVerdictCode};
pub use health::{Health, NodeId, NodeState};
pub use phase::FlightPhase;
pub use plant_truth::PlantTruth;
pub use sensor_frame::SensorFrame;
pub use time::Time;
pub use wire::{check_flags, check_padding, Flag, Padding, WireCheck, WireFault};

/// Engine slots on the bus. Slot 0 and 1 are the stage-1 side boosters (engines 1 and 2),
/// slot 2 is "engine 3": the core engine in stage 2 and the upper-stage engine in stage 3,
/// exactly as the seed's 6-DOF uses it (seed section 3.2, Fig. 3.27 text).
pub const ENGINE_SLOTS: usize = 3;
/// The two RCS jets at (-120, -/+4, 0) ft (seed Init.m, lines 1115-1116).
pub const RCS_JETS: usize = 2;
