//! What makes a message's bytes a message: every bus type is valid for every bit pattern
//! (zerocopy's `FromBytes`, checked by the compiler), so reading one from shared memory written
//! by another process is defined whatever it holds; what the bytes *mean* is then checked
//! here, before anything else reads them.
//!
//! Two things are not data and are checked by [`WireCheck`]:
//! * a [`Flag`] (a ROS 2 `bool`: one byte, 0 or 1 in CDR) holding any other byte;
//! * a [`Padding`] byte that is not zero. The iceoryx2 layout is `#[repr(C)]`; its alignment
//!   gaps are explicit fields (zerocopy's `IntoBytes` refuses implicit padding), always sent as
//!   zeros, never carried in CDR. A non-zero one means the sender is not a Zulu process, and
//!   refusing it keeps one byte pattern per accepted message (equality of two messages is
//!   equality of their bytes).
//!
//! Values (NaN, ranges, sequence numbers) are the receiver's own checks, by cause
//! (`zulu_fsw::frame_validation`, the plant's `command_check`, `zulu_fsw::ground_command`).

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

/// Why a message's bytes are not a message (independent of what its values say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error)]
pub enum WireFault {
    /// A flag byte other than 0 (false) or 1 (true).
    #[error("a flag (bool) byte other than 0 or 1")]
    InvalidFlag,
    /// A padding byte of the shared-memory layout other than 0.
    #[error("a non-zero padding byte")]
    NonZeroPadding,
}

/// The wire-level check of one message type; see the module docs.
pub trait WireCheck {
    /// `Ok` if every flag is 0 or 1 and every padding byte 0; else the first fault found.
    fn wire_check(&self) -> Result<(), WireFault>;
}

/// A boolean on the bus: one byte, 0 = false, 1 = true, as ROS 2's `bool` in CDR. Any byte
/// is a valid `Flag` (unlike a Rust `bool`, for which any byte but 0 and 1 is undefined
/// behaviour), so a message read from shared memory is always a value; a flag that is
/// neither 0 nor 1 is refused by [`WireCheck`] and counted, never read as true or false.
///
/// Serde: a flag of 0 or 1 is a `bool` (CDR byte-identical to a Rust `bool`, `true`/`false`
/// in JSON); any other byte is kept as the `u8` it is, so a refused message can be recorded
/// and examined as received. CDR decoding reads the byte (`u8`), whatever it is, and leaves
/// the verdict to [`WireCheck`], so both transports refuse it the same way.
#[repr(C)]
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, FromBytes, IntoBytes, Immutable, KnownLayout,
)]
#[cfg_attr(
    feature = "iceoryx2",
    derive(ZeroCopySend),
    type_name("zulu_msgs::Flag")
)]
pub struct Flag(u8);

impl Flag {
    pub const FALSE: Flag = Flag(0);
    pub const TRUE: Flag = Flag(1);

    /// The flag of `b`.
    pub const fn new(b: bool) -> Self {
        Flag(b as u8)
    }

    /// The byte as received, valid or not (for tests and for building foreign bytes).
    pub const fn from_byte(byte: u8) -> Self {
        Flag(byte)
    }

    /// The byte as it is on the wire.
    pub const fn byte(self) -> u8 {
        self.0
    }

    /// `Some(true)` for 1, `Some(false)` for 0, `None` for any other byte.
    pub const fn get(self) -> Option<bool> {
        match self.0 {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }

    /// Whether the flag is 0 or 1.
    pub const fn is_valid(self) -> bool {
        self.0 <= 1
    }

    /// True for 1. Meant for messages that passed [`WireCheck`] (every receiver checks before
    /// use), where 0 and 1 are the only bytes; an unchecked invalid byte reads as false here,
    /// the conservative reading of a discrete command.
    pub const fn is_set(self) -> bool {
        self.0 == 1
    }
}

impl From<bool> for Flag {
    fn from(b: bool) -> Self {
        Flag::new(b)
    }
}

impl Serialize for Flag {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.get() {
            Some(b) => s.serialize_bool(b),
            None => s.serialize_u8(self.0),
        }
    }
}

impl<'de> Deserialize<'de> for Flag {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct FlagVisitor;
        impl serde::de::Visitor<'_> for FlagVisitor {
            type Value = Flag;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("a bool or a byte")
            }
            fn visit_bool<E: serde::de::Error>(self, b: bool) -> Result<Flag, E> {
                Ok(Flag::new(b))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Flag, E> {
                u8::try_from(v)
                    .map(Flag)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
        }
        if d.is_human_readable() {
            // JSON and the like: `true`/`false`, or the number a refused byte was kept as.
            d.deserialize_any(FlagVisitor)
        } else {
            // CDR: the byte itself (a Rust bool would refuse 2 with an opaque decode error).
            d.deserialize_u8(FlagVisitor)
        }
    }
}

/// `N` alignment-gap bytes of a `#[repr(C)]` message, explicit so that zerocopy can prove
/// the type has no implicit padding. Zulu sends zeros; [`WireCheck`] refuses anything else.
/// Not part of the ROS 2 message: fields of this type are `#[serde(skip)]`, so CDR and the
/// `.msg` files are exactly the fields around them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, FromBytes, IntoBytes, Immutable, KnownLayout)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend))]
pub struct Padding<const N: usize>([u8; N]);

impl<const N: usize> Padding<N> {
    pub const ZERO: Self = Padding([0; N]);

    /// Whether every byte is zero.
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|b| *b == 0)
    }

    /// The bytes as received.
    pub fn bytes(&self) -> [u8; N] {
        self.0
    }
}

impl<const N: usize> Default for Padding<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// `Err(InvalidFlag)` if any of `flags` is neither 0 nor 1.
pub fn check_flags(flags: &[Flag]) -> Result<(), WireFault> {
    if flags.iter().all(|f| f.is_valid()) {
        Ok(())
    } else {
        Err(WireFault::InvalidFlag)
    }
}

/// `Err(NonZeroPadding)` unless `zero` (a padding field's [`Padding::is_zero`]).
pub fn check_padding(zero: bool) -> Result<(), WireFault> {
    if zero {
        Ok(())
    } else {
        Err(WireFault::NonZeroPadding)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flag_is_a_bool_in_cdr_and_json_and_keeps_an_invalid_byte() {
        for (flag, b) in [(Flag::FALSE, false), (Flag::TRUE, true)] {
            assert_eq!(serde_json::to_string(&flag).unwrap(), b.to_string());
            assert_eq!(serde_json::from_str::<Flag>(&b.to_string()).unwrap(), flag);
            assert_eq!(flag.get(), Some(b));
        }
        let bad = Flag::from_byte(3);
        assert_eq!(bad.get(), None);
        assert!(!bad.is_set() && !bad.is_valid());
        assert_eq!(serde_json::to_string(&bad).unwrap(), "3");
        assert_eq!(serde_json::from_str::<Flag>("3").unwrap(), bad);
        assert!(serde_json::from_str::<Flag>("256").is_err());
    }

    #[test]
    fn checks_name_the_fault() {
        assert_eq!(check_flags(&[Flag::TRUE, Flag::FALSE]), Ok(()));
        assert_eq!(
            check_flags(&[Flag::TRUE, Flag::from_byte(2)]),
            Err(WireFault::InvalidFlag)
        );
        assert_eq!(check_padding(Padding::<3>::ZERO.is_zero()), Ok(()));
        let p = Padding::<3>::read_from_bytes(&[0, 0, 9]).unwrap();
        assert_eq!(check_padding(p.is_zero()), Err(WireFault::NonZeroPadding));
    }
}
