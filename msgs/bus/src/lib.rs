//! The Zulu avionics bus: transports for the `zulu_msgs` messages.
//!
//! One contract, two transports:
//! * `iox2`: iceoryx2 shared memory, zero-copy, the embedded default (no daemon);
//! * `ros2`: ROS 2 over DDS with `ros2-client`, the path a HIL rig uses between two computers.
//!
//! A process opens a [`BusNode`] for its run, then a [`Publisher`] or [`Subscriber`] per
//! [`Topic`]. Both sides of a transport are non-blocking: the real-time loop never waits on the
//! bus; waiting strategies (busy-poll, event wait) belong to the caller.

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

/// Receives one message type on one topic.
pub trait Subscriber<M: BusMessage> {
    /// The oldest sample not yet taken, or `None` right now. Never blocks.
    ///
    /// A sample whose bytes are not a message of type `M` (a flag byte other than 0/1, a
    /// non-zero padding byte, CDR that does not decode) is consumed and handed over as
    /// [`Received::Rejected`] with its cause: the caller counts it ([`BusRejects`]) and goes
    /// on. `Err` is only a failure of the transport itself, not tied to a sample (the next
    /// call may succeed): also to be counted, never a reason to stop.
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError>;
    /// Publishers currently connected.
    fn publisher_count(&self) -> usize;
}

/// A process's membership of the bus for one run: isolates the run (its own iceoryx2
/// prefix, its own DDS domain) and creates its endpoints.
pub trait BusNode {
    type Pub<M: BusMessage>: Publisher<M>;
    type Sub<M: BusMessage>: Subscriber<M>;
    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Pub<M>, BusError>;
    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Sub<M>, BusError>;
}
