//! The plant cycle and its wait strategies on a manual clock and the in-memory bus, the test
//! playing the FSW: held commands and deadline misses, a late answer, peer loss and recovery
//! in real time; the lockstep watchdog's re-offer of a frame; a model that refuses to step.
//! Time moves only by the waits' polls and sleeps: no wall-clock sleep, no timing assertion
//! that a loaded machine could break.

use std::path::PathBuf;

use zulu_bus::mem::{MemBus, MemNode, MemPublisher, MemSubscriber};
use zulu_bus::{BusNode, Publisher, Received, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, Health, NodeState, PlantTruth, SensorFrame, Time};
use zulu_plant::PlantError;
use zulu_runtime::config::{
    CoresConfig, Mode, ProcessTable, ProcessTables, Ros2Config, RunConfig, TimingConfig,
};
use zulu_runtime::{Clock, LoopConfig, ManualClock, Role};

use crate::cycle::PlantCycle;
use crate::run::{set_up, tear_down};
use crate::wait::{LockstepWait, PlantWait, RealtimeWait};
use crate::{PlantAppError, PlantModel};

const MS: u64 = 1_000_000;
/// Manual time one busy-poll costs.
const POLL_STEP_NS: u64 = 1_000;
const T0_NS: u64 = 1_000 * MS;

/// Counts frames; refuses to step frame `fail_at`.
#[derive(Default)]
struct Toy {
    k: u64,
    fail_at: Option<u64>,
}

impl PlantModel for Toy {
    fn time_s(&self) -> f64 {
        self.k as f64 * 0.01
    }
    fn sensors(&self) -> SensorFrame {
        SensorFrame {
            seq: self.k,
            stamp: Time::from_secs_f64(self.time_s()),
            ..Default::default()
        }
    }
    fn truth(&self) -> PlantTruth {
        PlantTruth {
            seq: self.k,
            stamp: Time::from_secs_f64(self.time_s()),
            ..Default::default()
        }
    }
    fn step_frame(&mut self, _cmd: &ActuatorCommand) -> Result<(), PlantError> {
        if Some(self.k) == self.fail_at {
            return Err(PlantError::NonFiniteState {
                t_s: self.time_s(),
                what: "test",
            });
        }
        self.k += 1;
        Ok(())
    }
}

/// The FSW's side of the bus.
struct Fsw {
    sensors: MemSubscriber<SensorFrame>,
    commands: MemPublisher<ActuatorCommand>,
    health: MemPublisher<Health>,
    plant_health: MemSubscriber<Health>,
}

impl Fsw {
    fn open(bus: &MemBus) -> Self {
        let mut node = bus.node();
        Self {
            sensors: node.subscriber(Topic::SensorFrame).unwrap(),
            commands: node.publisher(Topic::ActuatorCommand).unwrap(),
            health: node.publisher(Topic::FswHealth).unwrap(),
            plant_health: node.subscriber(Topic::PlantHealth).unwrap(),
        }
    }

    /// Answers every frame waiting; their numbers.
    fn answer_all(&mut self) -> Vec<u64> {
        let frames: Vec<SensorFrame> =
            std::iter::from_fn(|| self.sensors.try_recv().unwrap().and_then(Received::message))
                .collect();
        for f in &frames {
            self.commands.publish(&answer(f)).unwrap();
        }
        frames.iter().map(|f| f.seq).collect()
    }

    fn finished(&mut self) {
        self.health
            .publish(&Health {
                state: NodeState::Finished as u8,
                ..Default::default()
            })
            .unwrap();
    }

    fn plant_states(&mut self) -> Vec<u8> {
        std::iter::from_fn(|| {
            self.plant_health
                .try_recv()
                .unwrap()
                .and_then(Received::message)
        })
        .map(|h| h.state)
        .collect()
    }
}

fn answer(f: &SensorFrame) -> ActuatorCommand {
    ActuatorCommand {
        seq: f.seq,
        stamp: f.stamp,
        ..Default::default()
    }
}

/// A 100 Hz loop config; real time's epoch is `T0_NS + 1 ms` on the manual clock.
fn loop_config(mode: Mode) -> LoopConfig {
    let t = ProcessTables {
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
    LoopConfig::new(&t, Role::Plant, T0_NS + MS)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_plant_cycle_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cycle<'a>(
    bus: &MemBus,
    model: &'a mut Toy,
    lc: &'a LoopConfig,
    out: &std::path::Path,
    clock: &ManualClock,
) -> PlantCycle<'a, MemNode, Toy> {
    set_up(&mut bus.node(), model, lc, out, None, clock).unwrap()
}

/// One real-time frame: release, publish, `fsw` (the test) acts, the answer wait, the step.
fn rt_frame(
    c: &mut PlantCycle<'_, MemNode, Toy>,
    clock: &ManualClock,
    fsw: impl FnOnce(&ManualClock),
) -> Option<String> {
    let release_ns = RealtimeWait.release(c, clock);
    let sent = c.publish_frame(release_ns, clock).unwrap();
    fsw(clock);
    let answer = RealtimeWait.answer(c, &sent, clock).unwrap();
    c.step(&sent, answer, clock).unwrap()
}

#[test]
fn real_time_holds_the_command_past_its_due_time_loses_and_recovers_the_fsw() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut fsw = Fsw::open(&bus);
    let lc = loop_config(Mode::Realtime);
    let out = out_dir("realtime");
    let mut model = Toy::default();
    let mut c = cycle(&bus, &mut model, &lc, &out, &clock);

    // Frame 0: released at the epoch, answered, taken.
    rt_frame(&mut c, &clock, |_| assert_eq!(fsw.answer_all(), vec![0]));
    assert_eq!(c.stats.commands_accepted, 1);
    assert!(clock.now_ns() < lc.command_due_ns(0));

    // Frames 1-3 unanswered: each waits to its due time, holds and counts a miss; after
    // three frame lengths without an answer the FSW is lost (said in the heartbeat).
    for k in 1..=3u64 {
        rt_frame(&mut c, &clock, |_| {
            // The FSW sees the frame and does not answer.
            assert_eq!(
                fsw.sensors
                    .try_recv()
                    .unwrap()
                    .and_then(Received::message)
                    .map(|f| f.seq),
                Some(k)
            );
        });
        assert!(clock.now_ns() >= lc.command_due_ns(k));
        assert_eq!(c.watch.is_lost(), k == 3, "{k}");
    }
    assert_eq!((c.stats.held_frames, c.stats.deadline_misses), (3, 3));
    assert_eq!(
        fsw.plant_states().last(),
        Some(&(NodeState::PeerLost as u8))
    );

    // Frame 4's answer is on the bus, but the plant sees it only after the due time (it
    // was descheduled): too late all the same, held, counted as a miss and a late command.
    let release_ns = RealtimeWait.release(&c, &clock);
    let sent = c.publish_frame(release_ns, &clock).unwrap();
    assert_eq!(
        fsw.sensors
            .try_recv()
            .unwrap()
            .and_then(Received::message)
            .map(|f| f.seq),
        Some(4)
    );
    fsw.commands.publish(&answer(&sent.frame)).unwrap();
    let got = RealtimeWait.answer(&mut c, &sent, &clock).unwrap();
    assert!(got.is_some());
    clock.set(lc.command_due_ns(4) + 1);
    c.step(&sent, got, &clock).unwrap();
    assert_eq!((c.stats.late_commands, c.stats.held_frames), (1, 4));

    // Frame 5 (with the FSW's stale answers to frames 1-3 queued first: late, counted) on
    // time: taken, the FSW back.
    rt_frame(&mut c, &clock, |_| {
        for seq in 1..=3 {
            let f = SensorFrame {
                seq,
                stamp: Time::from_secs_f64(seq as f64 * 0.01),
                ..Default::default()
            };
            fsw.commands.publish(&answer(&f)).unwrap();
        }
        assert_eq!(fsw.answer_all(), vec![5]);
    });
    assert_eq!(c.stats.commands_accepted, 2);
    assert_eq!(c.stats.late_commands, 4);
    assert_eq!(c.watch.recoveries, 1);
    assert_eq!(fsw.plant_states().last(), Some(&(NodeState::Nominal as u8)));

    fsw.finished();
    let stats = tear_down(c, "test over".into(), &out, &clock).unwrap();
    assert_eq!(
        (stats.frames, stats.peer_timeouts, stats.peer_recoveries),
        (6, 1, 1)
    );
    assert_eq!(
        fsw.plant_states().last(),
        Some(&(NodeState::Finished as u8))
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn lockstep_offers_the_frame_again_to_a_silent_fsw_and_takes_the_late_answer() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut fsw = Fsw::open(&bus);
    let lc = loop_config(Mode::Lockstep);
    let out = out_dir("lockstep");
    let mut model = Toy::default();
    let mut c = cycle(&bus, &mut model, &lc, &out, &clock);
    let mut wait = LockstepWait::new(None);
    let release_ns = wait.release(&c, &clock);
    let sent = c.publish_frame(release_ns, &clock).unwrap();
    // The FSW (another thread here: the plant's wait does not return without an answer)
    // answers frame 0 only once it has been offered a second time.
    let t0 = clock.now_ns();
    let answer_got = std::thread::scope(|s| {
        let seen = s.spawn(|| {
            let mut copies = 0;
            // Bounded in manual time: a plant that never offers again fails the test.
            while copies < 2 && clock.now_ns() < t0 + 10_000 * MS {
                if let Some(f) = fsw.sensors.try_recv().unwrap().and_then(Received::message) {
                    assert_eq!(f, sent.frame);
                    copies += 1;
                }
                std::thread::yield_now();
            }
            if copies == 2 {
                fsw.commands.publish(&answer(&sent.frame)).unwrap();
            }
            copies
        });
        let got = wait.answer(&mut c, &sent, &clock).unwrap();
        assert_eq!(seen.join().unwrap(), 2);
        got
    });
    assert_eq!(answer_got, Some(answer(&sent.frame)));
    // Lost after three frame timeouts of silence; offered again on the tries after that.
    assert!(clock.now_ns() - t0 >= 3 * 50 * MS);
    assert_eq!(c.watch.timeouts, 1);
    assert!(c.watch.is_lost());
    assert_eq!(c.step(&sent, answer_got, &clock).unwrap(), None);
    assert_eq!((c.watch.recoveries, c.stats.commands_accepted), (1, 1));
    fsw.finished();
    let stats = tear_down(c, "test over".into(), &out, &clock).unwrap();
    assert_eq!((stats.frames, stats.held_frames), (1, 0));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_model_that_cannot_step_fails_the_run_with_its_error_and_frame() {
    let bus = MemBus::new(16);
    let clock = ManualClock::new(T0_NS, POLL_STEP_NS);
    let mut fsw = Fsw::open(&bus);
    let lc = loop_config(Mode::Realtime);
    let out = out_dir("step_error");
    let mut model = Toy {
        k: 0,
        fail_at: Some(0),
    };
    let mut c = cycle(&bus, &mut model, &lc, &out, &clock);
    let release_ns = RealtimeWait.release(&c, &clock);
    let sent = c.publish_frame(release_ns, &clock).unwrap();
    fsw.answer_all();
    let got = RealtimeWait.answer(&mut c, &sent, &clock).unwrap();
    let e = c.step(&sent, got, &clock).unwrap_err();
    assert!(
        matches!(
            e,
            PlantAppError::Step {
                frame: 0,
                source: PlantError::NonFiniteState { .. }
            }
        ),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(out);
}
