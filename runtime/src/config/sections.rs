//! The tables of a launch config that belong to the harness itself: `[run]`, `[timing]`,
//! `[ros2]`, `[cores]`. `[fsw]` and `[plant]` are the libraries' own config types.

use serde::{Deserialize, Serialize};

use super::check::{in_range, CheckError};

/// Which bus carries the frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    Iceoryx2,
    Ros2,
}

/// How the two processes are paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Frame k of the plant waits for the command answering sensor frame k; as fast as
    /// the machine allows; bit-identical for the same config.
    Lockstep,
    /// The plant runs against the wall clock, the FSW on an absolute-time periodic loop.
    Realtime,
}

/// The range of `run.lockstep_speedup_max` when it paces (0 is unpaced): from slow motion
/// to beyond what any machine flies unpaced (about 1,400x here over iceoryx2 alone).
pub const LOCKSTEP_SPEEDUP_MIN: f64 = 0.01;
pub const LOCKSTEP_SPEEDUP_MAX: f64 = 100_000.0;

/// Longest silence before a lockstep peer is declared lost (s): `run.peer_timeout_frames` x
/// `run.lockstep_frame_timeout_ms`.
pub const MAX_PEER_LOSS_S: f64 = 120.0;

/// `[run]`: what to fly and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    pub transport: Transport,
    pub mode: Mode,
    /// Simulated time to fly from release (s).
    pub duration_s: f64,
    /// Simulated time flown after the FSW commands cutoff (orbit insertion) before the run
    /// stops (s); the insertion state is the one at cutoff.
    pub coast_after_insertion_s: f64,
    /// The lowest perigee height (km above the equatorial radius) the state at cutoff may
    /// have for the flight's outcome to be `orbit`; below it the outcome is `suborbital`.
    /// Reporting only: the flight itself is the same whatever the floor.
    pub orbit_perigee_floor_km: f64,
    /// Frames of silence after which a peer is declared lost.
    pub peer_timeout_frames: u32,
    /// Lockstep only: wall-clock time that counts as one missed frame when the peer is
    /// silent (ms). Lockstep frames have no wall-clock length of their own.
    pub lockstep_frame_timeout_ms: f64,
    /// Lockstep only: the flight runs at most this many times faster than real time (the
    /// plant releases frames no sooner than `frame / lockstep_speedup_max` apart); 0: as
    /// fast as the machine allows. For watching a lockstep flight live with tools that
    /// cannot take an unpaced one's sample rate. The flight itself is the same, bit for bit.
    pub lockstep_speedup_max: f64,
    /// Each process publishes `Health` every this many frames (and on every state change).
    pub health_period_frames: u32,
    /// iceoryx2 file prefix of the run; empty: a unique one per run.
    pub prefix: String,
    /// Sim-time between two progress lines of the launcher (s).
    pub progress_period_s: f64,
    /// Wall-clock time the launcher waits for both processes to connect (s).
    pub connect_timeout_s: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            transport: Transport::Iceoryx2,
            mode: Mode::Lockstep,
            duration_s: 330.0,
            coast_after_insertion_s: 2.0,
            orbit_perigee_floor_km: 150.0,
            peer_timeout_frames: 3,
            lockstep_frame_timeout_ms: 500.0,
            lockstep_speedup_max: 0.0,
            health_period_frames: 10,
            prefix: String::new(),
            progress_period_s: 20.0,
            connect_timeout_s: 10.0,
        }
    }
}

impl RunConfig {
    pub fn check(&self) -> Result<(), CheckError> {
        in_range("run.duration_s", self.duration_s, 0.01, 2000.0, "s")?;
        in_range(
            "run.coast_after_insertion_s",
            self.coast_after_insertion_s,
            0.0,
            600.0,
            "s",
        )?;
        // From the ground (a perigee below 0 km is below the surface: suborbital whatever
        // the floor) to beyond any low orbit this vehicle flies.
        in_range(
            "run.orbit_perigee_floor_km",
            self.orbit_perigee_floor_km,
            0.0,
            2000.0,
            "km",
        )?;
        in_range(
            "run.peer_timeout_frames",
            self.peer_timeout_frames as f64,
            1.0,
            1000.0,
            "frames",
        )?;
        in_range(
            "run.lockstep_frame_timeout_ms",
            self.lockstep_frame_timeout_ms,
            1.0,
            60_000.0,
            "ms",
        )?;
        // Each key in range, the two together can still mean a launcher that waits for hours
        // before it stops a silent peer (1000 frames of 60 s): the time to declare a lockstep
        // peer lost stays within MAX_PEER_LOSS_S.
        let loss_s = self.peer_timeout_frames as f64 * self.lockstep_frame_timeout_ms * 1e-3;
        if loss_s > MAX_PEER_LOSS_S {
            return Err(CheckError::new(
                "run.peer_timeout_frames",
                format!(
                    "{} (x run.lockstep_frame_timeout_ms {} = {loss_s} s)",
                    self.peer_timeout_frames, self.lockstep_frame_timeout_ms
                ),
                &format!(
                    "peer_timeout_frames x lockstep_frame_timeout_ms at most {MAX_PEER_LOSS_S} s"
                ),
            ));
        }
        // run.lockstep_speedup_max: checked by ProcessTables::check, against the frame length.
        in_range(
            "run.health_period_frames",
            self.health_period_frames as f64,
            1.0,
            10_000.0,
            "frames",
        )?;
        in_range(
            "run.progress_period_s",
            self.progress_period_s,
            0.1,
            10_000.0,
            "s",
        )?;
        in_range(
            "run.connect_timeout_s",
            self.connect_timeout_s,
            0.1,
            600.0,
            "s",
        )?;
        if !self.prefix.is_empty() {
            zulu_bus::iox2::RunPrefix::new(&self.prefix)
                .map_err(|e| CheckError::new("run.prefix", &self.prefix, &e.to_string()))?;
        }
        Ok(())
    }
}

/// `[timing]`: real-time budgets (docs/timing.md). `zulu fly` on a real-time config fails when one
/// breaks, and says which and by how much.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingConfig {
    /// Largest allowed FSW compute time of one cycle (us).
    pub compute_budget_us: f64,
    /// Largest allowed 99.9th percentile of the release jitter (us).
    pub jitter_budget_us: f64,
    /// Commands allowed to reach the plant after the frame they were due for.
    pub allowed_deadline_misses: u64,
    /// FSW cycles allowed to end after their next release time.
    pub allowed_overruns: u64,
    /// The FSW is released this long before the plant's frame release (us) and polls for
    /// the sensor frame, so it answers within microseconds of the plant's publish.
    pub fsw_lead_us: f64,
    /// How long each side busy-spins waiting for its peer's message (us) before it polls
    /// with short sleeps instead (up to its deadline).
    pub poll_spin_us: f64,
    /// Test only: sim time at which one FSW cycle stalls (s); negative: never.
    pub inject_stall_at_s: f64,
    /// Test only: length of that stall (ms).
    pub inject_stall_ms: f64,
}

impl Default for TimingConfig {
    fn default() -> Self {
        Self {
            compute_budget_us: 500.0,
            jitter_budget_us: 2000.0,
            allowed_deadline_misses: 0,
            allowed_overruns: 0,
            fsw_lead_us: 200.0,
            poll_spin_us: 1000.0,
            inject_stall_at_s: -1.0,
            inject_stall_ms: 0.0,
        }
    }
}

impl TimingConfig {
    pub fn check(&self) -> Result<(), CheckError> {
        in_range(
            "timing.compute_budget_us",
            self.compute_budget_us,
            1.0,
            1e6,
            "us",
        )?;
        in_range(
            "timing.jitter_budget_us",
            self.jitter_budget_us,
            1.0,
            1e6,
            "us",
        )?;
        in_range(
            "timing.allowed_deadline_misses",
            self.allowed_deadline_misses as f64,
            0.0,
            1e9,
            "",
        )?;
        in_range(
            "timing.allowed_overruns",
            self.allowed_overruns as f64,
            0.0,
            1e9,
            "",
        )?;
        // The upper bound of `fsw_lead_us` also depends on the frame: see
        // `ProcessTables::check` (at most half a frame).
        in_range("timing.fsw_lead_us", self.fsw_lead_us, 0.0, 5000.0, "us")?;
        in_range("timing.poll_spin_us", self.poll_spin_us, 0.0, 10000.0, "us")?;
        in_range(
            "timing.inject_stall_at_s",
            self.inject_stall_at_s,
            -1.0,
            2000.0,
            "s (negative: never)",
        )?;
        in_range(
            "timing.inject_stall_ms",
            self.inject_stall_ms,
            0.0,
            1000.0,
            "ms",
        )?;
        Ok(())
    }
}

/// `[ros2]`: the DDS side (transport, monitoring, ground commands).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ros2Config {
    /// DDS domain id; -1: take `ROS_DOMAIN_ID` from the environment, else 0.
    pub domain_id: i32,
    /// Publish the iceoryx2 bus's telemetry, truth and health on ROS 2 (read-only monitor).
    pub monitor: bool,
    /// Accept ground commands on ROS 2 (`/zulu/ground_command`, docs/ros2.md). Off: the FSW
    /// does not subscribe, and nothing arriving on ROS 2 reaches it.
    pub ground_commands: bool,
    /// `/zulu/fsw_telemetry` rate (Hz of sim time), decimated from the frames.
    pub telemetry_rate_hz: f64,
    /// `/zulu/plant_truth` rate (Hz of sim time).
    pub truth_rate_hz: f64,
    /// `/zulu/imu` and `/zulu/nav/velocity_ned` rate (Hz of sim time).
    pub imu_rate_hz: f64,
    /// `/clock` rate (Hz of sim time).
    pub clock_rate_hz: f64,
    /// Before the flight, each process waits up to this long (wall clock, s) for every one of
    /// its monitoring topics to have a subscriber; 0: no wait.
    pub monitor_wait_s: f64,
    /// DDS Security keystore (made by `msgs/bus/security/make_keystore.sh`): each process
    /// joins ROS 2 as its enclave's authenticated identity, `<keystore>/enclaves/zulu/<node>`
    /// (docs/security.md). Needs the processes built with the zulu_bus feature
    /// `dds-security`; empty: plain DDS.
    pub keystore: String,
}

/// The slowest monitoring rate a `[ros2] *_rate_hz` key allows (Hz).
pub const MIN_MONITOR_RATE_HZ: f64 = 0.1;
/// The fastest (the highest frame rate `[fsw] rate_hz` allows: 400 Hz).
pub const MAX_MONITOR_RATE_HZ: f64 = 400.0;

impl Default for Ros2Config {
    fn default() -> Self {
        Self {
            domain_id: -1,
            monitor: false,
            ground_commands: false,
            // What a ROS 2 user expects: the IMU and the clock at the sensor (frame) rate,
            // telemetry and truth at a plotting rate that halves the DDS load of the two
            // largest messages.
            telemetry_rate_hz: 50.0,
            truth_rate_hz: 50.0,
            imu_rate_hz: 100.0,
            clock_rate_hz: 100.0,
            monitor_wait_s: 0.0,
            keystore: String::new(),
        }
    }
}

impl Ros2Config {
    pub fn check(&self) -> Result<(), CheckError> {
        in_range(
            "ros2.domain_id",
            self.domain_id as f64,
            -1.0,
            232.0,
            "(-1: ROS_DOMAIN_ID)",
        )?;
        self.check_rates()?;
        in_range(
            "ros2.monitor_wait_s",
            self.monitor_wait_s,
            0.0,
            60.0,
            "s (0: no wait)",
        )?;
        if !self.keystore.is_empty() {
            for node in ["plant", "fsw"] {
                let enclave = std::path::Path::new(&self.keystore)
                    .join("enclaves/zulu")
                    .join(node);
                if !enclave.is_dir() {
                    return Err(CheckError::new(
                        "ros2.keystore",
                        &self.keystore,
                        &format!(
                            "a keystore with an enclave per process ({} is missing: msgs/bus/security/make_keystore.sh makes it)",
                            enclave.display()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The monitoring rates (key, value): each is decimated from the frames, so none may be
    /// faster than the frame rate.
    pub fn rates(&self) -> [(&'static str, f64); 4] {
        [
            ("ros2.telemetry_rate_hz", self.telemetry_rate_hz),
            ("ros2.truth_rate_hz", self.truth_rate_hz),
            ("ros2.imu_rate_hz", self.imu_rate_hz),
            ("ros2.clock_rate_hz", self.clock_rate_hz),
        ]
    }

    /// Range checks of the rates. A rate above the run's frame rate publishes every frame
    /// (they are decimated from the frames), so the defaults stay valid at any `fsw.rate_hz`.
    pub fn check_rates(&self) -> Result<(), CheckError> {
        for (key, hz) in self.rates() {
            in_range(
                key,
                hz,
                MIN_MONITOR_RATE_HZ,
                MAX_MONITOR_RATE_HZ,
                "Hz (of sim time; above fsw.rate_hz: every frame)",
            )?;
        }
        Ok(())
    }
}

/// `[cores]`: where each process runs and how it is scheduled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoresConfig {
    /// CPU the FSW process is pinned to; -1: not pinned.
    pub fsw_core: i32,
    /// CPU the plant process is pinned to; -1: not pinned.
    pub plant_core: i32,
    /// Real-time mode: run the FSW loop under SCHED_FIFO (a warning when not permitted).
    pub sched_fifo: bool,
    /// SCHED_FIFO priority of the FSW loop.
    pub fifo_priority: i32,
    /// Real-time mode: lock the FSW's memory (mlockall) so no page fault hits the loop.
    pub mlockall: bool,
    /// Lockstep mode: the nice value of both processes (every thread). The two loops
    /// busy-poll and advance only while both are on a CPU; other processes of the same
    /// weight (builds) take time slices of milliseconds from them.
    pub lockstep_nice: i32,
}

impl Default for CoresConfig {
    fn default() -> Self {
        Self {
            fsw_core: 1,
            plant_core: 0,
            sched_fifo: true,
            fifo_priority: 80,
            mlockall: true,
            lockstep_nice: -10,
        }
    }
}

impl CoresConfig {
    pub fn check(&self) -> Result<(), CheckError> {
        let cpus = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1) as f64;
        in_range(
            "cores.fsw_core",
            self.fsw_core as f64,
            -1.0,
            cpus - 1.0,
            "(-1: not pinned)",
        )?;
        in_range(
            "cores.plant_core",
            self.plant_core as f64,
            -1.0,
            cpus - 1.0,
            "(-1: not pinned)",
        )?;
        in_range(
            "cores.fifo_priority",
            self.fifo_priority as f64,
            1.0,
            99.0,
            "",
        )?;
        in_range(
            "cores.lockstep_nice",
            self.lockstep_nice as f64,
            -20.0,
            19.0,
            "(nice value; 0: as started)",
        )?;
        Ok(())
    }
}

/// What `zulu fly` notes about the pacing before a flight (stderr; nothing is refused):
/// * an unpaced lockstep flight that publishes the ROS 2 monitoring topics (a ROS 2 bus, or
///   `[ros2] monitor`) publishes them at tens of thousands of samples a wall second, and a
///   live ROS 2 tool that falls behind loses samples for good (docs/ros2.md);
/// * `run.lockstep_speedup_max` does nothing in real time;
/// * a lockstep watchdog shorter than [`SHORT_WATCHDOG_S`] can fire on a loaded machine.
pub fn pacing_notes(run: &RunConfig, ros2: &Ros2Config) -> Vec<String> {
    let mut notes: Vec<String> = unpaced_watch_note(run, ros2).into_iter().collect();
    notes.extend(short_watchdog_note(run));
    if run.mode == Mode::Realtime && run.lockstep_speedup_max != 0.0 {
        notes.push(format!(
            "zulu: note: run.lockstep_speedup_max = {} is ignored: a real-time flight runs at \
             real time",
            run.lockstep_speedup_max
        ));
    }
    notes
}

/// A lockstep watchdog (`run.peer_timeout_frames` x `run.lockstep_frame_timeout_ms`) shorter
/// than this (s) is noted: a loaded or virtual machine can hold a process off its CPU that long
/// (tens of ms have been seen here), the peer then counts as lost and the FSW enters safe mode,
/// and the flight is no longer the same on every run. Allowed (a test of peer loss wants it),
/// never silent.
pub const SHORT_WATCHDOG_S: f64 = 0.25;

fn short_watchdog_note(run: &RunConfig) -> Option<String> {
    let watchdog_s = f64::from(run.peer_timeout_frames) * run.lockstep_frame_timeout_ms * 1e-3;
    (run.mode == Mode::Lockstep && watchdog_s < SHORT_WATCHDOG_S).then(|| {
        format!(
            "zulu: note: the lockstep watchdog run.peer_timeout_frames x \
             run.lockstep_frame_timeout_ms is {:.0} ms: a loaded machine can pause a process \
             that long, which its peer takes for a loss (safe mode), and the flight is then not \
             reproducible; the default is 1500 ms",
            watchdog_s * 1e3
        )
    })
}

fn unpaced_watch_note(run: &RunConfig, ros2: &Ros2Config) -> Option<String> {
    let monitored = run.transport == Transport::Ros2 || ros2.monitor;
    (run.mode == Mode::Lockstep && run.lockstep_speedup_max == 0.0 && monitored).then(|| {
        "zulu: note: an unpaced lockstep flight publishes its ROS 2 monitoring topics at \
         tens of thousands of samples a wall second; a live ROS 2 tool that falls behind loses samples \
         (flight.mcap holds them all). To watch it live, pace it: --set \
         run.lockstep_speedup_max=20 (the same flight; docs/ros2.md)"
            .to_string()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_lockstep_watchdog_is_noted_and_the_default_is_not() {
        let mut run = RunConfig::default();
        assert!(short_watchdog_note(&run).is_none());
        (run.peer_timeout_frames, run.lockstep_frame_timeout_ms) = (1, 20.0);
        assert!(short_watchdog_note(&run).unwrap().contains("is 20 ms"));
        run.mode = Mode::Realtime;
        assert!(
            short_watchdog_note(&run).is_none(),
            "real time uses the frame period"
        );
    }

    #[test]
    fn the_watch_note_is_for_unpaced_lockstep_flights_with_monitoring_topics() {
        let (mut run, mut ros2) = (RunConfig::default(), Ros2Config::default());
        assert!(
            unpaced_watch_note(&run, &ros2).is_none(),
            "iceoryx2, no monitor"
        );
        ros2.monitor = true;
        assert!(unpaced_watch_note(&run, &ros2)
            .unwrap()
            .contains("lockstep_speedup_max"));
        run.lockstep_speedup_max = 20.0;
        assert!(unpaced_watch_note(&run, &ros2).is_none(), "paced");
        (run.lockstep_speedup_max, ros2.monitor) = (0.0, false);
        run.transport = Transport::Ros2;
        assert!(
            unpaced_watch_note(&run, &ros2).is_some(),
            "a ROS 2 bus always monitors"
        );
        run.mode = Mode::Realtime;
        assert!(unpaced_watch_note(&run, &ros2).is_none(), "real time");
        assert!(pacing_notes(&run, &ros2).is_empty());
        run.lockstep_speedup_max = 20.0;
        let notes = pacing_notes(&run, &ros2);
        assert!(
            notes.len() == 1 && notes[0].contains("ignored"),
            "{notes:?}"
        );
    }
}
