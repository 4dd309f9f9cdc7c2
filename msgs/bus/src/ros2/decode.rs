//! Decoding a ROS 2 sample without ever failing the reader: a bus subscription is typed
//! [`Decoded<M>`], whose CDR decoding always succeeds and carries either the message or why
//! the payload is not one. So a malformed sample reaches the subscriber like any other, with
//! its writer's identity (the owner check applies before anything is counted against the
//! topic), instead of surfacing as a read error that names no writer.
//!
//! [`decode`] runs one serialized sample (encapsulation header and payload, as on the wire)
//! through the same RustDDS adapter the subscription uses, for tests and fuzzing.

use std::fmt::{self, Write as _};

use ros2_client::dds::rustdds::no_key::DeserializerAdapter;
use ros2_client::dds::rustdds::serialization::CDRDeserializerAdapter;
use ros2_client::dds::rustdds::RepresentationIdentifier;
use serde::{de::DeserializeOwned, Deserialize, Deserializer};
use zulu_msgs::WireCheck;

use crate::{accept, Received, RejectCause};

/// A sample's payload decoded as `M`, or the cause it is not one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Decoded<M> {
    Value(M),
    Fault(RejectCause),
}

impl<M: WireCheck> Decoded<M> {
    /// What the subscriber hands over: a decoded value still goes through its
    /// [`WireCheck`] (a flag byte of 2 decodes as a value; it is not a message).
    pub(crate) fn received(self) -> Received<M> {
        match self {
            Decoded::Value(m) => accept(m),
            Decoded::Fault(cause) => Received::Rejected(cause),
        }
    }
}

impl<'de, M: Deserialize<'de>> Deserialize<'de> for Decoded<M> {
    /// Never fails: a decoding error of `M` becomes [`Decoded::Fault`] (RustDDS ignores
    /// what follows the value, so nothing is lost by stopping here).
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match M::deserialize(d) {
            Ok(m) => Decoded::Value(m),
            Err(e) => Decoded::Fault(cause_of(&e)),
        })
    }
}

/// cdr-encoding's text for running out of input (`Error::Eof`, cdr-encoding 0.11; the
/// deserializer is generic here, so its error is known only by its text). A test decodes a
/// truncated sample and fails if the text changes.
const CDR_EOF: &str = "unexpected end of input";

/// The cause of a CDR decoding error: truncation, or anything else. Allocation-free: the
/// error's text is compared through a buffer one byte longer than [`CDR_EOF`].
fn cause_of(e: &impl fmt::Display) -> RejectCause {
    struct Head {
        buf: [u8; CDR_EOF.len() + 1],
        len: usize,
    }
    impl fmt::Write for Head {
        fn write_str(&mut self, s: &str) -> fmt::Result {
            let room = self.buf.len() - self.len;
            let n = s.len().min(room);
            self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
            self.len += n;
            // Longer than the buffer: not the Eof text; stop formatting.
            if n < s.len() {
                Err(fmt::Error)
            } else {
                Ok(())
            }
        }
    }
    let mut head = Head {
        buf: [0; CDR_EOF.len() + 1],
        len: 0,
    };
    let whole = write!(head, "{e}").is_ok();
    if whole && &head.buf[..head.len] == CDR_EOF.as_bytes() {
        RejectCause::CdrTruncated
    } else {
        RejectCause::CdrMalformed
    }
}

/// Bytes of the RTPS encapsulation header before the CDR payload (representation identifier,
/// then two option bytes).
pub const ENCAPSULATION_HEADER_LEN: usize = 4;

/// One serialized sample (`sample`: the 4-byte encapsulation header, then the CDR payload)
/// decoded as a bus subscriber decodes it: RustDDS's CDR adapter for the representation
/// identifiers it accepts (anything else: [`RejectCause::CdrEncapsulation`], as RustDDS
/// refuses it), then [`Decoded::received`]. A sample shorter than the header never reaches
/// a reader (RustDDS drops it while parsing the RTPS message): also an encapsulation fault.
pub fn decode<M: DeserializeOwned + WireCheck>(sample: &[u8]) -> Received<M> {
    let Some((header, payload)) = sample.split_at_checked(ENCAPSULATION_HEADER_LEN) else {
        return Received::Rejected(RejectCause::CdrEncapsulation);
    };
    let Ok(rep_id) = RepresentationIdentifier::from_bytes(&header[..2]) else {
        return Received::Rejected(RejectCause::CdrEncapsulation);
    };
    if !<CDRDeserializerAdapter<Decoded<M>> as DeserializerAdapter<Decoded<M>>>::supported_encodings()
        .contains(&rep_id)
    {
        return Received::Rejected(RejectCause::CdrEncapsulation);
    }
    match CDRDeserializerAdapter::<Decoded<M>>::from_bytes(payload, rep_id) {
        Ok(decoded) => decoded.received(),
        // `Decoded` never fails to decode; kept total all the same.
        Err(e) => Received::Rejected(cause_of(&e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::{ActuatorCommand, Flag, GroundCommand, SensorFrame};

    fn cdr_le<M: serde::Serialize>(m: &M) -> Vec<u8> {
        let mut v = vec![0x00, 0x01, 0x00, 0x00];
        v.extend(cdr_encoding::to_vec::<M, byteorder::LittleEndian>(m).unwrap());
        v
    }

    #[test]
    fn a_valid_sample_decodes_and_every_truncation_is_named() {
        let m = GroundCommand {
            seq: 7,
            code: 3,
            heading_change_rad: 0.01,
            ..Default::default()
        };
        let bytes = cdr_le(&m);
        assert_eq!(decode::<GroundCommand>(&bytes), Received::Message(m));
        for len in 0..bytes.len() {
            let want = if len < ENCAPSULATION_HEADER_LEN {
                RejectCause::CdrEncapsulation
            } else {
                RejectCause::CdrTruncated
            };
            assert_eq!(
                decode::<GroundCommand>(&bytes[..len]),
                Received::Rejected(want),
                "{len} bytes"
            );
        }
    }

    #[test]
    fn a_flag_byte_of_two_decodes_and_is_refused_as_a_flag() {
        let m = ActuatorCommand {
            cutoff: Flag::TRUE,
            ..Default::default()
        };
        let mut bytes = cdr_le(&m);
        let at = ENCAPSULATION_HEADER_LEN + 80 + 5;
        assert_eq!(bytes[at], 1, "cutoff's byte");
        bytes[at] = 2;
        assert_eq!(
            decode::<ActuatorCommand>(&bytes),
            Received::Rejected(RejectCause::InvalidFlag)
        );
    }

    #[test]
    fn big_endian_decodes_and_other_encapsulations_are_refused() {
        let f = SensorFrame {
            seq: 42,
            stage: 1,
            ..Default::default()
        };
        let mut be = vec![0x00, 0x00, 0x00, 0x00];
        be.extend(cdr_encoding::to_vec::<SensorFrame, byteorder::BigEndian>(&f).unwrap());
        assert_eq!(decode::<SensorFrame>(&be), Received::Message(f));
        let mut bytes = cdr_le(&f);
        for id in [[0x00, 0x04], [0x00, 0x07], [0x7f, 0xff], [0x00, 0x02]] {
            bytes[..2].copy_from_slice(&id);
            assert_eq!(
                decode::<SensorFrame>(&bytes),
                Received::Rejected(RejectCause::CdrEncapsulation),
                "{id:?}"
            );
        }
    }

    #[test]
    fn an_error_other_than_end_of_input_is_malformed() {
        assert_eq!(
            cause_of(&"unexpected end of input"),
            RejectCause::CdrTruncated
        );
        assert_eq!(
            cause_of(&"unexpected end of input, and more"),
            RejectCause::CdrMalformed
        );
        assert_eq!(cause_of(&"UTF-8 error"), RejectCause::CdrMalformed);
        assert_eq!(cause_of(&""), RejectCause::CdrMalformed);
    }
}
