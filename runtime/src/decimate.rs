//! Deterministic rate reduction of a per-frame stream by sim time: the same flight gives the
//! same published stamps whatever the wall clock does (lockstep at 80x, or real time).

use zulu_msgs::Time;

/// Passes one sample per `1 / rate_hz` of sim time: the first frame whose stamp falls in each
/// period bin `[n / rate, (n + 1) / rate)`.
///
/// Bins are counted from the stamp rounded by half a frame, so a stamp a few ns short of a
/// bin edge (float sim time) still lands in the bin it belongs to. A rate at or above the
/// frame rate passes every frame. Integer arithmetic only: no allocation, no float drift.
///
/// ```
/// use zulu_runtime::Decimator;
/// use zulu_msgs::Time;
/// let mut d = Decimator::new(25.0, 10_000_000); // 25 Hz out of 100 Hz frames
/// let passed: Vec<u64> = (0..12u64)
///     .filter(|k| d.due(Time::from_secs_f64(*k as f64 * 0.01)))
///     .collect();
/// assert_eq!(passed, [0, 4, 8]);
/// ```
#[derive(Debug, Clone)]
pub struct Decimator {
    period_ns: i64,
    half_frame_ns: i64,
    last_bin: Option<i64>,
}

impl Decimator {
    /// A decimator to `rate_hz` of a stream of frames `frame_ns` apart (sim time).
    /// `rate_hz` must be positive (the config checks it).
    pub fn new(rate_hz: f64, frame_ns: u64) -> Self {
        let period_ns = (1e9 / rate_hz.max(1e-9))
            .round()
            .clamp(1.0, i64::MAX as f64) as i64;
        Self {
            period_ns,
            half_frame_ns: (frame_ns / 2) as i64,
            last_bin: None,
        }
    }

    /// The period this decimator keeps (ns of sim time).
    pub fn period_ns(&self) -> i64 {
        self.period_ns
    }

    /// Whether the sample stamped `stamp` is the first of its period (and so is published).
    pub fn due(&mut self, stamp: Time) -> bool {
        let ns = stamp.sec as i64 * 1_000_000_000 + stamp.nanosec as i64;
        let bin = (ns + self.half_frame_ns).div_euclid(self.period_ns);
        if self.last_bin.is_some_and(|last| bin <= last) {
            return false;
        }
        self.last_bin = Some(bin);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME_NS: u64 = 10_000_000;

    fn passed(rate_hz: f64, frames: u64, jitter_ns: i64) -> Vec<u64> {
        let mut d = Decimator::new(rate_hz, FRAME_NS);
        (0..frames)
            .filter(|k| {
                let ns = (*k * FRAME_NS) as i64 + jitter_ns * if k % 2 == 0 { 1 } else { -1 };
                let ns = ns.max(0);
                d.due(Time {
                    sec: (ns / 1_000_000_000) as i32,
                    nanosec: (ns % 1_000_000_000) as u32,
                })
            })
            .collect()
    }

    #[test]
    fn the_frame_rate_passes_every_frame() {
        assert_eq!(passed(100.0, 50, 0), (0..50).collect::<Vec<_>>());
        // Faster than the frames: still every frame, never twice.
        assert_eq!(passed(1000.0, 50, 0), (0..50).collect::<Vec<_>>());
    }

    #[test]
    fn a_divisor_rate_keeps_every_nth_frame_even_with_stamps_off_by_nanoseconds() {
        assert_eq!(passed(50.0, 10, 0), [0, 2, 4, 6, 8]);
        assert_eq!(passed(50.0, 10, 7), [0, 2, 4, 6, 8]);
        assert_eq!(passed(10.0, 35, 3), [0, 10, 20, 30]);
    }

    #[test]
    fn a_rate_that_does_not_divide_the_frame_rate_averages_to_it() {
        // 30 Hz out of 100 Hz: gaps of 3 and 4 frames, 30 samples a second.
        let p = passed(30.0, 1000, 0);
        assert_eq!(p.len(), 300);
        assert!(
            p.windows(2).all(|w| (3..=4).contains(&(w[1] - w[0]))),
            "{p:?}"
        );
    }

    #[test]
    fn the_same_stamp_twice_passes_once() {
        let mut d = Decimator::new(100.0, FRAME_NS);
        let t = Time::from_secs_f64(1.0);
        assert!(d.due(t));
        assert!(
            !d.due(t),
            "a frame offered again (lockstep re-offer) is not re-published"
        );
    }
}
