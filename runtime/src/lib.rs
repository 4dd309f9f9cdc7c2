//! The Zulu process runtime: what the `plant` and `fsw` processes share around their pure
//! libraries (the layer F Prime calls Os/Svc): their command line and config tables, clock,
//! signals, scheduler set-up and wait strategies, peer watchdog, health, pacing, decimation,
//! event log, record sinks, the ROS 2 side (monitoring publishers, inbound subscriptions), and
//! the typed contract between the launcher and the processes (record rows, stats).
//!
//! It depends on the messages and the bus only: no flight software, no plant, no plotting.

pub mod config;
pub mod record;
pub mod record_file;
pub mod record_row;
pub mod record_types;
pub mod stats;

mod clock;
mod decimate;
mod event_log;
mod health;
mod inbound;
mod lockstep_pace;
mod loop_config;
mod monitor_tap;
mod peer;
mod realtime;
mod ros2_side;
mod signals;
mod tap;

use std::path::PathBuf;

pub use clock::{monotonic_ns, Clock, ManualClock, MonotonicClock};
pub use decimate::Decimator;
pub use event_log::{say, EventLog};
pub use health::{HealthReporter, PeerStats};
pub use inbound::{by_topic, next_message, InboundRejects};
pub use lockstep_pace::LockstepPace;
pub use loop_config::{LoopConfig, Role};
pub use monitor_tap::{MonitorTap, Outbound, MONITOR_QUEUE_CAPACITY};
pub use peer::{PeerEvent, PeerWatch};
pub use realtime::{
    current_nice, leave_realtime, make_realtime, pin_current_thread, set_lockstep_nice,
    NiceRefused, RtStatus,
};
pub use ros2_side::{
    monitor_start_delay_ns, record_side_counts, ros2_node_config, InboundStats, Inbox, OutletStats,
    Ros2Side, Ros2SideError, SideStats, SIDE_IDLE_SLEEP,
};
pub use signals::{
    die_with_parent, install_stop_handler, signal_name, stop_cause, stop_reason, stop_requested,
    stop_signal, StopCause, LAUNCHER_PID_ENV,
};
pub use tap::Tap;

/// The command line `zulu fly` gives each process.
#[derive(Debug, Clone, clap::Parser)]
pub struct ProcArgs {
    /// The resolved launch config (written by `zulu fly` into the run directory).
    #[arg(long)]
    pub config: PathBuf,
    /// Run directory: records go here.
    #[arg(long)]
    pub out: PathBuf,
    /// iceoryx2 prefix of the run.
    #[arg(long)]
    pub prefix: String,
    /// CLOCK_MONOTONIC time of frame 0 in real-time mode (ns); 0: now + 200 ms.
    #[arg(long, default_value_t = 0)]
    pub epoch_ns: u64,
}

/// A process's first steps in `main`: SIGINT/SIGTERM (and a recorder failure) stop the
/// loop, and the launcher's death sends SIGTERM ([`die_with_parent`], with the pid `zulu fly`
/// gives in [`LAUNCHER_PID_ENV`]). Returns an error if the launcher is already gone: the
/// process must not fly unsupervised.
pub fn start_process() -> Result<(), StartError> {
    install_stop_handler();
    let launcher = std::env::var(LAUNCHER_PID_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<i32>().ok());
    if die_with_parent(launcher) {
        Ok(())
    } else {
        Err(StartError::LauncherGone { pid: launcher })
    }
}

/// Why a process refused to start ([`start_process`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StartError {
    /// The launcher that started it (`pid`, from [`LAUNCHER_PID_ENV`]; `None` when that
    /// variable is unset or not a pid) has exited already.
    #[error("the launcher (pid {}) is gone already: not flying unsupervised", pid.map_or_else(|| "?".into(), |p| p.to_string()))]
    LauncherGone { pid: Option<i32> },
}

impl ProcArgs {
    /// The process's command line, `--version` printing `name version` (the binary's
    /// version and build commit, which the runtime cannot know itself).
    pub fn parse_named(name: &'static str, version: &'static str) -> Self {
        use clap::{CommandFactory, FromArgMatches};
        let matches = Self::command().name(name).version(version).get_matches();
        Self::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
}

/// Busy-waits until `poll` returns `Some`, a stop is requested or `deadline_ns` passes. The
/// fast path of lockstep: no syscall while the peer answers within microseconds.
///
/// `yield_cpu`: a `sched_yield` every 64 polls (`LoopConfig::lockstep_yield`: when ROS 2
/// runs in the flight, whose threads need CPU time, or for loops that may share one CPU: the peer
/// runs only when this one lets it). Otherwise never: a yield hands the CPU to any other
/// runnable thread for its whole time slice (EEVDF moves the yielder's deadline a slice
/// out), and with other processes busy on the machine that was a slice lost nearly every
/// frame (measured: the nominal flight beside two CPU hogs took 18 s with the yields, 1.0 s
/// without). The recorder threads still get a CPU: the scheduler preempts the spinner.
pub fn poll_until<T>(
    clock: &impl Clock,
    deadline_ns: u64,
    yield_cpu: bool,
    mut poll: impl FnMut() -> Option<T>,
) -> Option<T> {
    let mut spins = 0u32;
    loop {
        if let Some(v) = poll() {
            return Some(v);
        }
        spins = spins.wrapping_add(1);
        if spins.is_multiple_of(64) {
            if clock.now_ns() >= deadline_ns || stop_requested() {
                return None;
            }
            if yield_cpu {
                std::thread::yield_now();
            }
        } else {
            clock.pause();
        }
    }
}

/// How long a start-up or shut-down handshake spins before it naps (ns), and its nap.
const HANDSHAKE_SPIN_NS: u64 = 100_000;
const HANDSHAKE_NAP_NS: u64 = 100_000;

/// Start-up and shut-down handshakes (the peer connected, the peer's last heartbeat): spins
/// 100 us, then polls every 100 us asleep, until `poll` returns `Some`, a stop is requested
/// or `deadline_ns` passes. A peer still starting needs milliseconds and may need this
/// process's CPU for them; a peer that is already up answers within the spin.
pub fn handshake<T>(
    clock: &impl Clock,
    deadline_ns: u64,
    poll: impl FnMut() -> Option<T>,
) -> Option<T> {
    let spin_until_ns = clock.now_ns() + HANDSHAKE_SPIN_NS;
    poll_rt(clock, spin_until_ns, deadline_ns, HANDSHAKE_NAP_NS, poll)
}

/// Lockstep wait for the peer's message, up to `deadline_ns`. Unpaced: [`poll_until`] (the
/// peer answers within microseconds; a nap would cost more than the frame). Paced
/// (`run.lockstep_speedup_max`) at [`PACED_NAP_MIN_PERIOD_NS`] a frame or longer: [`poll_rt`],
/// a `spin_ns` spin then naps, so the two loops leave the CPU to the flight's watchers
/// (rclpy, ros2 tools: the reason to pace) through each paced gap instead of spinning in it.
/// `spin_ns`: [`PACED_ANSWER_SPIN_NS`] for the plant's wait on the answer,
/// [`PACED_FRAME_SPIN_NS`] for the FSW's wait on the next frame.
pub fn poll_lockstep<T>(
    clock: &impl Clock,
    lc: &LoopConfig,
    deadline_ns: u64,
    spin_ns: u64,
    poll: impl FnMut() -> Option<T>,
) -> Option<T> {
    if lc.lockstep_naps {
        poll_rt(
            clock,
            clock.now_ns() + spin_ns,
            deadline_ns,
            RT_PEER_NAP_NS,
            poll,
        )
    } else {
        poll_until(clock, deadline_ns, lc.lockstep_yield, poll)
    }
}

/// Paced lockstep: the shortest paced frame whose waits nap ([`poll_lockstep`]); 20x real
/// time at 100 Hz. The FSW, napping when the frame comes, sees it up to a nap and its
/// overshoot (~110 us here) late, and a frame must hold that and the plant's spin on the
/// answer with room to spare; shorter frames spin as unpaced ones do.
pub const PACED_NAP_MIN_PERIOD_NS: u64 = 500_000;

/// Paced lockstep, the plant's wait on the FSW's answer: spins longer than the FSW can take
/// to see the frame from a nap and answer it (3 us of compute), so the plant does not nap
/// too and the frame does not pay two naps.
pub const PACED_ANSWER_SPIN_NS: u64 = 150_000;

/// Paced lockstep, the FSW's wait on the next frame: a paced gap away, so a short spin (a
/// frame the plant offers again comes at once) and then naps.
pub const PACED_FRAME_SPIN_NS: u64 = 20_000;

/// Real time: the poll period of a process's wait for its peer's message once the spin is
/// over (the FSW's for the sensor frame, the plant's for the command): [`poll_rt`]'s `nap_ns`.
pub const RT_PEER_NAP_NS: u64 = 50_000;

/// Real-time wait for a peer's message: busy-polls (no syscall, so a message is seen within
/// a poll's time of its arrival) until `spin_until_ns`, then polls every `nap_ns` with an
/// absolute sleep, until `poll` returns `Some`, a stop is requested or `deadline_ns` passes.
/// The spin covers the normal case (the peer answers in microseconds); the naps keep a
/// SCHED_FIFO thread from holding its core for a whole frame when the peer is late or gone.
pub fn poll_rt<T>(
    clock: &impl Clock,
    spin_until_ns: u64,
    deadline_ns: u64,
    nap_ns: u64,
    mut poll: impl FnMut() -> Option<T>,
) -> Option<T> {
    let mut spins = 0u32;
    loop {
        if let Some(v) = poll() {
            return Some(v);
        }
        spins = spins.wrapping_add(1);
        if !spins.is_multiple_of(16) {
            clock.pause();
            continue;
        }
        let now = clock.now_ns();
        if now >= deadline_ns || stop_requested() {
            return None;
        }
        if now >= spin_until_ns {
            clock.sleep_until_ns((now + nap_ns).min(deadline_ns), stop_requested);
        }
    }
}

#[cfg(test)]
mod wait_tests {
    //! The wait primitives on a manual clock: deadlines reached in manual time, spin then
    //! naps, a message taken at once; no wall-clock sleep.
    use super::*;

    const US: u64 = 1_000;

    #[test]
    fn poll_until_ends_at_its_deadline_in_polls_of_manual_time() {
        let clock = ManualClock::new(0, US);
        let mut polls = 0u64;
        let got: Option<()> = poll_until(&clock, 10_000 * US, false, || {
            polls += 1;
            None
        });
        assert_eq!(got, None);
        // 63 of every 64 polls pause one step; the deadline is checked on the 64th.
        let now = clock.now_ns();
        assert!((10_000 * US..10_000 * US + 64 * US).contains(&now), "{now}");
        assert_eq!(polls % 64, 0);
        let mut n = 0;
        assert_eq!(
            poll_until(&clock, 0, false, || {
                n += 1;
                (n == 3).then_some(n)
            }),
            Some(3),
            "a message is taken before any deadline check"
        );
    }

    #[test]
    fn poll_rt_spins_until_its_spin_time_then_naps_to_the_deadline() {
        let clock = ManualClock::new(0, US);
        let mut polls_at = Vec::new();
        let got: Option<()> = poll_rt(&clock, 100 * US, 1_000 * US, 50 * US, || {
            polls_at.push(clock.now_ns());
            None
        });
        assert_eq!(got, None);
        assert!(clock.now_ns() >= 1_000 * US);
        // After the spin the polls are a nap apart (plus the 15 pauses of a check period),
        // and the last nap ends at the deadline, not past it.
        let spun = polls_at.iter().filter(|&&t| t < 100 * US).count();
        assert!(spun >= 100, "{spun}");
        let napped = polls_at.len() - spun;
        assert!(
            napped < 16 * (900 / 50 + 2),
            "{napped} polls after the spin"
        );
        assert!(clock.now_ns() < 1_000 * US + 16 * US);
    }

    #[test]
    fn a_handshake_gives_up_at_its_deadline_and_takes_an_answer_at_once() {
        let clock = ManualClock::new(5_000, US);
        assert_eq!(handshake(&clock, 5_000 + 20_000 * US, || None::<()>), None);
        assert!(clock.now_ns() >= 5_000 + 20_000 * US);
        let before = clock.now_ns();
        assert_eq!(handshake(&clock, 0, || Some(7)), Some(7));
        assert_eq!(clock.now_ns(), before);
    }
}
