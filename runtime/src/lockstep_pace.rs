//! Lockstep at a capped speed (`run.lockstep_speedup_max`): the plant releases frame k no
//! sooner than one paced frame after frame k-1, so a deterministic flight can be watched live
//! by tools that cannot take ~25,000 samples a wall second (rclpy, `ros2 topic echo`,
//! PlotJuggler). Pacing only delays when a frame is released; what the frame holds, and so
//! the flight, is the unpaced one, bit for bit.

/// A release schedule at `period_ns` of wall clock per frame, absolute so that sleep
/// overshoot does not accumulate into drift.
#[derive(Debug, Clone)]
pub struct LockstepPace {
    period_ns: u64,
    next_ns: Option<u64>,
    /// Times the schedule was moved to "now" after falling behind.
    pub reanchors: u64,
}

impl LockstepPace {
    /// How far behind its schedule the flight may fall (a stalled loop, a slow peer) and
    /// still catch up. Beyond it the schedule restarts at the late frame: catching up on a
    /// long stall would release a burst of frames at the unpaced speed, the very rate the
    /// pace is there to keep from the watchers.
    pub const CATCH_UP_NS: u64 = 50_000_000;

    /// `None` when unpaced (`speedup_max` 0: as fast as the machine allows).
    ///
    /// ```
    /// use zulu_runtime::LockstepPace;
    /// assert!(LockstepPace::new(10_000_000, 0.0).is_none());
    /// let mut pace = LockstepPace::new(10_000_000, 20.0).unwrap(); // 10 ms frames at 20x
    /// assert_eq!(pace.release_ns(1_000), 1_000); // the first frame goes at once
    /// assert_eq!(pace.release_ns(1_100), 501_000); // the next 0.5 ms after it
    /// ```
    pub fn new(frame_ns: u64, speedup_max: f64) -> Option<Self> {
        (speedup_max > 0.0).then(|| Self {
            period_ns: ((frame_ns as f64 / speedup_max).round() as u64).max(1),
            next_ns: None,
            reanchors: 0,
        })
    }

    /// The wall-clock period of one frame (ns).
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// When the next frame may be released (CLOCK_MONOTONIC, ns), `now_ns` being the time
    /// the plant is ready to release it; the caller sleeps until then.
    pub fn release_ns(&mut self, now_ns: u64) -> u64 {
        let due = match self.next_ns {
            None => now_ns,
            Some(t) if now_ns > t.saturating_add(Self::CATCH_UP_NS) => {
                self.reanchors += 1;
                now_ns
            }
            Some(t) => t,
        };
        self.next_ns = Some(due + self.period_ns);
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME_NS: u64 = 10_000_000;

    #[test]
    fn frames_are_released_one_paced_period_apart_on_an_absolute_schedule() {
        let mut pace = LockstepPace::new(FRAME_NS, 10.0).unwrap();
        assert_eq!(pace.period_ns(), 1_000_000);
        let t0 = 5_000_000;
        assert_eq!(pace.release_ns(t0), t0);
        // Ready early: wait for the schedule. Woken late (overshoot): the next release stays
        // on the schedule instead of drifting by the overshoot.
        assert_eq!(pace.release_ns(t0 + 10), t0 + 1_000_000);
        assert_eq!(pace.release_ns(t0 + 2_300_000), t0 + 2_000_000);
        assert_eq!(pace.release_ns(t0 + 2_400_000), t0 + 3_000_000);
        assert_eq!(pace.reanchors, 0);
    }

    #[test]
    fn a_short_lag_is_caught_up_and_a_long_one_restarts_the_schedule() {
        let mut pace = LockstepPace::new(FRAME_NS, 100.0).unwrap(); // 0.1 ms a frame
        let t0 = 1_000_000_000;
        pace.release_ns(t0);
        // 20 ms behind (under CATCH_UP_NS): released at once, schedule kept.
        let late = t0 + 100_000 + 20_000_000;
        assert_eq!(pace.release_ns(late), t0 + 100_000);
        assert_eq!(pace.release_ns(late), t0 + 200_000);
        assert_eq!(pace.reanchors, 0);
        // A 1 s stall: restarted at the late frame, then paced again from there (no burst).
        let stalled = t0 + 1_000_000_000;
        assert_eq!(pace.release_ns(stalled), stalled);
        assert_eq!(pace.release_ns(stalled), stalled + 100_000);
        assert_eq!(pace.reanchors, 1);
    }

    #[test]
    fn unpaced_and_extreme_speedups() {
        assert!(LockstepPace::new(FRAME_NS, 0.0).is_none());
        assert_eq!(
            LockstepPace::new(FRAME_NS, 0.5).unwrap().period_ns(),
            20_000_000
        );
        // Never a zero period (a pace that would not pace).
        assert_eq!(LockstepPace::new(1, 1e5).unwrap().period_ns(), 1);
    }
}
