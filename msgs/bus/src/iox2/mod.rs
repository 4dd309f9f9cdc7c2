//! The iceoryx2 transport: shared memory, zero-copy, no daemon; the embedded default.
//!
//! Every run has its own file-name prefix ([`RunPrefix`]): two runs (two tests, two flights)
//! on one machine never see each other's services, and [`RunPrefix::remove_files`] deletes
//! what a run left in `/dev/shm` and under the iceoryx2 root directory.
//!
//! Service sizing (why these numbers, see `docs/platform.md`):
//! * the subscriber buffer holds [`SUBSCRIBER_BUFFER`] samples and overflow drops the
//!   *oldest*: in lockstep at most one sample per topic is ever in flight (the plant waits for
//!   the command before it sends the next frame), so a frame is never lost there; in real time
//!   the readers take the newest and count what they skipped;
//! * no history: a late joiner must not act on an old frame;
//! * [`MAX_PUBLISHERS`] per service (iceoryx2's default is 2): a restarted peer connects while
//!   the dead one's port is not yet reclaimed, and a test may add a forging publisher (whose
//!   samples the pinned subscribers drop and count: "Peers" in the crate docs).
//!
//! Start-up: iceoryx2 keeps its node and service descriptions under [`ROOT_DIR`] (tmpfs, not
//! its default `/tmp/iceoryx2/`), and the peers' simultaneous opening of the same services
//! never waits on iceoryx2's 25 ms retry tick (`service_open`): both measured in a flight's
//! start-up, 20-200 ms before, 0.1-0.3 ms per endpoint after.
//!
//! A sample sent before the subscriber connects is lost; use
//! [`crate::Publisher::subscriber_count`] as a start-up handshake.

mod cleanup;
mod endpoint;
mod service_open;

pub use cleanup::{PrefixError, RunPrefix, ROOT_DIR};
use endpoint::PubSubFactory;
pub use endpoint::{Iox2Publisher, Iox2Subscriber};

use iceoryx2::prelude::*;

use crate::{BusError, BusMessage, BusNode, Topic};

/// Samples a subscriber buffers per topic.
pub const SUBSCRIBER_BUFFER: usize = 16;
/// Publishers allowed per service.
pub const MAX_PUBLISHERS: usize = 4;
/// Subscribers allowed per service (the peer, monitors, tests).
pub const MAX_SUBSCRIBERS: usize = 8;
/// Nodes allowed per service.
pub const MAX_NODES: usize = 16;

const TRANSPORT: &str = "iceoryx2";

/// One process's iceoryx2 node for one run.
pub struct Iox2Node {
    node: Node<ipc::Service>,
    prefix: RunPrefix,
    name: String,
}

impl Iox2Node {
    /// Opens node `name` on the run's bus. Signal handling is left to the process (iceoryx2's
    /// own handler is disabled), so SIGINT/SIGTERM behave as the process decides.
    pub fn open(prefix: &RunPrefix, name: &str) -> Result<Self, BusError> {
        let open_err = |reason: String| BusError::Open {
            transport: TRANSPORT,
            node: name.to_string(),
            reason,
        };
        set_log_level(LogLevel::Error);
        let config = prefix
            .iceoryx2_config()
            .map_err(|e| open_err(e.to_string()))?;
        let node_name = NodeName::new(name).map_err(|e| open_err(format!("node name: {e:?}")))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| open_err(format!("{e:?}")))?;
        Ok(Self {
            node,
            prefix: prefix.clone(),
            name: name.to_string(),
        })
    }

    /// The run this node belongs to.
    pub fn prefix(&self) -> &RunPrefix {
        &self.prefix
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Reclaims the ports of processes that died (`kill -9`): until some live process does
    /// this, their publishers and subscribers still count as connected. Cheap enough to call
    /// from a non-real-time context once per peer timeout.
    pub fn cleanup_dead_nodes(&self) -> usize {
        let state = self.node.try_cleanup_dead_nodes();
        state.cleanups as usize
    }

    /// A subscriber that takes every publisher's samples: for monitors and tests that watch
    /// a topic, never for a loop that acts on what it receives (that is
    /// [`BusNode::subscriber`], which takes only its pinned peer's).
    pub fn open_subscriber<M: BusMessage>(
        &mut self,
        topic: Topic,
    ) -> Result<Iox2Subscriber<M>, BusError> {
        let service = self.service::<M>(topic, "subscriber")?;
        Iox2Subscriber::new(service, topic, None)
    }

    fn service<M: BusMessage>(
        &self,
        topic: Topic,
        kind: &'static str,
    ) -> Result<PubSubFactory<M>, BusError> {
        let err = |reason: String| BusError::Endpoint {
            kind,
            topic: topic.name(),
            reason,
        };
        let name = ServiceName::new(&format!("zulu/{}", topic.name()))
            .map_err(|e| err(format!("service name: {e:?}")))?;
        let builder = || {
            self.node
                .service_builder(&name)
                .publish_subscribe::<M>()
                .subscriber_max_buffer_size(SUBSCRIBER_BUFFER)
                .history_size(0)
                .enable_safe_overflow(true)
                .max_publishers(MAX_PUBLISHERS)
                .max_subscribers(MAX_SUBSCRIBERS)
                .max_nodes(MAX_NODES)
        };
        service_open::open_or_create(
            &name,
            self.node.config(),
            || builder().open(),
            || builder().create(),
            || builder().open_or_create(),
        )
        .map_err(|e| err(format!("{e:?}")))
    }
}

impl BusNode for Iox2Node {
    type Pub<M: BusMessage> = Iox2Publisher<M>;
    type Sub<M: BusMessage> = Iox2Subscriber<M>;

    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Pub<M>, BusError> {
        let service = self.service::<M>(topic, "publisher")?;
        Iox2Publisher::new(service, topic)
    }

    /// A subscriber that takes only its pinned peer's samples ([`Topic::is_peer_pinned`];
    /// the ground-command topic's is open): see "Peers" in the crate docs.
    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Sub<M>, BusError> {
        let service = self.service::<M>(topic, "subscriber")?;
        let config = topic.is_peer_pinned().then(|| self.node.config().clone());
        Iox2Subscriber::new(service, topic, config)
    }
}
