//! The Zulu avionics bus: transports for the `zulu_msgs` messages.
//!
//! One contract, two transports:
//! * `iox2`: iceoryx2 shared memory, zero-copy, the embedded default (no daemon);
//! * `ros2`: ROS 2 over DDS with `ros2-client`, the path a HIL rig uses between two computers.
//!
//! A process opens a [`BusNode`] for its run, then a [`Publisher`] or [`Subscriber`] per
//! [`Topic`]. Both sides of a transport are non-blocking: the real-time loop never waits on the
//! bus; waiting strategies (busy-poll, event wait) belong to the caller.
//!
//! # Peers: who a subscriber obeys
//! A bus subscriber ([`BusNode::subscriber`]) takes samples from one publisher only, its
//! *pinned peer*, identified by what the transport itself assigns to the publisher (iceoryx2:
//! the publisher port id of the connection a sample came through; ROS 2: the DDS writer GUID),
//! never by a name a publisher gives itself. Until a peer is pinned it delivers nothing.
//! Everything from another publisher is dropped and counted ([`Subscriber::foreign`]).
//! The rule ([`Subscriber::pin_peer`], [`PeerPin`]):
//! * **pin**: a subscriber with no peer pins the one candidate publisher connected to its
//!   topic (iceoryx2: every publisher of the service; ROS 2: the matched writers that
//!   `ros_discovery_info` places under the topic's owner node). With none it waits; with two
//!   or more it cannot tell which is the peer and pins none (a flight then does not start:
//!   it fails at its connect timeout, saying so, rather than obey a guess);
//! * **keep**: while the pinned publisher is there, nothing re-pins, whatever else connects;
//! * **re-pin**: only once the pinned publisher is gone (iceoryx2: no longer registered with
//!   the service, or its node is dead by iceoryx2's node monitor, i.e. its process died;
//!   ROS 2: DDS discovery lost the writer), and only when the owning loop calls
//!   [`Subscriber::pin_peer`] again: the processes do so at their start-up handshake and, for
//!   a restarted peer, while their watchdog says the peer is lost. Then the pin rule applies.
//!
//! What this does and does not protect against: `docs/security.md`.
//! The ground-command topic is foreign by design ([`Topic::is_peer_pinned`]): its subscriber
//! is [`PeerPin::Open`] and the FSW validates every command (sequence window, age, values).

mod inbound;
pub mod iox2;
pub mod mem;
mod message;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod run_lock;
mod topic;

pub use inbound::{accept, BusRejects, Received, RejectCause};
pub use message::BusMessage;
pub use topic::Topic;

/// Why a bus operation failed. Every variant says what it was doing.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error("bus: cannot open {transport} node '{node}': {reason}")]
    Open {
        transport: &'static str,
        node: String,
        reason: String,
    },
    #[error("bus: cannot create {kind} on topic {topic}: {reason}")]
    Endpoint {
        kind: &'static str,
        topic: &'static str,
        reason: String,
    },
    #[error("bus: send on {topic} failed: {reason}")]
    Send { topic: &'static str, reason: String },
    #[error("bus: receive on {topic} failed: {reason}")]
    Receive { topic: &'static str, reason: String },
}

/// Sends one message type on one topic.
pub trait Publisher<M: BusMessage> {
    /// Sends a copy of `msg`. Never blocks the caller for longer than a bounded copy: a
    /// transport that would block (a full reliable DDS window) reports `BusError::Send`.
    fn publish(&mut self, msg: &M) -> Result<(), BusError>;
    /// Subscribers currently connected (for start-up handshakes: a sample sent before the
    /// subscriber connects is lost).
    fn subscriber_count(&self) -> usize;
}

/// Whom a subscriber takes samples from (see "Peers" in the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerPin {
    /// Any publisher's samples: a topic whose publisher is foreign by design (the ground
    /// station's), or a monitoring subscriber. There is nothing to pin.
    Open,
    /// Only the pinned publisher's samples; `new`: this call pinned it (first pin or re-pin).
    Pinned { new: bool },
    /// No publisher pinned: every sample is dropped as foreign. `candidates`: publishers that
    /// could be pinned right now (0: none there yet, or the pinned one is gone and none has
    /// taken its place; 2 or more: it cannot tell which one is the peer).
    Unpinned { candidates: usize },
}

impl PeerPin {
    /// Whether samples are taken: pinned, or open.
    pub fn is_ready(self) -> bool {
        !matches!(self, PeerPin::Unpinned { .. })
    }
}

/// Why a start-up handshake pinned no peer, for its connect-timeout error: empty unless some
/// topic had two or more candidate publishers (none pinned: which one is the peer cannot be
/// told), else `"; <topic> had <n> publishers, ..."` per such topic.
pub fn unpinned_why(pins: &[(Topic, PeerPin)]) -> String {
    let mut why = String::new();
    for (topic, pin) in pins {
        if let PeerPin::Unpinned { candidates } = pin {
            if *candidates > 1 {
                why.push_str(&format!(
                    "; {} had {candidates} publishers, so none was pinned (which is the peer cannot be told)",
                    topic.name()
                ));
            }
        }
    }
    why
}

/// The pinning rule, transport-neutral (see "Peers" in the crate docs): from the pinned
/// publisher (if any), whether it is gone, and the candidates (publishers other than the
/// pinned one: how many, and the first), the publisher pinned after the call and its state.
/// Pure; the transports gather the facts.
pub(crate) fn pin_rule<Id: Copy>(
    pinned: Option<Id>,
    pinned_gone: bool,
    candidates: usize,
    first_candidate: Option<Id>,
) -> (Option<Id>, PeerPin) {
    match (pinned, pinned_gone) {
        (Some(p), false) => (Some(p), PeerPin::Pinned { new: false }),
        _ => match (candidates, first_candidate) {
            (1, Some(c)) => (Some(c), PeerPin::Pinned { new: true }),
            _ => (None, PeerPin::Unpinned { candidates }),
        },
    }
}

/// Receives one message type on one topic.
pub trait Subscriber<M: BusMessage> {
    /// The oldest sample not yet taken from the pinned peer (from anyone, for an open
    /// subscriber), or `None` right now. Never blocks. Samples of other publishers, and every
    /// sample while no peer is pinned, are dropped and counted ([`Subscriber::foreign`]) before
    /// their bytes are looked at.
    ///
    /// A sample of the peer whose bytes are not a message of type `M` (a flag byte other than
    /// 0/1, a non-zero padding byte, CDR that does not decode) is consumed and handed over as
    /// [`Received::Rejected`] with its cause: the caller counts it ([`BusRejects`]) and goes
    /// on. `Err` is only a failure of the transport itself, not tied to a sample (the next
    /// call may succeed): also to be counted, never a reason to stop.
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError>;
    /// Publishers currently connected (for a ROS 2 bus subscriber: those of the topic's
    /// owner node).
    fn publisher_count(&self) -> usize;
    /// Applies the pinning rule now (see "Peers" in the crate docs) and says what it left:
    /// call it at the start-up handshake until it is [`PeerPin::Pinned`], and while the peer
    /// is lost, so a restarted peer is pinned once its predecessor is gone. Not for the
    /// real-time fast path: it reads the transport's registry (iceoryx2: the service's
    /// publisher list and, while the pinned publisher may be dead, the node monitor's files).
    fn pin_peer(&mut self) -> PeerPin;
    /// Samples dropped because a publisher other than the pinned peer sent them, or because
    /// no peer was pinned yet ("foreign publisher").
    fn foreign(&self) -> u64;
}

/// A process's membership of the bus for one run: isolates the run (its own iceoryx2
/// prefix, its own DDS domain) and creates its endpoints.
pub trait BusNode {
    type Pub<M: BusMessage>: Publisher<M>;
    type Sub<M: BusMessage>: Subscriber<M>;
    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Pub<M>, BusError>;
    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Sub<M>, BusError>;
}

#[cfg(test)]
mod tests {
    use super::{pin_rule, PeerPin};

    #[test]
    fn the_first_pin_needs_exactly_one_candidate() {
        assert_eq!(
            pin_rule::<u32>(None, false, 0, None),
            (None, PeerPin::Unpinned { candidates: 0 })
        );
        assert_eq!(
            pin_rule(None, false, 1, Some(7)),
            (Some(7), PeerPin::Pinned { new: true })
        );
        assert_eq!(
            pin_rule(None, false, 2, Some(7)),
            (None, PeerPin::Unpinned { candidates: 2 }),
            "two publishers: no guess"
        );
    }

    #[test]
    fn a_pinned_peer_that_is_there_is_kept_whatever_else_connects() {
        for candidates in 0..4 {
            assert_eq!(
                pin_rule(Some(3), false, candidates, Some(9)),
                (Some(3), PeerPin::Pinned { new: false })
            );
        }
    }

    #[test]
    fn a_gone_peer_is_replaced_by_the_one_candidate_only() {
        assert_eq!(
            pin_rule(Some(3), true, 1, Some(9)),
            (Some(9), PeerPin::Pinned { new: true })
        );
        assert_eq!(
            pin_rule(Some(3), true, 0, None),
            (None, PeerPin::Unpinned { candidates: 0 }),
            "gone and nobody there: nothing is taken"
        );
        assert_eq!(
            pin_rule(Some(3), true, 2, Some(9)),
            (None, PeerPin::Unpinned { candidates: 2 })
        );
    }
}
