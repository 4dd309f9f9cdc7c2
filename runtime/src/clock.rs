//! The loops' clock, injected: [`MonotonicClock`] in flight (CLOCK_MONOTONIC, one clock for
//! every process on the machine, so the plant's publish stamp and the FSW's receipt stamp
//! compare directly), [`ManualClock`] in tests (time moves only when the test or a wait
//! strategy moves it, so a loop test is deterministic and never sleeps on the wall clock).
//!
//! Every time read of the process loops, the peer watch, health and the wait strategies goes
//! through a [`Clock`]; only the launcher and set-up (`LoopConfig`'s default epoch) read
//! [`monotonic_ns`] directly.

use std::sync::atomic::{AtomicU64, Ordering};

/// A time source with the three primitives the wait strategies need. All times are absolute
/// nanoseconds on the clock's own time line.
pub trait Clock: Send + Sync {
    /// Now (ns).
    fn now_ns(&self) -> u64;
    /// Sleeps until the clock reaches `t_ns` (absolute: no drift accumulates over a run).
    /// Returns at once if `t_ns` is past; resumes after signals until the time is reached or
    /// `stop()` says to give up.
    fn sleep_until_ns(&self, t_ns: u64, stop: impl Fn() -> bool);
    /// One busy-poll's pause between two polls (no syscall).
    fn pause(&self);
    /// Busy-waits (holding the CPU, as a stalled computation would) until `t_ns`.
    fn spin_until_ns(&self, t_ns: u64) {
        while self.now_ns() < t_ns {
            self.pause();
        }
    }
}

impl<C: Clock + ?Sized> Clock for &C {
    fn now_ns(&self) -> u64 {
        (**self).now_ns()
    }
    fn sleep_until_ns(&self, t_ns: u64, stop: impl Fn() -> bool) {
        (**self).sleep_until_ns(t_ns, stop)
    }
    fn pause(&self) {
        (**self).pause()
    }
    fn spin_until_ns(&self, t_ns: u64) {
        (**self).spin_until_ns(t_ns)
    }
}

/// Now on CLOCK_MONOTONIC (ns). For the launcher and set-up; loop code reads its [`Clock`].
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// The flight clock: CLOCK_MONOTONIC, absolute sleeps with `clock_nanosleep(TIMER_ABSTIME)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct MonotonicClock;

impl Clock for MonotonicClock {
    fn now_ns(&self) -> u64 {
        monotonic_ns()
    }

    fn sleep_until_ns(&self, t_ns: u64, stop: impl Fn() -> bool) {
        let ts = libc::timespec {
            tv_sec: (t_ns / 1_000_000_000) as libc::time_t,
            tv_nsec: (t_ns % 1_000_000_000) as libc::c_long,
        };
        loop {
            // SAFETY: `ts` is a valid timespec; the remainder pointer may be null with
            // TIMER_ABSTIME.
            let rc = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &ts,
                    std::ptr::null_mut(),
                )
            };
            if rc != libc::EINTR || stop() {
                return;
            }
        }
    }

    fn pause(&self) {
        std::hint::spin_loop();
    }
}

/// A test clock. It never moves by itself: [`ManualClock::advance`] / [`ManualClock::set`]
/// move it, a sleep jumps it to the target at once (never backwards), and each busy-poll
/// pause moves it by `poll_step_ns`, so a wait that spins on a silent peer reaches its
/// deadline after a fixed, deterministic number of polls instead of never. Shared between
/// threads (two loops in one test) through `&ManualClock`.
#[derive(Debug)]
pub struct ManualClock {
    now_ns: AtomicU64,
    poll_step_ns: u64,
}

impl ManualClock {
    /// A clock at `start_ns` whose busy-poll pause costs `poll_step_ns` (0: polls are free,
    /// and a spin on a silent peer only ends when another thread moves the clock).
    pub fn new(start_ns: u64, poll_step_ns: u64) -> Self {
        Self {
            now_ns: AtomicU64::new(start_ns),
            poll_step_ns,
        }
    }

    /// Moves the clock `dt_ns` forward.
    pub fn advance(&self, dt_ns: u64) {
        self.now_ns.fetch_add(dt_ns, Ordering::SeqCst);
    }

    /// Moves the clock to `t_ns` if that is later than now (a clock never runs backwards).
    pub fn set(&self, t_ns: u64) {
        self.now_ns.fetch_max(t_ns, Ordering::SeqCst);
    }
}

impl Clock for ManualClock {
    fn now_ns(&self) -> u64 {
        self.now_ns.load(Ordering::SeqCst)
    }

    fn sleep_until_ns(&self, t_ns: u64, _stop: impl Fn() -> bool) {
        self.set(t_ns);
    }

    fn pause(&self) {
        if self.poll_step_ns > 0 {
            self.advance(self.poll_step_ns);
        } else {
            std::hint::spin_loop();
        }
    }

    /// A stall of manual time: the clock jumps to `t_ns`, as a sleep does.
    fn spin_until_ns(&self, t_ns: u64) {
        self.set(t_ns);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_manual_clock_moves_only_when_moved_and_never_backwards() {
        let c = ManualClock::new(1_000, 10);
        assert_eq!(c.now_ns(), 1_000);
        assert_eq!(c.now_ns(), 1_000, "reading does not move it");
        c.sleep_until_ns(5_000, || false);
        assert_eq!(c.now_ns(), 5_000, "a sleep jumps to its target");
        c.sleep_until_ns(4_000, || false);
        assert_eq!(c.now_ns(), 5_000, "a past target: no change");
        c.pause();
        assert_eq!(c.now_ns(), 5_010, "a pause costs one poll step");
        c.spin_until_ns(5_100);
        assert_eq!(c.now_ns(), 5_100, "a stall jumps to its end");
        c.advance(7);
        c.set(10);
        assert_eq!(c.now_ns(), 5_107);
    }

    #[test]
    fn the_monotonic_clock_sleeps_until_an_absolute_time() {
        let c = MonotonicClock;
        let t0 = c.now_ns();
        // A past target returns at once; a near one is reached (never early).
        c.sleep_until_ns(t0 - 1, || false);
        c.sleep_until_ns(t0 + 100_000, || false);
        assert!(c.now_ns() >= t0 + 100_000);
    }
}
