//! The one QoS of every Zulu topic.

use std::time::Duration;

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;

/// History depth of the topics: what a writer keeps before a reliable reader has matched.
/// (After that RustDDS 0.15 keeps every unacknowledged sample up to the reliable send window,
/// ResourceLimits `max_samples`, default 8192: `rustdds/src/dds/pubsub.rs`.)
pub const HISTORY_DEPTH: usize = 10;

/// Reliable, volatile, keep-last 10: the QoS every rclpy default subscriber (reliable), every
/// `qos_profile_sensor_data` subscriber (best-effort) and `ros2 topic echo` / `hz` match, so a
/// ROS 2 user sees the topics with no QoS flags. Volatile because the bus carries a live
/// stream: a late joiner wants the next frame, not 10 stale ones.
///
/// `max_block` bounds how long a reliable `publish` waits for the window to drain when it is
/// full; zero returns at once (`WhenFull::Fail`).
pub fn bus_qos(max_block: Duration) -> QosProfile {
    let when_full = if max_block.is_zero() {
        WhenFull::Fail
    } else {
        WhenFull::Wait(max_block)
    };
    QosProfile::publisher_default()
        .reliability_reliable(when_full)
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: HISTORY_DEPTH,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::qos::Reliability;

    #[test]
    fn reliable_volatile_keep_last_10_never_waiting_by_default() {
        let q = bus_qos(Duration::ZERO);
        assert_eq!(
            q.reliability,
            Reliability::Reliable {
                when_full: WhenFull::Fail
            }
        );
        assert_eq!(q.durability, Durability::Volatile);
        assert_eq!(q.history, History::KeepLast { depth: 10 });
        let q = bus_qos(Duration::from_millis(2));
        assert_eq!(
            q.reliability,
            Reliability::Reliable {
                when_full: WhenFull::Wait(Duration::from_millis(2))
            }
        );
    }
}
