use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_flags, WireCheck, WireFault};
use crate::{Flag, Time, ENGINE_SLOTS, RCS_JETS};

/// FSW to plant, once per FSW frame: the answer to sensor frame `seq`.
///
/// Gimbal commands are absolute deflections w.r.t. body axes (mount bias included: the stage
/// engines are mounted at +0.7 deg pitch, seed section 3.1) and are already clipped by the FSW
/// to mount +/- 5 deg. Discrete commands are levels, latched by the FSW once given, so that a
/// lost or rejected frame cannot lose an ignition or separation event.
///
/// # Sign conventions (shared by the plant's force model and the FSW's mixing logic)
/// Body axes x forward, y right, z down. An engine with pitch deflection `dy` and yaw
/// deflection `dz` thrusts along the body unit vector
/// `[cos(dy) cos(dz), sin(dz), -sin(dy) cos(dz)]`, applied at its gimbal. So a negative `dy`
/// pushes the tail down (+z force) and pitches the nose up, which is why the seed's pitch mixing
/// gain is negative, `Kml2 = -Iyy/(T l_g)`; a negative `dz` yaws the nose right
/// (`Kml3 = -Izz/(T l_g)`). Roll in stage 1 is differential pitch: engine 1 (left, y = -8.7 ft)
/// `dy1 = mount + Kml2 q_dot + Kml1 p_dot`, engine 2 (right) `dy2 = mount + Kml2 q_dot - Kml1 p_dot`.
/// An RCS throttle `u` in -1..1 is a force of `u * 800 lbf` along **+z body** at the jet.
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
    type_name("zulu_msgs::ActuatorCommand")
)]
pub struct ActuatorCommand {
    /// The `seq` of the sensor frame this command answers.
    pub seq: u64,
    /// The stamp of that sensor frame.
    pub stamp: Time,
    /// Pitch gimbal command per engine slot (rad).
    pub gimbal_pitch_cmd_rad: [f64; ENGINE_SLOTS],
    /// Yaw gimbal command per engine slot (rad).
    pub gimbal_yaw_cmd_rad: [f64; ENGINE_SLOTS],
    /// RCS jet throttles, -1..1 = -/+800 lbf along body z (seed section 1.2).
    pub rcs_throttle: [f64; RCS_JETS],
    /// Ignite the two stage-1 engines (slots 0, 1).
    pub ignite_stage1: Flag,
    /// Separate the two side boosters.
    pub separate_stage1: Flag,
    /// Ignite the stage-2 core engine (slot 2).
    pub ignite_stage2: Flag,
    /// Separate stage 2.
    pub separate_stage2: Flag,
    /// Ignite the stage-3 engine (slot 2 after the second separation).
    pub ignite_stage3: Flag,
    /// Cut off the running engine (orbit insertion).
    pub cutoff: Flag,
    /// The FSW's phase when it produced this command ([`crate::FlightPhase`] as u8).
    pub phase: u8,
    /// True while the FSW is in safe mode.
    pub safe_mode: Flag,
}

impl ActuatorCommand {
    /// The discrete commands and the safe-mode flag, in field order.
    pub fn flags(&self) -> [Flag; 7] {
        [
            self.ignite_stage1,
            self.separate_stage1,
            self.ignite_stage2,
            self.separate_stage2,
            self.ignite_stage3,
            self.cutoff,
            self.safe_mode,
        ]
    }
}

/// 88 bytes, no alignment gap: only the flags can be malformed.
impl WireCheck for ActuatorCommand {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_flags(&self.flags())
    }
}
