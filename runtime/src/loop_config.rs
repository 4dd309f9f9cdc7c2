//! The part of a launch config a process loop needs, in the units the loop works in.

use crate::config::{CoresConfig, Mode, ProcessTables, Ros2Config, RunConfig, Transport};

/// Which process a loop config is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Fsw,
    Plant,
}

impl Role {
    /// The process's name: its ROS 2 node is `/zulu/<name>`.
    pub fn node_name(self) -> &'static str {
        match self {
            Role::Fsw => "fsw",
            Role::Plant => "plant",
        }
    }
}

/// Loop parameters of one process.
#[derive(Debug, Clone)]
pub struct LoopConfig {
    pub mode: Mode,
    pub frame_dt_s: f64,
    pub frame_ns: u64,
    pub duration_s: f64,
    pub coast_after_insertion_s: f64,
    pub peer_timeout_frames: u32,
    /// Wall-clock length of one frame for the peer watchdog (ns).
    pub watchdog_frame_ns: u64,
    pub health_period_frames: u32,
    /// Lockstep: `run.lockstep_speedup_max` (0: unpaced; [`super::LockstepPace`]).
    pub lockstep_speedup_max: f64,
    /// Lockstep: paced frames are long enough for the waits to nap
    /// ([`super::poll_lockstep`], [`super::PACED_NAP_MIN_PERIOD_NS`]).
    pub lockstep_naps: bool,
    pub connect_timeout_ns: u64,
    /// CLOCK_MONOTONIC of frame 0's release (real time).
    pub epoch_ns: u64,
    /// The FSW is released this long before the plant's frame release and polls for the
    /// frame (real time, ns).
    pub fsw_lead_ns: u64,
    /// How long a real-time wait for the peer busy-spins before it naps between polls (ns).
    pub poll_spin_ns: u64,
    pub core: i32,
    /// A lockstep wait yields the CPU now and then ([`lockstep_yields`]): when the two loops
    /// may share one CPU, or when ROS 2 runs in the flight.
    pub lockstep_yield: bool,
    /// Lockstep: the nice value the process runs at ([`lockstep_nice`]; 0: as started).
    pub lockstep_nice: i32,
    pub sched_fifo: bool,
    pub fifo_priority: i32,
    pub mlockall: bool,
    pub progress_period_s: f64,
    pub inject_stall_at_s: f64,
    pub inject_stall_ns: u64,
    /// The loop publishes telemetry and truth on the bus itself (iceoryx2: zero-copy, cheap);
    /// false on a ROS 2 bus, where the process's ROS 2 side publishes them at their
    /// `[ros2]` rates, so the loop calls DDS only for control traffic.
    pub bus_monitoring: bool,
}

impl LoopConfig {
    pub fn new(cfg: &ProcessTables, role: Role, epoch_ns: u64) -> Self {
        let frame_dt_s = cfg.frame_dt_s();
        let frame_ns = (frame_dt_s * 1e9).round() as u64;
        let watchdog_frame_ns = match cfg.run.mode {
            Mode::Lockstep => (cfg.run.lockstep_frame_timeout_ms * 1e6) as u64,
            Mode::Realtime => frame_ns,
        };
        let epoch_ns = if epoch_ns == 0 {
            super::monotonic_ns() + 200_000_000
        } else {
            epoch_ns
        };
        let ros2 = ros2_in_run(&cfg.run, &cfg.ros2);
        let lockstep_speedup_max = match cfg.run.mode {
            Mode::Lockstep => cfg.run.lockstep_speedup_max,
            Mode::Realtime => 0.0,
        };
        Self {
            mode: cfg.run.mode,
            frame_dt_s,
            frame_ns,
            duration_s: cfg.run.duration_s,
            coast_after_insertion_s: cfg.run.coast_after_insertion_s,
            peer_timeout_frames: cfg.run.peer_timeout_frames,
            watchdog_frame_ns,
            health_period_frames: cfg.run.health_period_frames,
            lockstep_speedup_max,
            lockstep_naps: super::LockstepPace::new(frame_ns, lockstep_speedup_max)
                .is_some_and(|p| p.period_ns() >= super::PACED_NAP_MIN_PERIOD_NS),
            connect_timeout_ns: (cfg.run.connect_timeout_s * 1e9) as u64,
            epoch_ns,
            fsw_lead_ns: (cfg.timing.fsw_lead_us * 1e3) as u64,
            poll_spin_ns: (cfg.timing.poll_spin_us * 1e3) as u64,
            core: match role {
                Role::Fsw => cfg.cores.fsw_core,
                Role::Plant => cfg.cores.plant_core,
            },
            lockstep_yield: lockstep_yields(
                &cfg.cores,
                std::thread::available_parallelism().map_or(1, |n| n.get()),
                ros2,
            ),
            lockstep_nice: lockstep_nice(&cfg.cores, ros2),
            sched_fifo: cfg.cores.sched_fifo,
            fifo_priority: cfg.cores.fifo_priority,
            mlockall: cfg.cores.mlockall,
            progress_period_s: cfg.run.progress_period_s,
            inject_stall_at_s: cfg.timing.inject_stall_at_s,
            inject_stall_ns: (cfg.timing.inject_stall_ms * 1e6) as u64,
            bus_monitoring: cfg.run.transport != Transport::Ros2,
        }
    }
}

/// Whether the two loops may end up on one CPU: one CPU only, or both pinned to the same one.
/// Unpinned loops on two or more CPUs are spread by the scheduler's load balancing.
pub fn loops_may_share_cpu(cores: &CoresConfig, cpus: usize) -> bool {
    cpus < 2 || (cores.fsw_core >= 0 && cores.fsw_core == cores.plant_core)
}

/// Whether ROS 2 runs in the flight: the bus is ROS 2, or a process has a ROS 2 side beside
/// its iceoryx2 loop (`[ros2] monitor`, the FSW's `[ros2] ground_commands`). Then threads
/// other than the two loops carry the flight (the DDS threads that deliver every bus sample
/// on a ROS 2 bus, the ROS 2 sides) and other processes watch it (rclpy, ros2 tools, a
/// ground station), and the loops must leave them CPU time.
pub fn ros2_in_run(run: &RunConfig, ros2: &Ros2Config) -> bool {
    run.transport == Transport::Ros2 || ros2.monitor || ros2.ground_commands
}

/// Whether a lockstep wait yields the CPU every 64 polls. It must when the loops may share a
/// CPU (the peer runs only when this one lets it) and when ROS 2 runs in the flight (measured
/// on two cores: two loops spinning without a yield starved the DDS threads of a ROS 2-bus
/// flight until its reliable send window filled, and an rclpy monitor received only the
/// first 150-250 s of a 316 s flight). Otherwise never: a yield hands the CPU to any other
/// runnable thread for its whole time slice (see `poll_until`).
pub fn lockstep_yields(cores: &CoresConfig, cpus: usize, ros2_in_run: bool) -> bool {
    loops_may_share_cpu(cores, cpus) || ros2_in_run
}

/// The nice value a lockstep process runs at: `[cores] lockstep_nice`, except when ROS 2
/// runs in the flight (0: as started), for the threads and processes [`ros2_in_run`] names,
/// which run at the inherited nice and would get a tenth of the loops' weight at -10.
pub fn lockstep_nice(cores: &CoresConfig, ros2_in_run: bool) -> i32 {
    if ros2_in_run {
        0
    } else {
        cores.lockstep_nice
    }
}

impl LoopConfig {
    /// CLOCK_MONOTONIC of the plant's release of frame `seq` (real time): it publishes the
    /// frame's sensors then. Absolute, never accumulated: lateness does not drift.
    pub fn frame_release_ns(&self, seq: u64) -> u64 {
        self.epoch_ns + seq * self.frame_ns
    }

    /// When the command for frame `seq` is due back at the plant: the plant integrates then
    /// (5 % of the frame before the next release), holding the previous command if it has
    /// none. One definition for both processes: the plant counts a miss past it, the FSW
    /// counts a command it sends past it.
    pub fn command_due_ns(&self, seq: u64) -> u64 {
        self.frame_release_ns(seq) + self.frame_ns - self.frame_ns / 20
    }

    /// The FSW's release for frame `seq`: [`Self::fsw_lead_ns`] before the plant's.
    pub fn fsw_release_ns(&self, seq: u64) -> u64 {
        self.frame_release_ns(seq).saturating_sub(self.fsw_lead_ns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loops_share_a_cpu_only_on_one_cpu_or_when_pinned_together() {
        let cores = |fsw_core, plant_core| CoresConfig {
            fsw_core,
            plant_core,
            ..CoresConfig::default()
        };
        assert!(!loops_may_share_cpu(&cores(1, 0), 2), "the default layout");
        assert!(loops_may_share_cpu(&cores(0, 0), 2));
        assert!(loops_may_share_cpu(&cores(1, 0), 1), "one CPU");
        assert!(!loops_may_share_cpu(&cores(-1, -1), 2), "unpinned, spread");
        assert!(!loops_may_share_cpu(&cores(-1, 0), 4));
        assert!(loops_may_share_cpu(&cores(-1, -1), 1));
    }

    #[test]
    fn with_ros2_in_the_flight_the_loops_yield_and_keep_their_nice() {
        let run = |transport| RunConfig {
            transport,
            ..RunConfig::default()
        };
        let ros2 = |monitor, ground_commands| Ros2Config {
            monitor,
            ground_commands,
            ..Ros2Config::default()
        };
        let iox2 = run(Transport::Iceoryx2);
        assert!(
            !ros2_in_run(&iox2, &ros2(false, false)),
            "the embedded bus alone"
        );
        assert!(ros2_in_run(&iox2, &ros2(true, false)), "the ROS 2 monitor");
        assert!(ros2_in_run(&iox2, &ros2(false, true)), "a ground station");
        assert!(ros2_in_run(&run(Transport::Ros2), &ros2(false, false)));

        let spread = CoresConfig::default();
        assert!(!lockstep_yields(&spread, 2, false), "iceoryx2 alone spins");
        assert!(lockstep_yields(&spread, 2, true), "ROS 2: yields");
        assert_eq!(lockstep_nice(&spread, false), spread.lockstep_nice);
        assert_eq!(lockstep_nice(&spread, true), 0, "ROS 2: as started");
        assert_ne!(spread.lockstep_nice, 0, "the default is a raised priority");
    }
}
