//! The FSW cycle and its wait strategies on a manual clock and the in-memory bus, the test
//! playing the plant: peer loss and safe mode, recovery, a frame offered again, the plant's
//! Finished, and the real-time deadline, overrun and skipped-frame paths. Time moves only by
//! the waits' polls and sleeps and by the stand-in's compute time: no wall-clock sleep, no
//! timing assertion that a loaded machine could break.

use std::path::PathBuf;

use zulu_bus::mem::{MemBus, MemPublisher, MemSubscriber};
use zulu_bus::{BusNode, Publisher, Received, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FswTelemetry, Health, NodeState, SensorFrame, Time};
use zulu_runtime::config::{
    CoresConfig, Mode, ProcessTable, ProcessTables, Ros2Config, RunConfig, TimingConfig,
};
use zulu_runtime::{Clock, LoopConfig, ManualClock, Role};

use crate::cycle::{FswCycle, Wake};
use crate::run::{set_up, tear_down};
use crate::wait::{FswWait, LockstepWait, RealtimeWait};
use crate::FlightComputer;

const MS: u64 = 1_000_000;
/// Manual time one busy-poll costs.
const POLL_STEP_NS: u64 = 1_000;
const T0_NS: u64 = 1_000 * MS;

/// Accepts and echoes each frame (its telemetry says so, as the flight software's does: the
/// loop takes a frame's seq and stamp from there); its step costs `step_cost_ns` of the
/// manual clock.
struct Stub<'c> {
    clock: &'c ManualClock,
    step_cost_ns: u64,
    tlm: FswTelemetry,
    lost: u32,
    frameless: u32,
}

impl<'c> Stub<'c> {
    fn new(clock: &'c ManualClock) -> Self {
        Self {
            clock,
            step_cost_ns: 0,
            tlm: FswTelemetry::default(),
            lost: 0,
            frameless: 0,
        }
    }
}

impl FlightComputer for Stub<'_> {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        self.clock.advance(self.step_cost_ns);
        self.tlm.seq = frame.seq;
        self.tlm.stamp = frame.stamp;
        self.tlm.frames_accepted += 1;
        ActuatorCommand {
            seq: frame.seq,
            stamp: frame.stamp,
            ..Default::default()
        }
    }
    fn telemetry(&self) -> FswTelemetry {
        self.tlm
    }
    fn peer_lost(&mut self) {
        self.lost += 1;
    }
    fn step_without_frame(&mut self) {
        self.frameless += 1;
    }
}

/// The plant's side of the bus.
struct Plant {
    sensors: MemPublisher<SensorFrame>,
    health: MemPublisher<Health>,
    commands: MemSubscriber<ActuatorCommand>,
    fsw_health: MemSubscriber<Health>,
}

impl Plant {
    fn open(bus: &MemBus) -> Self {
        let mut node = bus.node();
        Self {
            sensors: node.publisher(Topic::SensorFrame).unwrap(),
            health: node.publisher(Topic::PlantHealth).unwrap(),
            commands: node.subscriber(Topic::ActuatorCommand).unwrap(),
            fsw_health: node.subscriber(Topic::FswHealth).unwrap(),
        }
    }

    fn send(&mut self, seq: u64) -> SensorFrame {
        let f = frame(seq);
        self.sensors.publish(&f).unwrap();
        f
    }

    fn answers(&mut self) -> Vec<u64> {
        std::iter::from_fn(|| {
            self.commands
                .try_recv()
                .unwrap()
                .and_then(Received::message)
        })
        .map(|c| c.seq)
        .collect()
    }

    fn fsw_states(&mut self) -> Vec<u8> {
        std::iter::from_fn(|| {
            self.fsw_health
                .try_recv()
                .unwrap()
                .and_then(Received::message)
        })
        .map(|h| h.state)
        .collect()
    }
}

fn frame(seq: u64) -> SensorFrame {
    SensorFrame {
        seq,
        stamp: Time::from_secs_f64(seq as f64 * 0.01),
        stage: 1,
        ..Default::default()
    }
}

/// A 100 Hz loop config; real time's epoch is `T0_NS + 1 ms` on the manual clock.
fn loop_config(mode: Mode, edit: impl FnOnce(&mut ProcessTables)) -> LoopConfig {
    let mut t = ProcessTables {
        process: ProcessTable {
            frame_rate_hz: 100.0,
        },
        run: RunConfig {
            mode,
            lockstep_frame_timeout_ms: 50.0,
            ..RunConfig::default()
        },
        timing: TimingConfig::default(),
        ros2: Ros2Config::default(),
        cores: CoresConfig {
            fsw_core: -1,
            plant_core: -1,
            sched_fifo: false,
            mlockall: false,
            ..CoresConfig::default()
        },
    };
    edit(&mut t);
    LoopConfig::new(&t, Role::Fsw, T0_NS + MS)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_fsw_cycle_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cycle<'a, 'c>(
    bus: &MemBus,
    fc: &'a mut Stub<'c>,
    lc: &'a LoopConfig,
    out: &std::path::Path,
    clock: &ManualClock,
) -> FswCycle<'a, zulu_bus::mem::MemNode, Stub<'c>> {
    set_up(&mut bus.node(), fc, lc, out, None, clock).unwrap()
}

#[test]
fn lockstep_a_silent_plant_means_safe_mode_after_the_timeout_frames_then_recovery() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut plant = Plant::open(&bus);
    let lc = loop_config(Mode::Lockstep, |_| {});
    assert_eq!((lc.watchdog_frame_ns, lc.peer_timeout_frames), (50 * MS, 3));
    let out = out_dir("silent");
    let mut fc = Stub::new(&clock);
    let mut c = cycle(&bus, &mut fc, &lc, &out, &clock);
    let t0 = clock.now_ns();
    for timeout in 1..=3u64 {
        let w = LockstepWait.wait(&mut c, &clock).unwrap();
        assert_eq!(w.wake, Wake::Timeout);
        assert_eq!(c.step(w, &clock).unwrap(), None);
        // Lost after three frame timeouts of silence, not before, said once.
        assert_eq!(
            c.stats.safe_mode_entries,
            u64::from(timeout == 3),
            "{timeout}"
        );
        // Each wait lasts its timeout, plus at most one deadline check's polls.
        let waited = clock.now_ns() - t0;
        assert!(waited >= timeout * 50 * MS, "{waited}");
        assert!(
            waited <= timeout * (50 * MS + 64 * POLL_STEP_NS),
            "{waited}"
        );
    }
    assert_eq!(c.fc.lost, 1, "FlightComputer::peer_lost once");
    assert_eq!(c.fc.frameless, 0, "lockstep never steps without a frame");
    assert_eq!(
        plant.fsw_states().last(),
        Some(&(NodeState::Safe as u8)),
        "the heartbeat says SAFE"
    );

    // The plant is back: frame 0 is stepped and answered at once.
    plant.send(0);
    let w = LockstepWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Frame(frame(0)));
    assert_eq!(c.step(w, &clock).unwrap(), None);
    assert_eq!(plant.answers(), vec![0]);
    assert_eq!((c.watch.recoveries, c.stats.frames_stepped), (1, 1));
    assert_eq!(plant.fsw_states().last(), Some(&(NodeState::Nominal as u8)));

    // Frame 0 again, bit for bit (the plant's watchdog): answered again, not stepped.
    plant.send(0);
    let w = LockstepWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Timeout, "the copy is no frame to step");
    c.step(w, &clock).unwrap();
    assert_eq!(plant.answers(), vec![0]);
    assert_eq!((c.stats.frames_reoffered, c.stats.frames_stepped), (1, 1));

    // The plant's Finished ends the loop (seen on an empty poll), and the FSW says Finished.
    plant
        .health
        .publish(&Health {
            state: NodeState::Finished as u8,
            ..Default::default()
        })
        .unwrap();
    let before = clock.now_ns();
    let w = LockstepWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::PlantFinished);
    assert!(
        clock.now_ns() - before < MS,
        "within the poll count, not a timeout"
    );
    let reason = c.step(w, &clock).unwrap().expect("the end");
    let stats = tear_down(c, reason, &out, &clock).unwrap();
    assert_eq!(stats.end_reason, "plant finished the flight");
    assert_eq!((stats.safe_mode_entries, stats.peer_timeouts), (1, 1));
    assert_eq!(stats.peer_recoveries, 1);
    assert_eq!(
        plant.fsw_states().last(),
        Some(&(NodeState::Finished as u8))
    );
    assert!(out.join(zulu_runtime::stats::FSW_STATS_FILE).exists());
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn real_time_deadlines_overruns_skipped_frames_and_peer_loss_on_a_manual_clock() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut plant = Plant::open(&bus);
    let lc = loop_config(Mode::Realtime, |_| {});
    assert_eq!((lc.frame_ns, lc.watchdog_frame_ns), (10 * MS, 10 * MS));
    let out = out_dir("realtime");
    let mut fc = Stub::new(&clock);
    let mut c = cycle(&bus, &mut fc, &lc, &out, &clock);

    // Frame 0 on time: released at the FSW's lead before the plant's release, answered.
    plant.send(0);
    let w = RealtimeWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Frame(frame(0)));
    assert_eq!(w.release_ns, lc.fsw_release_ns(0));
    assert_eq!(
        w.woke_ns,
        lc.fsw_release_ns(0),
        "a manual sleep wakes on time"
    );
    c.step(w, &clock).unwrap();
    assert_eq!(c.k, 1);
    assert_eq!((c.stats.deadline_misses, c.stats.overruns), (0, 0));

    // Frame 1 takes 25 ms to compute: its command is past due (a miss), the cycle overran
    // two releases, and release 2 gets no cycle of its own (counted).
    c.fc.step_cost_ns = 25 * MS;
    plant.send(1);
    let w = RealtimeWait.wait(&mut c, &clock).unwrap();
    c.step(w, &clock).unwrap();
    c.fc.step_cost_ns = 0;
    assert_eq!((c.stats.deadline_misses, c.stats.overruns), (1, 1));
    assert_eq!((c.k, c.stats.missed_releases), (3, 1));

    // Frames 2 and 3 queued at release 3: 2 is older than the cycle's frame, skipped.
    plant.send(2);
    plant.send(3);
    let w = RealtimeWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Frame(frame(3)));
    c.step(w, &clock).unwrap();
    assert_eq!(c.stats.frames_skipped, 1);
    assert_eq!(plant.answers(), vec![0, 1, 3]);

    // Then silence: each release waits up to its command's due time and steps without a
    // frame; three frame lengths after frame 3, safe mode.
    for k in 4..=6u64 {
        let w = RealtimeWait.wait(&mut c, &clock).unwrap();
        assert_eq!(w.wake, Wake::Timeout);
        assert!(clock.now_ns() >= lc.command_due_ns(k));
        c.step(w, &clock).unwrap();
        assert_eq!(c.stats.safe_mode_entries, u64::from(k == 6), "{k}");
    }
    assert_eq!((c.fc.frameless, c.fc.lost), (3, 1));
    assert_eq!(
        c.stats.deadline_misses, 1,
        "a cycle without a frame sends nothing late"
    );
    let stats = tear_down(c, "test over".into(), &out, &clock).unwrap();
    assert_eq!(stats.cycles, 6);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_receive_error_or_a_malformed_frame_is_counted_and_the_loop_goes_on() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut plant = Plant::open(&bus);
    let lc = loop_config(Mode::Lockstep, |_| {});
    let out = out_dir("bus_error");
    let mut fc = Stub::new(&clock);
    let mut c = cycle(&bus, &mut fc, &lc, &out, &clock);
    // A frame whose flag byte is 2 (no bool): refused by the wire check, counted by cause,
    // never stepped; the wait goes on to its frame timeout.
    let mut bad = frame(0);
    bad.engine_on[0] = zulu_msgs::Flag::from_byte(2);
    plant.sensors.publish(&bad).unwrap();
    let w = LockstepWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Timeout);
    assert_eq!(c.ep.sensor_rejects.counts().invalid_flag, 1);
    // A transport that fails every receive: counted, not fatal either.
    bus.break_topic(Topic::SensorFrame);
    let w = LockstepWait.wait(&mut c, &clock).unwrap();
    assert_eq!(w.wake, Wake::Timeout);
    assert!(c.ep.sensor_rejects.counts().receive_failed > 0);
    let stats = tear_down(c, "test over".into(), &out, &clock).unwrap();
    let sensor = &stats.bus_rejected[Topic::SensorFrame.name()];
    assert_eq!(sensor.invalid_flag, 1);
    assert!(sensor.receive_failed > 0);
    assert_eq!(stats.frames_stepped, 0);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn no_plant_on_the_bus_is_a_connect_timeout_in_manual_time() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let lc = loop_config(Mode::Lockstep, |t| t.run.connect_timeout_s = 0.5);
    let out = out_dir("no_plant");
    let mut fc = Stub::new(&clock);
    let e = set_up(&mut bus.node(), &mut fc, &lc, &out, None, &clock)
        .err()
        .expect("no plant");
    assert!(matches!(e, crate::FswAppError::NotConnected { .. }), "{e}");
    assert!(clock.now_ns() >= T0_NS + 500 * MS);
    let _ = std::fs::remove_dir_all(out);
}

/// The test stall holds the cycle (manual time here) once, at its frame.
#[cfg(feature = "fault-injection")]
#[test]
fn the_injected_stall_holds_the_cycle_once() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut plant = Plant::open(&bus);
    let lc = loop_config(Mode::Lockstep, |t| {
        t.timing.inject_stall_at_s = 0.01;
        t.timing.inject_stall_ms = 15.0;
    });
    let out = out_dir("stall");
    let mut fc = Stub::new(&clock);
    let mut c = cycle(&bus, &mut fc, &lc, &out, &clock);
    for seq in 0..3 {
        plant.send(seq);
        let w = LockstepWait.wait(&mut c, &clock).unwrap();
        let before = clock.now_ns();
        c.step(w, &clock).unwrap();
        let held = clock.now_ns() - before;
        assert_eq!(held >= 15 * MS, seq == 1, "frame {seq}: {held} ns");
    }
    let _ = std::fs::remove_dir_all(out);
}

/// A build without the test hooks refuses a config that asks for them.
#[cfg(not(feature = "fault-injection"))]
#[test]
fn without_fault_injection_a_stall_request_is_refused() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let _plant = Plant::open(&bus);
    let lc = loop_config(Mode::Lockstep, |t| {
        t.timing.inject_stall_at_s = 0.01;
        t.timing.inject_stall_ms = 15.0;
    });
    let out = out_dir("no_stall");
    let mut fc = Stub::new(&clock);
    let e = set_up(&mut bus.node(), &mut fc, &lc, &out, None, &clock)
        .err()
        .expect("refused");
    assert!(
        matches!(e, crate::FswAppError::FaultInjectionNotBuilt),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(out);
}
