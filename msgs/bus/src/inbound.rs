//! What a subscriber hands over: a message, or the cause it refused what arrived in its
//! place. Both transports refuse by the same rules and never fail the caller on bad bytes:
//! a sample that is not a message is consumed, counted by its receiver per topic and cause
//! ([`BusRejects`]), and the loop goes on.
//!
//! The causes, and where each is decided:
//! * [`RejectCause::InvalidFlag`], [`RejectCause::NonZeroPadding`]: the message's own
//!   [`WireCheck`] (`zulu_msgs::wire`), on both transports, after the bytes became a value
//!   (shared memory: any byte pattern is one; CDR: a flag byte is read as the byte it is);
//! * [`RejectCause::CdrTruncated`], [`RejectCause::CdrMalformed`]: the CDR payload of a
//!   ROS 2 sample does not decode as the message type (`ros2::decode`);
//! * [`RejectCause::CdrEncapsulation`]: the sample's encapsulation (RTPS representation
//!   identifier) is not one RustDDS decodes as CDR; RustDDS refuses it before the payload is
//!   looked at, without saying which writer sent it.
//!
//! The values (NaN, ranges, sequence) are the receiver's checks, counted by the receiver
//! beside these (`FswTelemetry::rejected_*`, the plant's `rejected`).

use serde::{Deserialize, Serialize};
use zulu_msgs::{WireCheck, WireFault};

/// One sample taken from a subscriber.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Received<M> {
    /// A message whose bytes passed its [`WireCheck`] (its values are the receiver's to check).
    Message(M),
    /// What arrived was not a message of the topic's type: consumed and refused.
    Rejected(RejectCause),
}

impl<M> Received<M> {
    /// The message, if it is one.
    pub fn message(self) -> Option<M> {
        match self {
            Received::Message(m) => Some(m),
            Received::Rejected(_) => None,
        }
    }
}

/// Why a subscriber refused a sample (see the module docs for where each is decided).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RejectCause {
    /// A flag (ROS 2 `bool`) byte other than 0 or 1.
    InvalidFlag,
    /// A padding byte of the shared-memory layout other than 0 (iceoryx2 only: CDR carries
    /// no padding).
    NonZeroPadding,
    /// The CDR payload ends before the message does (ROS 2).
    CdrTruncated,
    /// The CDR payload does not decode as the message type for another reason (ROS 2; the
    /// fixed-size bus messages have none but truncation, other types may).
    CdrMalformed,
    /// An encapsulation other than CDR (ROS 2): the sample's writer is unknown.
    CdrEncapsulation,
}

impl RejectCause {
    pub const ALL: [RejectCause; 5] = [
        RejectCause::InvalidFlag,
        RejectCause::NonZeroPadding,
        RejectCause::CdrTruncated,
        RejectCause::CdrMalformed,
        RejectCause::CdrEncapsulation,
    ];

    /// The cause's key in the stats files (`BusRejects`' field names).
    pub fn name(self) -> &'static str {
        match self {
            RejectCause::InvalidFlag => "invalid_flag",
            RejectCause::NonZeroPadding => "non_zero_padding",
            RejectCause::CdrTruncated => "cdr_truncated",
            RejectCause::CdrMalformed => "cdr_malformed",
            RejectCause::CdrEncapsulation => "cdr_encapsulation",
        }
    }
}

impl From<WireFault> for RejectCause {
    fn from(f: WireFault) -> Self {
        match f {
            WireFault::InvalidFlag => RejectCause::InvalidFlag,
            WireFault::NonZeroPadding => RejectCause::NonZeroPadding,
        }
    }
}

/// `m` as received: the message if its bytes pass [`WireCheck`], else the cause. Every
/// subscriber of both transports hands a value through this before anyone sees it.
pub fn accept<M: WireCheck>(m: M) -> Received<M> {
    match m.wire_check() {
        Ok(()) => Received::Message(m),
        Err(fault) => Received::Rejected(fault.into()),
    }
}

/// What one topic's subscriber refused, by cause, plus the receive calls the transport
/// itself failed (not tied to a sample: an iceoryx2 connection to a publisher that could not
/// be made, a DDS read error). Field names are the [`RejectCause::name`]s.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BusRejects {
    pub invalid_flag: u64,
    pub non_zero_padding: u64,
    pub cdr_truncated: u64,
    pub cdr_malformed: u64,
    pub cdr_encapsulation: u64,
    /// Receive calls that failed in the transport (each ends that poll; the next may work).
    pub receive_failed: u64,
}

impl BusRejects {
    /// Counts one refused sample.
    pub fn count(&mut self, cause: RejectCause) {
        *self.slot(cause) += 1;
    }

    /// Counts one failed receive call.
    pub fn count_receive_failure(&mut self) {
        self.receive_failed += 1;
    }

    /// Refused samples of `cause`.
    pub fn of(&self, cause: RejectCause) -> u64 {
        match cause {
            RejectCause::InvalidFlag => self.invalid_flag,
            RejectCause::NonZeroPadding => self.non_zero_padding,
            RejectCause::CdrTruncated => self.cdr_truncated,
            RejectCause::CdrMalformed => self.cdr_malformed,
            RejectCause::CdrEncapsulation => self.cdr_encapsulation,
        }
    }

    /// Refused samples, all causes (failed receive calls are not samples: not included).
    pub fn rejected(&self) -> u64 {
        RejectCause::ALL.iter().map(|c| self.of(*c)).sum()
    }

    /// Everything counted: refused samples and failed receive calls.
    pub fn total(&self) -> u64 {
        self.rejected() + self.receive_failed
    }

    /// Adds `other`'s counts.
    pub fn add(&mut self, other: &BusRejects) {
        for c in RejectCause::ALL {
            *self.slot(c) += other.of(c);
        }
        self.receive_failed += other.receive_failed;
    }

    fn slot(&mut self, cause: RejectCause) -> &mut u64 {
        match cause {
            RejectCause::InvalidFlag => &mut self.invalid_flag,
            RejectCause::NonZeroPadding => &mut self.non_zero_padding,
            RejectCause::CdrTruncated => &mut self.cdr_truncated,
            RejectCause::CdrMalformed => &mut self.cdr_malformed,
            RejectCause::CdrEncapsulation => &mut self.cdr_encapsulation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::{ActuatorCommand, Flag};

    #[test]
    fn counts_name_their_cause_and_add_up() {
        let mut r = BusRejects::default();
        for (i, c) in RejectCause::ALL.into_iter().enumerate() {
            for _ in 0..=i {
                r.count(c);
            }
        }
        r.count_receive_failure();
        let json = serde_json::to_value(r).unwrap();
        for (i, c) in RejectCause::ALL.into_iter().enumerate() {
            assert_eq!(r.of(c), i as u64 + 1);
            assert_eq!(json[c.name()], i as u64 + 1, "{json}");
        }
        assert_eq!(json["receive_failed"], 1);
        assert_eq!(r.rejected(), 15);
        assert_eq!(r.total(), 16);
        let mut twice = r;
        twice.add(&r);
        assert_eq!(twice.total(), 32);
    }

    #[test]
    fn accept_refuses_by_the_message_s_own_check() {
        let good = ActuatorCommand {
            cutoff: Flag::TRUE,
            ..Default::default()
        };
        assert_eq!(accept(good), Received::Message(good));
        let bad = ActuatorCommand {
            cutoff: Flag::from_byte(2),
            ..Default::default()
        };
        assert_eq!(accept(bad), Received::Rejected(RejectCause::InvalidFlag));
        assert_eq!(accept(bad).message(), None);
    }
}
