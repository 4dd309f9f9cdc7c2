//! An in-memory transport for tests of the process loops: the same [`BusNode`] contract as
//! iceoryx2 and ROS 2, with no shared memory, no daemon and no sockets, so a loop test runs
//! both sides of the bus in one thread, step by step, on a manual clock.
//!
//! Every node opened on one [`MemBus`] sees the others' endpoints. A publish copies the
//! message into the queue of every subscriber then on the topic (oldest first, as iceoryx2
//! delivers); a subscriber's queue holds at most `capacity` messages and, like an iceoryx2
//! subscriber buffer, drops the oldest when full (counted in [`MemBus::overflowed`]).

use std::any::Any;
use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};

use crate::{
    accept, BusError, BusMessage, BusNode, PeerPin, Publisher, Received, Subscriber, Topic,
};

type Queue = Arc<Mutex<VecDeque<Box<dyn Any + Send>>>>;

#[derive(Default)]
struct Board {
    queues: HashMap<Topic, Vec<Queue>>,
    publishers: HashMap<Topic, usize>,
    overflowed: u64,
    /// Topics whose receives fail (a broken transport, for the error paths).
    broken: Vec<Topic>,
}

/// One in-memory bus; cheap to clone (the clones are the same bus).
#[derive(Clone)]
pub struct MemBus {
    board: Arc<Mutex<Board>>,
    capacity: usize,
}

impl MemBus {
    /// A bus whose subscriber queues hold `capacity` messages each (at least one).
    pub fn new(capacity: usize) -> Self {
        Self {
            board: Arc::default(),
            capacity: capacity.max(1),
        }
    }

    /// A node on this bus.
    pub fn node(&self) -> MemNode {
        MemNode { bus: self.clone() }
    }

    /// Messages dropped from full subscriber queues so far.
    pub fn overflowed(&self) -> u64 {
        self.lock().overflowed
    }

    /// From now on every receive on `topic` fails with [`BusError::Receive`].
    pub fn break_topic(&self, topic: Topic) {
        self.lock().broken.push(topic);
    }

    fn lock(&self) -> MutexGuard<'_, Board> {
        // A test thread that panicked holding the lock leaves a board still consistent
        // (every change is one push or pop).
        self.board.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// A process's membership of a [`MemBus`].
pub struct MemNode {
    bus: MemBus,
}

impl BusNode for MemNode {
    type Pub<M: BusMessage> = MemPublisher<M>;
    type Sub<M: BusMessage> = MemSubscriber<M>;

    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Pub<M>, BusError> {
        *self.bus.lock().publishers.entry(topic).or_default() += 1;
        Ok(MemPublisher {
            bus: self.bus.clone(),
            topic,
            _m: std::marker::PhantomData,
        })
    }

    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Sub<M>, BusError> {
        let queue = Queue::default();
        self.bus
            .lock()
            .queues
            .entry(topic)
            .or_default()
            .push(queue.clone());
        Ok(MemSubscriber {
            bus: self.bus.clone(),
            topic,
            queue,
            pinned: false,
            _m: std::marker::PhantomData,
        })
    }
}

/// Sends `M` on one topic of a [`MemBus`].
pub struct MemPublisher<M> {
    bus: MemBus,
    topic: Topic,
    _m: std::marker::PhantomData<fn(M)>,
}

impl<M: BusMessage> Publisher<M> for MemPublisher<M> {
    fn publish(&mut self, msg: &M) -> Result<(), BusError> {
        let mut board = self.bus.lock();
        let mut overflowed = 0;
        for q in board.queues.get(&self.topic).into_iter().flatten() {
            let mut q = q.lock().unwrap_or_else(|p| p.into_inner());
            if q.len() >= self.bus.capacity {
                q.pop_front();
                overflowed += 1;
            }
            q.push_back(Box::new(*msg));
        }
        board.overflowed += overflowed;
        Ok(())
    }

    fn subscriber_count(&self) -> usize {
        self.bus.lock().queues.get(&self.topic).map_or(0, Vec::len)
    }
}

impl<M> Drop for MemPublisher<M> {
    fn drop(&mut self) {
        if let Some(n) = self.bus.lock().publishers.get_mut(&self.topic) {
            *n = n.saturating_sub(1);
        }
    }
}

/// Receives `M` on one topic of a [`MemBus`].
pub struct MemSubscriber<M> {
    bus: MemBus,
    topic: Topic,
    queue: Queue,
    /// Whether [`Subscriber::pin_peer`] has pinned the topic's publishers (see there).
    pinned: bool,
    _m: std::marker::PhantomData<fn() -> M>,
}

impl<M: BusMessage> Subscriber<M> for MemSubscriber<M> {
    /// Every message passes its wire check ([`accept`]) here as on the real transports, so a
    /// test that publishes a value with a bad flag or padding byte sees it refused.
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError> {
        if self.bus.lock().broken.contains(&self.topic) {
            return Err(BusError::Receive {
                topic: self.topic.name(),
                reason: "broken by the test".into(),
            });
        }
        let next = self
            .queue
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .pop_front();
        match next.map(|m| m.downcast::<M>()) {
            None => Ok(None),
            Some(Ok(m)) => Ok(Some(accept(*m))),
            // A topic carries one message type; another type here is a test's wiring error.
            Some(Err(_)) => Err(BusError::Receive {
                topic: self.topic.name(),
                reason: "a message of another type on this topic".into(),
            }),
        }
    }

    fn publisher_count(&self) -> usize {
        self.bus
            .lock()
            .publishers
            .get(&self.topic)
            .copied()
            .unwrap_or(0)
    }

    /// In-process publishers carry no transport identity, so the pin is on the topic: ready
    /// once any publisher is there, and nothing is ever foreign. (Forged peers are tested on
    /// the real transports, which identify publishers.)
    fn pin_peer(&mut self) -> PeerPin {
        if self.publisher_count() == 0 {
            return PeerPin::Unpinned { candidates: 0 };
        }
        let new = !self.pinned;
        self.pinned = true;
        PeerPin::Pinned { new }
    }

    fn foreign(&self) -> u64 {
        0
    }
}

impl<M> Drop for MemSubscriber<M> {
    fn drop(&mut self) {
        if let Some(qs) = self.bus.lock().queues.get_mut(&self.topic) {
            qs.retain(|q| !Arc::ptr_eq(q, &self.queue));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::SensorFrame;

    #[test]
    fn delivers_in_order_to_every_subscriber_and_drops_the_oldest_when_full() {
        let bus = MemBus::new(2);
        let (mut a, mut b) = (bus.node(), bus.node());
        let mut p = a.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut s1 = b.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut s2 = b.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        assert_eq!((p.subscriber_count(), s1.publisher_count()), (2, 1));
        for seq in 0..3 {
            p.publish(&SensorFrame {
                seq,
                ..Default::default()
            })
            .unwrap();
        }
        let seq = |s: &mut MemSubscriber<SensorFrame>| {
            s.try_recv()
                .unwrap()
                .and_then(Received::message)
                .map(|f| f.seq)
        };
        assert_eq!(seq(&mut s1), Some(1));
        assert_eq!(seq(&mut s1), Some(2));
        assert_eq!(s1.try_recv().unwrap(), None);
        assert_eq!(seq(&mut s2), Some(1));
        assert_eq!(bus.overflowed(), 2);
        drop(s2);
        assert_eq!(p.subscriber_count(), 1);
        bus.break_topic(Topic::SensorFrame);
        assert!(s1.try_recv().is_err());
    }
}
