//! Matched-endpoint bookkeeping without ros2-client's `Spinner`.
//!
//! `Publisher::subscriber_count` / `Subscriber::publisher_count` must say how many remote
//! endpoints are *matched* (same topic, type and compatible QoS), which only RustDDS's
//! participant status events tell. ros2-client keeps those in its `Spinner`, but the spinner
//! also creates a `/clock` reader typed `builtin_interfaces/msg/Time` in every node, which
//! shows in `ros2 topic list -t` beside our real `rosgraph_msgs/msg/Clock` publisher and
//! confuses ROS tools. So this module consumes the events itself, in a small thread per
//! participant (`zulu-ros2-match`) that blocks in `mio::Poll` and exits within
//! [`POLL_PERIOD`] of the node and its last endpoint being dropped.
//!
//! The same thread reads `ros_discovery_info` (which ROS 2 node owns which writer, published by
//! every rmw and by ros2-client), so a bus subscriber pins only a writer of the node that owns
//! its topic (`/zulu/plant` for sensor frames); after the pin it takes the pinned writer's
//! samples alone, by GUID, and counts the rest as foreign.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, Mutex, Weak};
use std::time::Duration;

use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::dds::rustdds::{
    DomainParticipant, DomainParticipantStatusEvent, StatusEvented, GUID,
};
use ros2_client::dds::Subscription;
use ros2_client::gid::Gid;
use serde::Deserialize;

use super::endpoint::lock;

/// `rmw_dds_common/msg/ParticipantEntitiesInfo`: the ROS 2 nodes of one DDS participant.
#[derive(Debug, Deserialize)]
pub(crate) struct ParticipantInfo {
    gid: Gid,
    node_entities_info_seq: Vec<NodeInfo>,
}

/// `rmw_dds_common/msg/NodeEntitiesInfo`.
#[derive(Debug, Deserialize)]
struct NodeInfo {
    node_namespace: String,
    node_name: String,
    #[allow(dead_code)] // on the wire; only writers are needed here
    reader_gid_seq: Vec<Gid>,
    writer_gid_seq: Vec<Gid>,
}

/// A node's identity: namespace and base name (`"/zulu"`, `"plant"`).
pub(crate) type NodeRef = (&'static str, &'static str);

/// How often the thread checks whether its node is gone (it wakes at once on events).
pub(crate) const POLL_PERIOD: Duration = Duration::from_millis(100);

/// See [`Matches::pin_facts`].
pub(crate) struct PinFacts {
    pub(crate) pinned_matched: bool,
    pub(crate) candidates: usize,
    pub(crate) first_candidate: Option<Gid>,
}

/// Remote endpoints matched to each local one, by GUID.
#[derive(Default)]
pub(crate) struct Matches {
    /// Local writer -> matched remote readers.
    readers_of: Mutex<BTreeMap<GUID, BTreeSet<GUID>>>,
    /// Local reader -> matched remote writers.
    writers_of: Mutex<BTreeMap<GUID, BTreeSet<GUID>>>,
    /// Participant -> its nodes (namespace, name, writers), from `ros_discovery_info`.
    nodes_of: Mutex<BTreeMap<Gid, Vec<NodeInfo>>>,
}

impl Matches {
    /// Remote readers matched to the local writer `writer`.
    pub(crate) fn readers_of(&self, writer: GUID) -> usize {
        lock(&self.readers_of).get(&writer).map_or(0, BTreeSet::len)
    }

    /// Remote writers matched to the local reader `reader`.
    pub(crate) fn writers_of(&self, reader: GUID) -> usize {
        lock(&self.writers_of).get(&reader).map_or(0, BTreeSet::len)
    }

    /// Remote writers matched to `reader` that belong to node `source`.
    pub(crate) fn writers_of_from(&self, reader: GUID, source: NodeRef) -> usize {
        let writers: Vec<GUID> = lock(&self.writers_of)
            .get(&reader)
            .map_or(Vec::new(), |s| s.iter().copied().collect());
        writers
            .into_iter()
            .filter(|w| self.writer_is_from(Gid::from(*w), source) == Some(true))
            .count()
    }

    /// What the pinning rule needs for the local reader `reader`: whether `pinned` is still
    /// matched, and the matched writers of node `source` other than it (how many, the first).
    pub(crate) fn pin_facts(&self, reader: GUID, pinned: Option<Gid>, source: NodeRef) -> PinFacts {
        let writers: Vec<Gid> = lock(&self.writers_of)
            .get(&reader)
            .map_or(Vec::new(), |s| s.iter().map(|w| Gid::from(*w)).collect());
        let mut facts = PinFacts {
            pinned_matched: false,
            candidates: 0,
            first_candidate: None,
        };
        for w in writers {
            if Some(w) == pinned {
                facts.pinned_matched = true;
            } else if self.writer_is_from(w, source) == Some(true) {
                facts.candidates += 1;
                facts.first_candidate = facts.first_candidate.or(Some(w));
            }
        }
        facts
    }

    /// Whether `writer` belongs to node `source`: `None` while no participant has declared it.
    /// Allocation-free (called from `try_recv`).
    pub(crate) fn writer_is_from(&self, writer: Gid, source: NodeRef) -> Option<bool> {
        let nodes_of = lock(&self.nodes_of);
        for nodes in nodes_of.values() {
            for node in nodes {
                if node.writer_gid_seq.contains(&writer) {
                    return Some(node.node_namespace == source.0 && node.node_name == source.1);
                }
            }
        }
        None
    }

    fn apply_discovery(&self, info: ParticipantInfo) {
        lock(&self.nodes_of).insert(info.gid, info.node_entities_info_seq);
    }

    fn apply(&self, event: DomainParticipantStatusEvent) {
        match event {
            DomainParticipantStatusEvent::RemoteReaderMatched {
                local_writer,
                remote_reader,
            } => {
                lock(&self.readers_of)
                    .entry(local_writer)
                    .or_default()
                    .insert(remote_reader);
            }
            DomainParticipantStatusEvent::RemoteWriterMatched {
                local_reader,
                remote_writer,
            } => {
                lock(&self.writers_of)
                    .entry(local_reader)
                    .or_default()
                    .insert(remote_writer);
            }
            DomainParticipantStatusEvent::ReaderLost { guid, .. } => {
                lock(&self.readers_of).values_mut().for_each(|s| {
                    s.remove(&guid);
                });
            }
            DomainParticipantStatusEvent::WriterLost { guid, .. } => {
                lock(&self.writers_of).values_mut().for_each(|s| {
                    s.remove(&guid);
                });
            }
            DomainParticipantStatusEvent::ParticipantLost { id, .. } => {
                // Every endpoint of a lost participant goes with it.
                for map in [&self.readers_of, &self.writers_of] {
                    lock(map)
                        .values_mut()
                        .for_each(|s| s.retain(|g| g.prefix != id));
                }
            }
            _ => {}
        }
    }
}

/// Starts tracking the matches of `participant`'s endpoints and, from `discovery` (a reader
/// of `ros_discovery_info`), which node owns which writer. The returned `Arc` is the only
/// strong reference: the thread ends once every holder (node, endpoints) has dropped it.
/// Events queue in the participant from its creation, so none is missed before this starts.
pub(crate) fn track(
    participant: &DomainParticipant,
    mut discovery: Subscription<ParticipantInfo>,
) -> std::io::Result<Arc<Matches>> {
    let matches = Arc::new(Matches::default());
    let weak: Weak<Matches> = Arc::downgrade(&matches);
    let mut listener = participant.status_listener();
    let mut poll = Poll::new()?;
    poll.registry().register(
        listener.as_status_source_mio1(),
        Token(0),
        Interest::READABLE,
    )?;
    poll.registry()
        .register(&mut discovery, Token(1), Interest::READABLE)?;
    std::thread::Builder::new()
        .name("zulu-ros2-match".into())
        .spawn(move || {
            let mut events = Events::with_capacity(16);
            loop {
                // An interrupted poll just means "look again".
                let _ = poll.poll(&mut events, Some(POLL_PERIOD));
                let Some(matches) = weak.upgrade() else { break };
                // Identities first: a match event may name a writer declared in the same burst.
                while let Ok(Some((info, _))) = discovery.take() {
                    matches.apply_discovery(info);
                }
                while let Some(event) = listener.try_recv_status() {
                    matches.apply(event);
                }
            }
        })?;
    Ok(matches)
}
