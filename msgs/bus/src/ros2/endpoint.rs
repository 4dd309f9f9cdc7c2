//! Publishers and subscribers of the ROS 2 transport.

use std::sync::{Arc, Mutex, MutexGuard};

use ros2_client::dds::{Node, Publisher as RosPublisher, Subscription};
use ros2_client::{ReadError, WriteError};

use super::decode::Decoded;
use super::matching::{Matches, NodeRef};
use crate::{
    pin_rule, BusError, BusMessage, PeerPin, Publisher, Received, RejectCause, Subscriber,
};
use ros2_client::gid::Gid;
use serde::{de::DeserializeOwned, Serialize};
use zulu_msgs::WireCheck;

/// Locks a mutex of the ROS 2 transport (the shared ros2-client node, the match tables); a
/// panic elsewhere cannot leave it unusable here (they only hold discovery bookkeeping).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Sends one message type on one ROS 2 topic (reliable, volatile, keep-last 10).
///
/// [`Ros2Publisher::send`] serialises to CDR and hands the sample to RustDDS without waiting
/// for the network. If the reliable window is full (RustDDS 0.15: 8192 samples unacknowledged
/// by a slow or dead reader), it waits at most [`super::Ros2Config::publish_max_block`] (zero
/// by default), then drops the sample, counts it in [`Ros2Publisher::dropped`] and returns
/// `BusError::Send`. That wait is still a syscall-and-lock path: the real-time loop must not
/// call it directly but hand messages to a non-real-time thread.
pub struct Ros2Publisher<M: Serialize + 'static> {
    topic: &'static str,
    inner: RosPublisher<M>,
    /// Keeps the node (its graph entry) alive while the endpoint is.
    _node: Arc<Mutex<Node>>,
    matches: Arc<Matches>,
    dropped: u64,
}

impl<M: Serialize + 'static> Ros2Publisher<M> {
    pub(crate) fn new(
        topic: &'static str,
        inner: RosPublisher<M>,
        node: Arc<Mutex<Node>>,
        matches: Arc<Matches>,
    ) -> Self {
        Self {
            topic,
            inner,
            _node: node,
            matches,
            dropped: 0,
        }
    }

    /// Publishes `msg` (see the type's docs for what happens when the window is full).
    pub fn send(&mut self, msg: M) -> Result<(), BusError> {
        match self.inner.publish(msg) {
            Ok(()) => Ok(()),
            Err(e) => {
                self.dropped += 1;
                let reason = match e {
                    WriteError::WouldBlock { .. } => {
                        "reliable send window full (samples unacknowledged by a reader): sample dropped"
                            .to_string()
                    }
                    other => other.to_string(),
                };
                Err(BusError::Send {
                    topic: self.topic,
                    reason,
                })
            }
        }
    }

    /// Samples this publisher could not send (window full, or a DDS error).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The ROS topic name (relative to `/zulu` unless it starts with `/`).
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// Remote subscriptions matched right now (same topic and type, compatible QoS).
    pub fn matched_subscribers(&self) -> usize {
        self.matches.readers_of(self.inner.guid())
    }
}

impl<M: BusMessage> Publisher<M> for Ros2Publisher<M> {
    fn publish(&mut self, msg: &M) -> Result<(), BusError> {
        self.send(*msg)
    }

    fn subscriber_count(&self) -> usize {
        self.matched_subscribers()
    }
}

/// Most samples one `take` drops as foreign before it returns `None`: a writer flooding the
/// topic can delay the peer's samples by that much per call, never make the call spin
/// without end (the caller polls again).
const FOREIGN_PER_TAKE_MAX: usize = 64;

/// Receives one message type from one ROS 2 topic; never blocks.
///
/// A bus subscriber (from [`crate::BusNode::subscriber`]) takes samples only from its pinned
/// peer, one DDS writer, by its GUID (the writer GUID RustDDS reports with each sample); see
/// "Peers" in the crate docs. The candidates for the pin are the matched writers that
/// `ros_discovery_info` places under the topic's owner node ([`super::topic_source`]:
/// `/zulu/plant` for sensor frames): the node name only narrows who may be pinned (so a
/// ground tool publishing on the topic from the start does not make the pin ambiguous); once
/// a writer is pinned, another writer is foreign whatever node name it claims. Everything not
/// from the pinned writer (a ground tool, `ros2 topic pub`, a node calling itself
/// `/zulu/plant`) is dropped and counted in [`Ros2Subscriber::foreign`]. Without DDS
/// Security a writer GUID is not authenticated either: `docs/security.md`.
/// Subscribers from [`super::Ros2Node::ros_subscriber`] and the ground-command topic's take
/// samples from anyone.
///
/// Decoding never fails the reader (the subscription is typed [`Decoded<M>`]): a sample of
/// the peer whose CDR is not an `M`, or whose flags are not 0/1, is handed over as
/// [`Received::Rejected`]. Only a sample RustDDS refuses before decoding (an encapsulation
/// other than CDR) comes without a writer; it is handed over as
/// [`RejectCause::CdrEncapsulation`] without a peer check (nothing of it is used).
pub struct Ros2Subscriber<M: DeserializeOwned + WireCheck + 'static> {
    topic: &'static str,
    inner: Subscription<Decoded<M>>,
    /// Keeps the node (its graph entry) alive while the endpoint is.
    _node: Arc<Mutex<Node>>,
    matches: Arc<Matches>,
    /// The node whose writers may be pinned; `None`: an open subscriber.
    source: Option<NodeRef>,
    pinned: Option<Gid>,
    foreign: u64,
}

impl<M: DeserializeOwned + WireCheck + 'static> Ros2Subscriber<M> {
    pub(crate) fn new(
        topic: &'static str,
        inner: Subscription<Decoded<M>>,
        node: Arc<Mutex<Node>>,
        matches: Arc<Matches>,
        source: Option<NodeRef>,
    ) -> Self {
        Self {
            topic,
            inner,
            _node: node,
            matches,
            source,
            pinned: None,
            foreign: 0,
        }
    }

    /// A read error of the subscription: RustDDS's refusal of one sample before decoding
    /// (`Deserialization`: `Decoded` itself never fails, so it is the encapsulation) is that
    /// sample's rejection; anything else is a failure of the transport.
    fn read_error(&self, e: ReadError) -> Result<RejectCause, BusError> {
        match e {
            ReadError::Deserialization { .. } => Ok(RejectCause::CdrEncapsulation),
            other => Err(BusError::Receive {
                topic: self.topic,
                reason: other.to_string(),
            }),
        }
    }

    /// The oldest sample not yet taken (from the pinned writer, for a bus subscriber): a
    /// message, or a refused sample and its cause; `None` right now.
    pub fn take(&mut self) -> Result<Option<Received<M>>, BusError> {
        for _ in 0..=FOREIGN_PER_TAKE_MAX {
            let (decoded, info) = match self.inner.take() {
                Ok(Some(sample)) => sample,
                Ok(None) => return Ok(None),
                // RustDDS advanced past the refused sample: the next take goes on.
                Err(e) => return self.read_error(e).map(|c| Some(Received::Rejected(c))),
            };
            if self.source.is_none() || Some(info.publisher_gid()) == self.pinned {
                return Ok(Some(decoded.received()));
            }
            self.foreign += 1;
        }
        Ok(None)
    }

    /// Applies the pinning rule (see "Peers" in the crate docs): the pinned writer is gone
    /// once DDS discovery no longer matches it (lost writer or participant: a participant
    /// killed without saying goodbye goes only when its lease expires).
    pub fn pin_peer(&mut self) -> PeerPin {
        let Some(source) = self.source else {
            return PeerPin::Open;
        };
        let facts = self
            .matches
            .pin_facts(self.inner.guid(), self.pinned, source);
        let (pinned, state) = pin_rule(
            self.pinned,
            !facts.pinned_matched,
            facts.candidates,
            facts.first_candidate,
        );
        self.pinned = pinned;
        state
    }

    /// The pinned writer, if any.
    pub fn pinned_writer(&self) -> Option<Gid> {
        self.pinned
    }

    /// Samples dropped because a writer other than the pinned one sent them (or none was
    /// pinned yet).
    pub fn foreign(&self) -> u64 {
        self.foreign
    }

    /// The ROS topic name (relative to `/zulu` unless it starts with `/`).
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// Remote publishers matched right now (same topic and type, compatible QoS); for a bus
    /// subscriber only those of the topic's owner node (the candidates for the pin).
    pub fn matched_publishers(&self) -> usize {
        match self.source {
            Some(source) => self.matches.writers_of_from(self.inner.guid(), source),
            None => self.matches.writers_of(self.inner.guid()),
        }
    }
}

impl<M: BusMessage> Subscriber<M> for Ros2Subscriber<M> {
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError> {
        self.take()
    }

    fn publisher_count(&self) -> usize {
        self.matched_publishers()
    }

    fn pin_peer(&mut self) -> PeerPin {
        Ros2Subscriber::pin_peer(self)
    }

    fn foreign(&self) -> u64 {
        Ros2Subscriber::foreign(self)
    }
}
