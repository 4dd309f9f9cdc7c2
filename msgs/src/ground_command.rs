use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_padding, WireCheck, WireFault};
use crate::{Padding, Time};

/// What a [`GroundCommand`] asks of the FSW, carried as a `u8` in [`GroundCommand::code`]
/// (ROS 2 has no enums: `uint8` with named constants `CODE_*` in `GroundCommand.msg`).
///
/// The set is what a launch vehicle's GNC console needs in flight and nothing more:
/// take the vehicle passive (safe mode), give it back, and retarget the lateral maneuver.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GroundCommandCode {
    /// Enter safe mode (gimbals to the mount, RCS off) and hold it: the FSW's own recovery
    /// rule cannot lift a ground-commanded safe mode, only [`Self::SafeModeExit`] can.
    SafeModeEnter = 1,
    /// Release the ground hold of safe mode: control resumes when the FSW's own recovery rule
    /// allows (at the next frame if the sensor data are good; never if `safe_mode_latching`).
    SafeModeExit = 2,
    /// Retarget the lateral maneuver: the flight-direction command moves from where it is to
    /// the reference direction plus [`GroundCommand::heading_change_rad`], at the configured
    /// rate, from the frame the command is applied on. Replaces the planned maneuver.
    HeadingChange = 3,
}

impl GroundCommandCode {
    pub const ALL: [GroundCommandCode; 3] = [
        GroundCommandCode::SafeModeEnter,
        GroundCommandCode::SafeModeExit,
        GroundCommandCode::HeadingChange,
    ];

    /// The code with wire value `v`, if there is one (0 is none: a default-constructed
    /// message commands nothing).
    ///
    /// ```
    /// use zulu_msgs::GroundCommandCode;
    /// assert_eq!(GroundCommandCode::from_u8(1), Some(GroundCommandCode::SafeModeEnter));
    /// assert_eq!(GroundCommandCode::from_u8(0), None);
    /// ```
    pub fn from_u8(v: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|c| *c as u8 == v)
    }

    /// The constant's name in `GroundCommand.msg`, without its `CODE_` prefix.
    pub fn name(self) -> &'static str {
        match self {
            GroundCommandCode::SafeModeEnter => "SAFE_MODE_ENTER",
            GroundCommandCode::SafeModeExit => "SAFE_MODE_EXIT",
            GroundCommandCode::HeadingChange => "HEADING_CHANGE",
        }
    }
}

/// Ground station to FSW, on ROS 2 only (`/zulu/ground_command`) and only when the launch
/// config sets `[ros2] ground_commands = true`; otherwise the FSW does not subscribe at all.
///
/// The FSW applies an accepted command at its next frame boundary. It rejects and counts
/// (never panics on) a non-finite value, an unknown code, an out-of-range value or stamp, a
/// `seq` equal to (duplicate) or below (out of order) the last accepted one, and a stamp more
/// than `[fsw] ground_command_max_age_s` away from the FSW's time (stale).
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
    type_name("zulu_msgs::GroundCommand")
)]
pub struct GroundCommand {
    /// The ground's command counter: each new command takes a higher one.
    pub seq: u64,
    /// When the ground issued it: simulation time since release (the flight's `/clock`).
    pub stamp: Time,
    /// What to do: [`GroundCommandCode`] as u8.
    pub code: u8,
    /// Alignment gap before `heading_change_rad` (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<7>,
    /// `HeadingChange` only: the new heading change from the reference flight direction
    /// (rad, + = right), within the FSW's maneuver limit (10 deg); must be finite for any code.
    pub heading_change_rad: f64,
}

impl WireCheck for GroundCommand {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_padding(self._pad0.is_zero())
    }
}
