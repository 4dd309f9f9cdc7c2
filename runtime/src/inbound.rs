//! What a loop does with a sample the bus refused: it counts it, by topic and cause, says the
//! first one on stderr, and goes on to the next sample. Nothing a subscriber hands over ends
//! a loop: not a malformed sample, not a failed receive call.

use std::collections::BTreeMap;

use zulu_bus::{BusError, BusMessage, BusRejects, Received, RejectCause, Subscriber, Topic};

use crate::EventLog;

/// The refusals of one subscription of one process.
#[derive(Debug, Clone)]
pub struct InboundRejects {
    who: &'static str,
    topic: &'static str,
    counts: BusRejects,
    said: bool,
}

impl InboundRejects {
    /// The refusals of `who` (`"fsw"`) on `topic`.
    pub fn new(who: &'static str, topic: Topic) -> Self {
        Self::named(who, topic.name())
    }

    /// As [`Self::new`], for a topic given by its name (the ROS 2 side's inbound topics).
    pub fn named(who: &'static str, topic: &'static str) -> Self {
        Self {
            who,
            topic,
            counts: BusRejects::default(),
            said: false,
        }
    }

    /// Counts one refused sample; the first refusal or failure is said on `log`.
    pub fn refused(&mut self, why: RejectCause, log: Option<&mut EventLog>) {
        self.counts.count(why);
        self.say_once(log, || format!("refused a sample ({})", why.name()));
    }

    /// Counts one failed receive call.
    pub fn failed(&mut self, e: &BusError, log: Option<&mut EventLog>) {
        self.counts.count_receive_failure();
        self.say_once(log, || format!("receive failed ({e})"));
    }

    fn say_once(&mut self, log: Option<&mut EventLog>, what: impl FnOnce() -> String) {
        if self.said {
            return;
        }
        if let Some(log) = log {
            self.said = true;
            log.say(format!(
                "{}: warning: {}: {} (counted in bus_rejected; said once per topic)",
                self.who,
                self.topic,
                what()
            ));
        }
    }

    pub fn counts(&self) -> BusRejects {
        self.counts
    }

    pub fn topic(&self) -> &'static str {
        self.topic
    }
}

/// The next message on `sub`, passing over the refused samples before it (each counted in
/// `rejects`); `None` when no valid message is waiting, or when the receive call failed
/// (counted; the next call may work). Never blocks; consumes only what is already there.
pub fn next_message<M: BusMessage, S: Subscriber<M>>(
    sub: &mut S,
    rejects: &mut InboundRejects,
    mut log: Option<&mut EventLog>,
) -> Option<M> {
    loop {
        match sub.try_recv() {
            Ok(Some(Received::Message(m))) => return Some(m),
            Ok(Some(Received::Rejected(why))) => rejects.refused(why, log.as_deref_mut()),
            Ok(None) => return None,
            Err(e) => {
                rejects.failed(&e, log.as_deref_mut());
                return None;
            }
        }
    }
}

/// The counts of a process's subscriptions by topic name, for its stats file:
/// `{"sensor_frame": {"invalid_flag": 0, ...}, ...}`.
pub fn by_topic<'a>(
    rejects: impl IntoIterator<Item = (&'static str, BusRejects)> + 'a,
) -> BTreeMap<String, BusRejects> {
    let mut map = BTreeMap::new();
    for (topic, counts) in rejects {
        map.entry(topic.to_string())
            .or_insert_with(BusRejects::default)
            .add(&counts);
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::SensorFrame;

    /// A subscriber that hands over a script of outcomes.
    struct Script(std::collections::VecDeque<Result<Option<Received<SensorFrame>>, BusError>>);

    impl Subscriber<SensorFrame> for Script {
        fn try_recv(&mut self) -> Result<Option<Received<SensorFrame>>, BusError> {
            self.0.pop_front().unwrap_or(Ok(None))
        }
        fn publisher_count(&self) -> usize {
            1
        }
        fn pin_peer(&mut self) -> zulu_bus::PeerPin {
            zulu_bus::PeerPin::Open
        }
        fn foreign(&self) -> u64 {
            0
        }
    }

    #[test]
    fn refused_samples_are_passed_over_and_counted_and_a_failure_ends_the_poll() {
        let frame = |seq| SensorFrame {
            seq,
            ..Default::default()
        };
        let failure = || BusError::Receive {
            topic: "sensor_frame",
            reason: "test".into(),
        };
        let mut sub = Script(
            [
                Ok(Some(Received::Rejected(RejectCause::InvalidFlag))),
                Ok(Some(Received::Rejected(RejectCause::NonZeroPadding))),
                Ok(Some(Received::Message(frame(1)))),
                Err(failure()),
                Ok(Some(Received::Rejected(RejectCause::InvalidFlag))),
                Ok(Some(Received::Message(frame(2)))),
            ]
            .into(),
        );
        let mut r = InboundRejects::new("fsw", Topic::SensorFrame);
        assert_eq!(next_message(&mut sub, &mut r, None).map(|f| f.seq), Some(1));
        assert_eq!(next_message(&mut sub, &mut r, None), None, "the failure");
        assert_eq!(next_message(&mut sub, &mut r, None).map(|f| f.seq), Some(2));
        assert_eq!(next_message(&mut sub, &mut r, None), None);
        let c = r.counts();
        assert_eq!(
            (c.invalid_flag, c.non_zero_padding, c.receive_failed),
            (2, 1, 1)
        );
        assert_eq!(c.total(), 4);
        let map = by_topic([(r.topic(), c), ("sensor_frame", c)]);
        assert_eq!(map["sensor_frame"].total(), 8);
    }
}
