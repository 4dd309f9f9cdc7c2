//! Publishers and subscribers of the ROS 2 transport.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use ros2_client::dds::{Node, Publisher as RosPublisher, Subscription};
use ros2_client::{ReadError, WriteError};

use super::decode::Decoded;
use super::matching::{Matches, NodeRef};
use crate::{BusError, BusMessage, Publisher, Received, RejectCause, Subscriber};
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

/// How long a sample from a writer no node has declared yet waits for its identity (the
/// writer's `ros_discovery_info` usually arrives within milliseconds of the match) before it is
/// counted as foreign and dropped.
pub const IDENTIFY_TIMEOUT: Duration = Duration::from_secs(2);

/// Samples held while their writer's node is not known yet (preallocated: no allocation in
/// `try_recv` unless more than this many arrive from unidentified writers).
const PENDING_CAPACITY: usize = 64;

/// Receives one message type from one ROS 2 topic; never blocks.
///
/// A bus subscriber (from [`crate::BusNode::subscriber`]) accepts samples only from writers of
/// the node that owns the topic ([`super::topic_source`]: `/zulu/plant` for sensor frames),
/// known from `ros_discovery_info`: anything another node publishes on the topic (a ground
/// tool, `ros2 topic pub`) is dropped and counted in [`Ros2Subscriber::foreign`], so it cannot
/// reach the FSW or the plant. This is by node name, not authentication: a node that claims
/// the name `/zulu/plant` is believed (DDS Security / SROS2 is the tool against that).
/// Subscribers from [`super::Ros2Node::ros_subscriber`] take samples from anyone.
///
/// Decoding never fails the reader (the subscription is typed [`Decoded<M>`]): a sample
/// whose CDR is not an `M`, or whose flags are not 0/1, is handed over as
/// [`Received::Rejected`] after the owner check, like any sample of its writer. Only a
/// sample RustDDS refuses before decoding (an encapsulation other than CDR) comes without a
/// writer; it is handed over as [`RejectCause::CdrEncapsulation`] without an owner check.
pub struct Ros2Subscriber<M: DeserializeOwned + WireCheck + 'static> {
    topic: &'static str,
    inner: Subscription<Decoded<M>>,
    /// Keeps the node (its graph entry) alive while the endpoint is.
    _node: Arc<Mutex<Node>>,
    matches: Arc<Matches>,
    source: Option<NodeRef>,
    /// Samples in arrival order not yet delivered (their writer may not be identified yet).
    pending: VecDeque<(Gid, Decoded<M>, Instant)>,
    /// Samples RustDDS refused before decoding, not handed over yet (they have no writer).
    unattributed: u64,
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
            pending: VecDeque::with_capacity(PENDING_CAPACITY),
            unattributed: 0,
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

    /// The oldest sample not yet taken (from the topic's owner, for a bus subscriber): a
    /// message, or a refused sample and its cause; `None` right now.
    pub fn take(&mut self) -> Result<Option<Received<M>>, BusError> {
        let Some(source) = self.source else {
            return match self.inner.take() {
                Ok(sample) => Ok(sample.map(|(decoded, _info)| decoded.received())),
                Err(e) => self
                    .read_error(e)
                    .map(|cause| Some(Received::Rejected(cause))),
            };
        };
        loop {
            match self.inner.take() {
                Ok(Some((decoded, info))) => {
                    self.pending
                        .push_back((info.publisher_gid(), decoded, Instant::now()))
                }
                Ok(None) => break,
                // RustDDS advanced past the refused sample: the next take goes on.
                Err(e) => {
                    self.read_error(e)?;
                    self.unattributed += 1;
                }
            }
        }
        if self.unattributed > 0 {
            self.unattributed -= 1;
            return Ok(Some(Received::Rejected(RejectCause::CdrEncapsulation)));
        }
        // The oldest sample from the owner goes out; samples of another node are dropped;
        // samples of a writer nobody has declared yet wait (without holding up the owner's:
        // order matters within one writer, and all samples of one writer share its state).
        let mut i = 0;
        while let Some((writer, _, arrived)) = self.pending.get(i) {
            match self.matches.writer_is_from(*writer, source) {
                Some(true) => {
                    return Ok(self
                        .pending
                        .remove(i)
                        .map(|(_, decoded, _)| decoded.received()))
                }
                None if arrived.elapsed() < IDENTIFY_TIMEOUT => i += 1,
                Some(false) | None => {
                    self.pending.remove(i);
                    self.foreign += 1;
                }
            }
        }
        Ok(None)
    }

    /// Samples dropped because another node than the topic's owner published them (or their
    /// writer stayed unidentified for [`IDENTIFY_TIMEOUT`]).
    pub fn foreign(&self) -> u64 {
        self.foreign
    }

    /// The ROS topic name (relative to `/zulu` unless it starts with `/`).
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// Remote publishers matched right now (same topic and type, compatible QoS); for a bus
    /// subscriber only those of the topic's owner, so a start-up handshake on this count
    /// waits until the owner is identified and its samples will be accepted.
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
}
