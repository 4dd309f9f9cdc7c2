//! A writer of arbitrary sample bytes on a Zulu ROS 2 topic, from a bare DDS participant
//! (no ROS node, so no owner identity): the fault injector of the tests that check the
//! subscribers refuse malformed samples (a truncated payload, a flag byte of 2, an
//! encapsulation other than CDR) and count them instead of failing. Not used in flight.

use std::cell::Cell;
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::{
    self, bytes::Bytes, no_key, policy, DataWriterStatus, DomainParticipant, QosPolicyBuilder,
    RepresentationIdentifier, StatusEvented, TopicKind,
};
use ros2_client::MessageTypeName;

use super::node::topic_path;
use super::qos::HISTORY_DEPTH;
use crate::BusError;

/// A sample's payload: the bytes after the 4-byte encapsulation header, exactly as given.
#[derive(Debug, Clone)]
pub struct RawPayload(pub Vec<u8>);

/// RustDDS's serializer adapter for [`RawPayload`]: the bytes as they are, under the
/// encapsulation `ID` (two bytes, big-endian as on the wire).
pub struct RawAdapter<const ID: u16>;

impl<const ID: u16> no_key::SerializerAdapter<RawPayload> for RawAdapter<ID> {
    type Error = std::io::Error;

    fn output_encoding() -> RepresentationIdentifier {
        // Two bytes cannot fail to read.
        RepresentationIdentifier::from_bytes(&ID.to_be_bytes())
            .unwrap_or(RepresentationIdentifier::CDR_LE)
    }

    fn to_bytes(value: &RawPayload) -> Result<Bytes, std::io::Error> {
        Ok(Bytes::from(value.0.clone()))
    }
}

/// The writer: one participant and one data writer on one topic.
pub struct RawWriter<const ID: u16> {
    // Field order is drop order: the writer before its participant.
    writer: no_key::DataWriter<RawPayload, RawAdapter<ID>>,
    _participant: DomainParticipant,
    /// Readers matched, as of the last publication-matched status read.
    matched: Cell<usize>,
}

/// A raw writer whose samples are plain little-endian CDR (representation identifier 1).
pub type RawCdrWriter = RawWriter<0x0001>;
/// A raw writer whose samples claim the XML encapsulation (4), which no Zulu subscriber
/// decodes.
pub type RawXmlWriter = RawWriter<0x0004>;

impl<const ID: u16> RawWriter<ID> {
    /// Joins DDS domain `domain_id` and offers `topic` (a Zulu topic name, relative under
    /// `/zulu` as [`topic_path`]) typed `ros_type` (`zulu_msgs/msg/GroundCommand`), with the
    /// bus QoS (reliable, volatile, keep-last [`HISTORY_DEPTH`]).
    pub fn open(domain_id: u16, topic: &str, ros_type: &str) -> Result<Self, BusError> {
        let err = |reason: String| BusError::Endpoint {
            kind: "raw writer",
            topic: "(raw)",
            reason,
        };
        let participant = DomainParticipant::new(domain_id).map_err(|e| err(e.to_string()))?;
        let qos = QosPolicyBuilder::new()
            .reliability(policy::Reliability::Reliable {
                max_blocking_time: rustdds::Duration::from_millis(100),
            })
            .durability(policy::Durability::Volatile)
            .history(policy::History::KeepLast {
                depth: HISTORY_DEPTH as i32,
            })
            .build();
        let (package, name) = ros_type
            .split_once("/msg/")
            .ok_or_else(|| err(format!("'{ros_type}' is not package/msg/Type")))?;
        let dds_type = MessageTypeName::new(package, name).dds_msg_type();
        let dds_topic = format!("rt{}", topic_path(topic));
        let topic = participant
            .create_topic(dds_topic, dds_type, &qos, TopicKind::NoKey)
            .map_err(|e| err(e.to_string()))?;
        let publisher = participant
            .create_publisher(&qos)
            .map_err(|e| err(e.to_string()))?;
        let writer = publisher
            .create_datawriter_no_key::<RawPayload, RawAdapter<ID>>(&topic, None)
            .map_err(|e| err(e.to_string()))?;
        Ok(Self {
            writer,
            _participant: participant,
            matched: Cell::new(0),
        })
    }

    /// Readers matched right now (from the writer's publication-matched statuses).
    pub fn matched(&self) -> usize {
        while let Some(status) = self.writer.try_recv_status() {
            if let DataWriterStatus::PublicationMatched { current, .. } = status {
                self.matched.set(current.count().max(0) as usize);
            }
        }
        self.matched.get()
    }

    /// Sends one sample whose payload is `payload`.
    pub fn write(&self, payload: &[u8]) -> Result<(), BusError> {
        self.writer
            .write(RawPayload(payload.to_vec()), None)
            .map_err(|e| BusError::Send {
                topic: "(raw)",
                reason: e.to_string(),
            })
    }

    /// Waits up to `timeout` for every matched reader to acknowledge what was written;
    /// whether they all did.
    pub fn acknowledged(&self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            let left = end.saturating_duration_since(Instant::now());
            let step = left.min(Duration::from_millis(100));
            if let Ok(true) = self.writer.wait_for_acknowledgments(step) {
                return true;
            }
        }
        false
    }
}
