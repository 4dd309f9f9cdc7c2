//! A loop's copy of what it sends, for a non-real-time consumer (the ROS 2 monitor): a
//! bounded lock-free SPSC queue; a full queue drops the sample and counts it.

/// The loop's side of a tap.
pub struct Tap<T> {
    tx: rtrb::Producer<T>,
    dropped: u64,
}

impl<T> Tap<T> {
    /// A tap of `capacity` samples and the consumer to drain it.
    pub fn new(capacity: usize) -> (Self, rtrb::Consumer<T>) {
        let (tx, rx) = rtrb::RingBuffer::new(capacity);
        (Self { tx, dropped: 0 }, rx)
    }

    /// Queues `v`; never blocks.
    pub fn push(&mut self, v: T) {
        if self.tx.push(v).is_err() {
            self.dropped += 1;
        }
    }

    /// Samples dropped because the consumer fell behind.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}
