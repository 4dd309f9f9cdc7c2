use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_padding, WireCheck, WireFault};
use crate::{Padding, Time};

/// What the FSW made of a ground command, carried as a `u8` in
/// [`GroundCommandVerdict::code`] (`VERDICT_*` constants in `GroundCommandVerdict.msg`):
/// accepted, or the first validation rule it broke (the order of `zulu_fsw::ground_command`,
/// one `FswTelemetry::ground_rejected_*` counter each).
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GroundVerdictCode {
    /// Valid: applied at the frame boundary.
    Accepted = 0,
    /// `heading_change_rad` is NaN or infinite.
    NonFinite = 1,
    /// `code` is none of `GroundCommandCode`.
    UnknownCode = 2,
    /// A heading change beyond the maneuver limit, or a malformed stamp.
    OutOfRange = 3,
    /// `seq` equal to the last accepted one (a retransmission).
    Duplicate = 4,
    /// `seq` below the last accepted one.
    OutOfOrder = 5,
    /// The stamp is too far from the FSW's time, or the FSW has no time yet.
    Stale = 6,
    /// `seq` more than the window (256) ahead of the last accepted one (of 0, before the
    /// first). Checked with the sequence, before the age; the value 7 keeps the older codes.
    SeqJump = 7,
}

impl GroundVerdictCode {
    pub const ALL: [GroundVerdictCode; 8] = [
        GroundVerdictCode::Accepted,
        GroundVerdictCode::NonFinite,
        GroundVerdictCode::UnknownCode,
        GroundVerdictCode::OutOfRange,
        GroundVerdictCode::Duplicate,
        GroundVerdictCode::OutOfOrder,
        GroundVerdictCode::Stale,
        GroundVerdictCode::SeqJump,
    ];

    /// The code with wire value `v`, if there is one.
    ///
    /// ```
    /// use zulu_msgs::GroundVerdictCode;
    /// assert_eq!(GroundVerdictCode::from_u8(6), Some(GroundVerdictCode::Stale));
    /// assert_eq!(GroundVerdictCode::from_u8(7), Some(GroundVerdictCode::SeqJump));
    /// assert_eq!(GroundVerdictCode::from_u8(8), None);
    /// ```
    pub fn from_u8(v: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|c| *c as u8 == v)
    }

    /// The constant's name in `GroundCommandVerdict.msg`, without its `VERDICT_` prefix.
    pub fn name(self) -> &'static str {
        match self {
            GroundVerdictCode::Accepted => "ACCEPTED",
            GroundVerdictCode::NonFinite => "NON_FINITE",
            GroundVerdictCode::UnknownCode => "UNKNOWN_CODE",
            GroundVerdictCode::OutOfRange => "OUT_OF_RANGE",
            GroundVerdictCode::Duplicate => "DUPLICATE",
            GroundVerdictCode::OutOfOrder => "OUT_OF_ORDER",
            GroundVerdictCode::Stale => "STALE",
            GroundVerdictCode::SeqJump => "SEQ_JUMP",
        }
    }
}

/// The FSW's verdict on one ground command it took from its inbox: recorded beside the
/// command (`fsw_ground_commands.csv`) and written to `flight.mcap` on
/// `/zulu/ground_command_verdict`. Not published on the bus.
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
    type_name("zulu_msgs::GroundCommandVerdict")
)]
pub struct GroundCommandVerdict {
    /// Ground commands the FSW has taken so far, this one included (1, 2, ...).
    pub seq: u64,
    /// The FSW's time at the frame boundary the command was applied at (the stamp of its last
    /// accepted sensor frame, the time it was validated against; 0 before the first frame).
    pub stamp: Time,
    /// The command's `seq`, as received.
    pub command_seq: u64,
    /// The command's `code`, as received.
    pub command_code: u8,
    /// [`GroundVerdictCode`] as u8.
    pub code: u8,
    /// Alignment gap to the 8-byte size (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<6>,
}

impl WireCheck for GroundCommandVerdict {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_padding(self._pad0.is_zero())
    }
}
