//! iceoryx2 publisher and subscriber of one topic.

use iceoryx2::config::Config;
use iceoryx2::identifiers::{UniqueNodeId, UniquePublisherId};
use iceoryx2::port::publisher::Publisher as IoxPublisher;
use iceoryx2::port::subscriber::Subscriber as IoxSubscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubPortFactory;

/// The iceoryx2 publish-subscribe service of one message type.
pub(super) type PubSubFactory<M> = PubSubPortFactory<ipc::Service, M, ()>;

use super::{MAX_PUBLISHERS, SUBSCRIBER_BUFFER};
use crate::{
    accept, pin_rule, BusError, BusMessage, PeerPin, Publisher, Received, Subscriber, Topic,
};

/// Sends `M` on one topic; the message is copied once into shared memory.
pub struct Iox2Publisher<M: BusMessage> {
    service: PubSubFactory<M>,
    port: IoxPublisher<ipc::Service, M, ()>,
    topic: Topic,
}

impl<M: BusMessage> Iox2Publisher<M> {
    pub(super) fn new(service: PubSubFactory<M>, topic: Topic) -> Result<Self, BusError> {
        let port = service
            .publisher_builder()
            // Overflow drops the oldest sample in the subscriber's buffer; never block.
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(|e| BusError::Endpoint {
                kind: "publisher",
                topic: topic.name(),
                reason: format!("{e:?}"),
            })?;
        Ok(Self {
            service,
            port,
            topic,
        })
    }
}

impl<M: BusMessage> Publisher<M> for Iox2Publisher<M> {
    fn publish(&mut self, msg: &M) -> Result<(), BusError> {
        self.port
            .send_copy(*msg)
            .map(|_delivered| ())
            .map_err(|e| BusError::Send {
                topic: self.topic.name(),
                reason: format!("{e:?}"),
            })
    }

    fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// A publisher as the service registers it: its port id and the node (process) it is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Registered {
    publisher: UniquePublisherId,
    node: UniqueNodeId,
}

/// Most samples one `try_recv` drops as foreign before it returns `None` (every publisher's
/// full buffer): a publisher flooding the topic can delay the peer's samples by that much per
/// call, never make the call spin without end. The caller polls again.
const FOREIGN_PER_RECEIVE_MAX: usize = SUBSCRIBER_BUFFER * MAX_PUBLISHERS;

/// Whether iceoryx2's node monitor says the node `node` is gone: dead (its process died
/// without removing it) or no longer there. A node it cannot judge (no permission, files in
/// an undefined state) counts as alive: never re-pin on a guess.
fn node_gone(config: &Config, node: UniqueNodeId) -> bool {
    matches!(
        Node::<ipc::Service>::state_of(config, node),
        Ok(None) | Ok(Some(NodeState::Dead(_)))
    )
}

/// Receives `M` on one topic, oldest first; a bus subscriber takes only its pinned peer's
/// samples (see "Peers" in the crate docs).
///
/// A sample's publisher is the publisher port of the connection it came through
/// ([`iceoryx2::sample::Sample::origin`], from the service's registry, the one this
/// subscriber connected to), and the id in its header (`header().publisher_id()`, written by
/// the sender into its own segment) must name the same port: a sample passes only if both are
/// the pinned publisher.
///
/// A sample is another process's bytes in shared memory. `M` is valid for every bit pattern
/// (`FromBytes`), so copying a peer's sample out is defined whatever those bytes are; the copy
/// then goes through the message's [`zulu_msgs::WireCheck`] ([`accept`]), and a flag byte
/// other than 0/1 or a non-zero padding byte is handed over as a rejection, not as a message.
pub struct Iox2Subscriber<M: BusMessage> {
    service: PubSubFactory<M>,
    port: IoxSubscriber<ipc::Service, M, ()>,
    topic: Topic,
    /// `None`: open (any publisher). Otherwise the run's iceoryx2 config (for the node
    /// monitor) and the pinned publisher.
    pin: Option<(Config, Option<Registered>)>,
    foreign: u64,
}

impl<M: BusMessage> Iox2Subscriber<M> {
    /// `config`: `Some` (the node's) for a bus subscriber that pins its peer, `None` for an
    /// open one.
    pub(super) fn new(
        service: PubSubFactory<M>,
        topic: Topic,
        config: Option<Config>,
    ) -> Result<Self, BusError> {
        let port = service
            .subscriber_builder()
            .buffer_size(super::SUBSCRIBER_BUFFER)
            .create()
            .map_err(|e| BusError::Endpoint {
                kind: "subscriber",
                topic: topic.name(),
                reason: format!("{e:?}"),
            })?;
        Ok(Self {
            service,
            port,
            topic,
            pin: config.map(|c| (c, None)),
            foreign: 0,
        })
    }

    /// The pinned publisher's port id, if any (for tests and diagnostics).
    pub fn pinned_publisher(&self) -> Option<UniquePublisherId> {
        self.pin.as_ref().and_then(|(_, p)| p.map(|r| r.publisher))
    }
}

impl<M: BusMessage> Subscriber<M> for Iox2Subscriber<M> {
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError> {
        for _ in 0..=FOREIGN_PER_RECEIVE_MAX {
            let sample = match self.port.receive() {
                Ok(Some(sample)) => sample,
                Ok(None) => return Ok(None),
                Err(e) => {
                    return Err(BusError::Receive {
                        topic: self.topic.name(),
                        reason: format!("{e:?}"),
                    })
                }
            };
            // Who sent it, before anything of it is read.
            let from_peer = match &self.pin {
                None => true,
                Some((_, pinned)) => pinned.is_some_and(|p| {
                    sample.origin() == p.publisher && sample.header().publisher_id() == p.publisher
                }),
            };
            if from_peer {
                // One copy out of shared memory (the publisher cannot change it under the
                // check), released with the sample at the end of this iteration.
                return Ok(Some(accept(*sample.payload())));
            }
            self.foreign += 1;
        }
        Ok(None)
    }

    fn publisher_count(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    fn pin_peer(&mut self) -> PeerPin {
        let Some((config, pinned)) = self.pin.as_mut() else {
            return PeerPin::Open;
        };
        // The service's publishers other than the pinned one (at most MAX_PUBLISHERS: no
        // allocation), and whether the pinned one is still registered.
        let mut others = [None::<Registered>; MAX_PUBLISHERS];
        let mut n_others = 0;
        let mut pinned_registered = false;
        self.service.dynamic_config().list_publishers(|d| {
            let r = Registered {
                publisher: d.publisher_id,
                node: d.node_id,
            };
            if Some(r) == *pinned {
                pinned_registered = true;
            } else if n_others < others.len() {
                others[n_others] = Some(r);
                n_others += 1;
            }
            CallbackProgression::Continue
        });
        let others = &others[..n_others];
        // Nobody else there: nothing could take the pinned one's place, so its state does not
        // matter (and the node monitor's files are not read).
        if pinned.is_some() && others.is_empty() {
            return PeerPin::Pinned { new: false };
        }
        let gone = match *pinned {
            Some(p) => !pinned_registered || node_gone(config, p.node),
            None => false,
        };
        // Publishers of dead nodes are no candidates; a lone publisher at a first pin is
        // taken without asking the node monitor (a dead one cannot send: the watchdog then
        // finds the peer lost, and the re-pin rule applies).
        let check_nodes = pinned.is_some() || others.len() > 1;
        let mut candidates = 0;
        let mut first = None;
        for r in others.iter().flatten() {
            if check_nodes && node_gone(config, r.node) {
                continue;
            }
            candidates += 1;
            first = first.or(Some(*r));
        }
        let (now, state) = pin_rule(*pinned, gone, candidates, first);
        *pinned = now;
        state
    }

    fn foreign(&self) -> u64 {
        self.foreign
    }
}
