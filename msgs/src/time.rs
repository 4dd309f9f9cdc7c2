use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

/// `builtin_interfaces/Time`: a stamp in whole seconds plus nanoseconds.
///
/// On the Zulu bus every stamp is **simulation time since release** (t = 0 at release from the
/// carrier aircraft), so ROS tools running on `/clock` line the topics up with `flight.csv`.
#[repr(C)]
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    FromBytes,
    IntoBytes,
    Immutable,
    KnownLayout,
)]
#[cfg_attr(
    feature = "iceoryx2",
    derive(ZeroCopySend),
    type_name("zulu_msgs::Time")
)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// The stamp of `t_s` seconds, rounded to the nearest nanosecond.
    ///
    /// ```
    /// let t = zulu_msgs::Time::from_secs_f64(91.2);
    /// assert_eq!((t.sec, t.nanosec), (91, 200_000_000));
    /// assert_eq!(t.as_secs_f64(), 91.2);
    /// ```
    pub fn from_secs_f64(t_s: f64) -> Self {
        let total_ns = (t_s * 1e9).round() as i64;
        Self {
            sec: total_ns.div_euclid(1_000_000_000) as i32,
            nanosec: total_ns.rem_euclid(1_000_000_000) as u32,
        }
    }

    /// The stamp as seconds.
    pub fn as_secs_f64(self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// The stamp as signed nanoseconds.
    pub fn as_nanos(self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
}

/// Two 4-byte integers, no gap: every byte pattern is a stamp (its range is the receiver's
/// check: `nanosec` below 1e9).
impl crate::WireCheck for Time {
    fn wire_check(&self) -> Result<(), crate::WireFault> {
        Ok(())
    }
}
