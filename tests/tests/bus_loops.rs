//! The two process loops over iceoryx2, with stand-in models, in one test process: the
//! lockstep protocol, record completeness, determinism, command rejection and peer loss.
//! The real plant and FSW libraries fly through the same loops in the `zulu` end-to-end tests.

use std::any::Any;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use zulu_bus::iox2::{Iox2Node, Iox2Publisher, Iox2Subscriber, RunPrefix};
use zulu_bus::{BusError, BusMessage, BusNode, Publisher, Topic};
use zulu_fsw_app::{run_fsw, FlightComputer};
use zulu_harness::config::Mode;
use zulu_harness::table::Table;
use zulu_msgs::{ActuatorCommand, Flag, FswTelemetry, PlantTruth, SensorFrame, Time};
use zulu_plant_app::{run_plant, PlantError, PlantModel};
use zulu_runtime::LoopConfig;

/// The publishers a loop made on its node, by topic, for the test's stand-in model: a model
/// that sends malformed samples sends them through its own process's publisher (the one its
/// peer has pinned), as a faulty plant or FSW would. Another publisher's samples would be
/// dropped as foreign (`forged_samples_of_other_publishers_change_nothing_and_are_counted`).
#[derive(Clone, Default)]
struct Made(Rc<RefCell<Vec<(Topic, AnyPublisher)>>>);

/// An `Rc<RefCell<Iox2Publisher<M>>>` of some message type `M`.
type AnyPublisher = Rc<dyn Any>;

impl Made {
    /// The loop's publisher of `topic` (made when the loop started).
    fn publisher<M: BusMessage>(&self, topic: Topic) -> Rc<RefCell<Iox2Publisher<M>>> {
        let made = self.0.borrow();
        let (_, p) = made
            .iter()
            .find(|(t, _)| *t == topic)
            .expect("the loop made this publisher");
        p.clone()
            .downcast::<RefCell<Iox2Publisher<M>>>()
            .expect("the topic's message type")
    }
}

/// A publisher shared between the loop and [`Made`].
struct Shared<M: BusMessage>(Rc<RefCell<Iox2Publisher<M>>>);

impl<M: BusMessage> Publisher<M> for Shared<M> {
    fn publish(&mut self, msg: &M) -> Result<(), BusError> {
        self.0.borrow_mut().publish(msg)
    }
    fn subscriber_count(&self) -> usize {
        self.0.borrow().subscriber_count()
    }
}

/// An iceoryx2 node whose publishers the test's model can use too (see [`Made`]).
struct SharingNode {
    node: Iox2Node,
    made: Made,
}

impl SharingNode {
    fn open(prefix: &RunPrefix, name: &str) -> Self {
        Self {
            node: Iox2Node::open(prefix, name).unwrap(),
            made: Made::default(),
        }
    }
}

impl BusNode for SharingNode {
    type Pub<M: BusMessage> = Shared<M>;
    type Sub<M: BusMessage> = Iox2Subscriber<M>;
    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Shared<M>, BusError> {
        let p = Rc::new(RefCell::new(self.node.publisher::<M>(topic)?));
        self.made
            .0
            .borrow_mut()
            .push((topic, p.clone() as Rc<dyn Any>));
        Ok(Shared(p))
    }
    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Iox2Subscriber<M>, BusError> {
        self.node.subscriber(topic)
    }
}

/// A point mass that climbs with the commanded pitch gimbal (a deterministic stand-in).
struct ToyPlant {
    k: u64,
    dt: f64,
    alt_ft: f64,
    vel_ft_s: f64,
}

impl PlantModel for ToyPlant {
    fn time_s(&self) -> f64 {
        self.k as f64 * self.dt
    }
    fn sensors(&self) -> SensorFrame {
        SensorFrame {
            seq: self.k,
            stamp: Time::from_secs_f64(self.time_s()),
            nav_alt_ft: self.alt_ft,
            gyro_rate_rad_s: [0.0, self.vel_ft_s * 1e-4, 0.0],
            stage: 1,
            ..Default::default()
        }
    }
    fn truth(&self) -> PlantTruth {
        PlantTruth {
            seq: self.k,
            stamp: Time::from_secs_f64(self.time_s()),
            alt_ft: self.alt_ft,
            vel_ft_s: self.vel_ft_s,
            ..Default::default()
        }
    }
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        self.vel_ft_s += (30.0 - 100.0 * cmd.gimbal_pitch_cmd_rad[0]) * self.dt;
        self.alt_ft += self.vel_ft_s * self.dt;
        self.k += 1;
        Ok(())
    }
}

/// Answers each frame; optionally sends one malformed command of each kind first.
struct EchoFsw {
    tlm: FswTelemetry,
    faults_at: Option<u64>,
    lost: u32,
}

impl EchoFsw {
    fn answer(frame: &SensorFrame) -> ActuatorCommand {
        ActuatorCommand {
            seq: frame.seq,
            stamp: frame.stamp,
            gimbal_pitch_cmd_rad: [0.01 * (frame.nav_alt_ft * 1e-3).sin(), 0.0, 0.0],
            phase: 2,
            ..Default::default()
        }
    }
}

impl FlightComputer for EchoFsw {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        self.tlm.seq = frame.seq;
        self.tlm.frames_accepted += 1;
        Self::answer(frame)
    }
    fn telemetry(&self) -> FswTelemetry {
        self.tlm
    }
    fn peer_lost(&mut self) {
        self.lost += 1;
        self.tlm.safe_mode = Flag::TRUE;
    }
}

fn loop_config(frames: u64) -> LoopConfig {
    loop_config_with(frames, &[])
}

/// As [`loop_config`], with `--set` overrides.
fn loop_config_with(frames: u64, sets: &[String]) -> LoopConfig {
    let cfg: zulu_harness::config::LaunchConfig<TestFsw, TestPlant> = zulu_harness::config::LaunchConfig::parse(
        &format!("[run]\nduration_s = {}\nlockstep_frame_timeout_ms = 50\n[cores]\nfsw_core = -1\nplant_core = -1\n", frames as f64 * 0.01),
        Path::new("bus_loops.toml"),
        sets,
    )
    .expect("test config");
    LoopConfig::new(&cfg.process_tables(), zulu_runtime::Role::Plant, 0)
}

#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TestFsw {}
impl zulu_harness::config::Section for TestFsw {
    const TABLE: &'static str = "fsw";
    fn check(&self) -> Result<(), zulu_harness::config::CheckError> {
        Ok(())
    }
}
impl zulu_harness::config::FswSection for TestFsw {
    fn rate_hz(&self) -> f64 {
        100.0
    }
}
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TestPlant {}
impl zulu_harness::config::Section for TestPlant {
    const TABLE: &'static str = "plant";
    fn check(&self) -> Result<(), zulu_harness::config::CheckError> {
        Ok(())
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_bus_loops_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A flight computer that sends malformed commands for frame `at` before the good one,
/// through the FSW's own command publisher.
struct FaultyFsw(EchoFsw, Made);

impl FlightComputer for FaultyFsw {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        if Some(frame.seq) == self.0.faults_at {
            let good = EchoFsw::answer(frame);
            let p = self.1.publisher::<ActuatorCommand>(Topic::ActuatorCommand);
            let mut nan = good;
            nan.gimbal_yaw_cmd_rad[1] = f64::NAN;
            let mut range = good;
            range.rcs_throttle[0] = 3.0;
            let mut old = good;
            old.seq -= 1;
            old.stamp = Time::from_secs_f64((frame.seq - 1) as f64 * 0.01);
            let mut stale = good;
            stale.stamp = Time::from_secs_f64(999.0);
            for bad in [nan, range, old, stale] {
                p.borrow_mut().publish(&bad).unwrap();
            }
        }
        self.0.step(frame)
    }
    fn telemetry(&self) -> FswTelemetry {
        self.0.telemetry()
    }
    fn peer_lost(&mut self) {
        self.0.peer_lost()
    }
}

fn fly(
    name: &str,
    frames: u64,
    faults_at: Option<u64>,
) -> (PathBuf, zulu_plant_app::PlantStats, zulu_fsw_app::FswStats) {
    fly_with(name, loop_config(frames), faults_at)
}

fn fly_with(
    name: &str,
    lc: LoopConfig,
    faults_at: Option<u64>,
) -> (PathBuf, zulu_plant_app::PlantStats, zulu_fsw_app::FswStats) {
    fly_computer(name, lc, move |made| {
        FaultyFsw(
            EchoFsw {
                tlm: FswTelemetry::default(),
                faults_at,
                lost: 0,
            },
            made,
        )
    })
}

/// Flies the FSW loop with the flight computer `make` builds (given the FSW node's
/// publishers) against [`ToyPlant`]; the records converted to CSV as `zulu fly` does.
fn fly_computer<F: FlightComputer>(
    name: &str,
    lc: LoopConfig,
    make: impl FnOnce(Made) -> F + Send + 'static,
) -> (PathBuf, zulu_plant_app::PlantStats, zulu_fsw_app::FswStats) {
    let toy = ToyPlant {
        k: 0,
        dt: 0.01,
        alt_ft: 1000.0,
        vel_ft_s: 0.0,
    };
    fly_models(name, lc, make, |_| toy)
}

/// Flies the FSW loop with the flight computer `make_fc` builds against the plant model
/// `make_plant` builds (each given its node's publishers).
fn fly_models<F: FlightComputer, P: PlantModel>(
    name: &str,
    lc: LoopConfig,
    make_fc: impl FnOnce(Made) -> F + Send + 'static,
    make_plant: impl FnOnce(Made) -> P,
) -> (PathBuf, zulu_plant_app::PlantStats, zulu_fsw_app::FswStats) {
    let prefix = RunPrefix::unique();
    let out = out_dir(name);
    let (p2, o2, lc2) = (prefix.clone(), out.clone(), lc.clone());
    let fsw = std::thread::spawn(move || {
        let mut node = SharingNode::open(&p2, "fsw");
        let mut fc = make_fc(node.made.clone());
        run_fsw(&mut node, &mut fc, &lc2, &o2).unwrap()
    });
    let mut node = SharingNode::open(&prefix, "plant");
    let mut plant = make_plant(node.made.clone());
    let ps = run_plant(&mut node, &mut plant, &lc, &out).unwrap();
    let fs = fsw.join().unwrap();
    drop(node);
    prefix.remove_files();
    // The processes record binary messages; `zulu fly` makes the CSVs, as here.
    zulu_harness::record_csv::convert_run_records(&out).unwrap();
    (out, ps, fs)
}

#[test]
fn lockstep_answers_every_frame_records_every_frame_and_repeats_bit_for_bit() {
    assert_eq!(loop_config(1).mode, Mode::Lockstep);
    let (a, ps, fs) = fly("a", 2000, None);
    assert_eq!(ps.frames, 2000);
    assert_eq!(
        ps.commands_accepted, 2000,
        "every frame answered in lockstep"
    );
    assert_eq!((ps.held_frames, ps.rejected_total), (0, 0));
    assert_eq!(fs.frames_stepped, 2000);
    assert_eq!(fs.safe_mode_entries, 0);
    assert_eq!(fs.end_reason, "plant finished the flight");
    let truth = Table::read(&a.join("plant_truth.csv")).unwrap();
    let rec = Table::read(&a.join("fsw_record.csv")).unwrap();
    let seq = truth.col("seq").unwrap();
    assert_eq!(
        truth.rows.iter().map(|r| r[seq] as u64).collect::<Vec<_>>(),
        (0..2000).collect::<Vec<_>>()
    );
    let cseq = rec.col("command.seq").unwrap();
    assert_eq!(
        rec.rows.iter().map(|r| r[cseq] as u64).collect::<Vec<_>>(),
        (0..2000).collect::<Vec<_>>()
    );

    let (b, _, _) = fly("b", 2000, None);
    let ta = std::fs::read(a.join("plant_truth.csv")).unwrap();
    let tb = std::fs::read(b.join("plant_truth.csv")).unwrap();
    assert!(ta == tb, "two lockstep runs gave different truth records");
    let alt = truth.col("alt_ft").unwrap();
    assert!(
        truth.rows[1999][alt] > 1000.0 + 1.0,
        "the stand-in plant must move for this test to mean anything"
    );
}

#[test]
fn the_plants_finished_ends_the_fsw_loop_with_a_heartbeat_every_frame() {
    // The lockstep FSW looks at the plant's heartbeats on every 64th empty poll of the sensor
    // frames only: with one heartbeat per frame (more than it drains some frames) the
    // Finished after the last frame must still end its loop, without a peer loss.
    let lc = loop_config_with(500, &["run.health_period_frames=1".to_string()]);
    assert_eq!(lc.health_period_frames, 1);
    let (_, ps, fs) = fly_with("hb_every_frame", lc, None);
    assert_eq!(ps.frames, 500);
    assert_eq!(fs.frames_stepped, 500);
    assert_eq!(fs.end_reason, "plant finished the flight");
    assert_eq!((fs.safe_mode_entries, fs.peer_timeouts), (0, 0));
    assert_eq!(ps.peer_timeouts, 0);
}

#[test]
fn malformed_commands_are_rejected_by_cause_and_the_good_answer_still_taken() {
    let (_, ps, _) = fly("faults", 300, Some(100));
    assert_eq!(ps.commands_accepted, 300);
    assert_eq!(ps.rejected.non_finite, 1);
    assert_eq!(ps.rejected.out_of_range, 1);
    assert_eq!(ps.rejected.duplicate, 1, "the answer to frame 99 again");
    assert_eq!(ps.rejected.stale, 1);
    assert_eq!(ps.rejected_total, 4);
    assert_eq!(ps.held_frames, 0);
}

#[test]
fn a_silent_plant_puts_the_fsw_in_safe_mode() {
    // The plant side opens the bus and connects, then never sends a frame.
    let prefix = RunPrefix::unique();
    let out = out_dir("silent");
    let lc = loop_config(100);
    let (p2, o2, lc2) = (prefix.clone(), out.clone(), lc.clone());
    let fsw = std::thread::spawn(move || {
        let mut node = Iox2Node::open(&p2, "fsw").unwrap();
        let mut fc = EchoFsw {
            tlm: FswTelemetry::default(),
            faults_at: None,
            lost: 0,
        };
        let t0 = std::time::Instant::now();
        // The loop ends when the stand-in plant says Finished, below.
        let stats = run_fsw(&mut node, &mut fc, &lc2, &o2).unwrap();
        (stats, fc.lost, t0.elapsed())
    });
    use zulu_bus::{BusNode, Publisher, Subscriber};
    let mut node = Iox2Node::open(&prefix, "plant").unwrap();
    let sensors = node
        .publisher::<SensorFrame>(zulu_bus::Topic::SensorFrame)
        .unwrap();
    let cmds = node
        .subscriber::<ActuatorCommand>(zulu_bus::Topic::ActuatorCommand)
        .unwrap();
    let mut health = node
        .publisher::<zulu_msgs::Health>(zulu_bus::Topic::PlantHealth)
        .unwrap();
    while sensors.subscriber_count() == 0 || cmds.publisher_count() == 0 {
        std::thread::yield_now();
    }
    // 3 frames x 50 ms of lockstep timeout, then margin.
    std::thread::sleep(std::time::Duration::from_millis(400));
    let finished = zulu_msgs::Health {
        state: zulu_msgs::NodeState::Finished as u8,
        ..Default::default()
    };
    health.publish(&finished).unwrap();
    let (stats, lost, elapsed) = fsw.join().unwrap();
    assert_eq!(stats.safe_mode_entries, 1);
    assert_eq!(lost, 1, "FlightComputer::peer_lost called once");
    assert_eq!(stats.frames_stepped, 0);
    assert!(elapsed.as_millis() >= 150, "not before 3 frame timeouts");
    drop((sensors, cmds, health, node));
    prefix.remove_files();
}

/// The real flight software as the FSW loop's flight computer.
struct Real(zulu_fsw::FlightSoftware);

impl Real {
    fn new() -> Self {
        let params = zulu_fsw::FswParams::embedded().unwrap();
        Self(zulu_fsw::FlightSoftware::new(params, zulu_fsw::FswConfig::default()).unwrap())
    }
}

impl FlightComputer for Real {
    fn step(&mut self, f: &SensorFrame) -> ActuatorCommand {
        self.0.step(f)
    }
    fn telemetry(&self) -> FswTelemetry {
        self.0.telemetry()
    }
    fn peer_lost(&mut self) {}
}

/// A plant that sends, around frame 50, a NaN frame, a duplicate (frame 50's seq with other
/// values) and an out-of-order frame (each answered by the FSW and refused by the plant
/// loop), and frame 50 again bit for bit (a watchdog's re-offer: not stepped, answered again
/// with frame 50's command, which the plant passes over), through its own sensor publisher.
struct Injector {
    toy: ToyPlant,
    made: Made,
}

impl PlantModel for Injector {
    fn time_s(&self) -> f64 {
        self.toy.time_s()
    }
    fn sensors(&self) -> SensorFrame {
        self.toy.sensors()
    }
    fn truth(&self) -> PlantTruth {
        self.toy.truth()
    }
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        if self.toy.k == 50 {
            let last = self.toy.sensors();
            let mut nan = last;
            nan.seq += 1;
            nan.stamp = Time::from_secs_f64((last.seq + 1) as f64 * 0.01);
            nan.gyro_rate_rad_s[1] = f64::NAN;
            let mut dup = last;
            dup.nav_alt_ft += 1.0;
            let mut old = last;
            old.seq -= 2;
            old.stamp = Time::from_secs_f64((last.seq - 2) as f64 * 0.01);
            // Bytes that are no frame, from the pinned peer itself: a flag byte of 2
            // (`engine_on[1]`, byte 201) and a non-zero padding byte (204): refused by the
            // bus, counted by cause, never stepped.
            let mut flag_two = nan;
            zerocopy::IntoBytes::as_mut_bytes(&mut flag_two)[201] = 2;
            let mut padded = nan;
            zerocopy::IntoBytes::as_mut_bytes(&mut padded)[204] = 0x5a;
            let p = self.made.publisher::<SensorFrame>(Topic::SensorFrame);
            for bad in [last, nan, dup, old, flag_two, padded] {
                p.borrow_mut().publish(&bad).unwrap();
            }
        }
        self.toy.step_frame(cmd)
    }
}

/// The real flight software behind the FSW loop: malformed sensor frames are rejected and
/// counted by the FSW (its telemetry, recorded; bytes that are no frame by the bus, by cause),
/// while the plant side counts the answers it refuses.
#[test]
fn the_real_fsw_rejects_and_counts_malformed_sensor_frames() {
    let toy = ToyPlant {
        k: 0,
        dt: 0.01,
        alt_ft: 43_000.0,
        vel_ft_s: 0.0,
    };
    let (out, ps, fs) = fly_models(
        "real_fsw",
        loop_config(200),
        |_| Real::new(),
        |made| Injector { toy, made },
    );
    assert_eq!(
        fs.frames_reoffered, 1,
        "frame 50 again, bit for bit: not stepped"
    );
    let rec = Table::read(&out.join("fsw_record.csv")).unwrap();
    let last = rec.rows.last().unwrap();
    let get = |c: &str| last[rec.col(c).unwrap()] as u64;
    assert_eq!(get("telemetry.rejected_non_finite"), 1);
    assert_eq!(get("telemetry.rejected_duplicate"), 1);
    assert_eq!(get("telemetry.rejected_out_of_order"), 1);
    // The FSW answered each bad frame; the plant refused those answers, and passed over
    // frame 50's answer sent again.
    assert_eq!(ps.answers_repeated, 1);
    assert_eq!(ps.commands_accepted, 200);
    assert!(ps.rejected_total >= 3, "{:?}", ps.rejected);
    assert_eq!(fs.foreign_samples, Default::default(), "all from the plant");
    let sensor = &fs.bus_rejected["sensor_frame"];
    assert_eq!(
        (sensor.invalid_flag, sensor.non_zero_padding),
        (1, 1),
        "{sensor:?}"
    );
    assert_eq!(fs.bus_rejected_total, 2);
    let _ = std::fs::remove_dir_all(out);
}

/// Answers frame `at` out of range (a command the plant refuses) the first `refused_steps`
/// times it steps it, as the real FSW repeats its last command for a duplicate until its
/// bad cycles put it in safe mode, and as [`EchoFsw`] otherwise.
struct Refused {
    echo: EchoFsw,
    at: u64,
    refused_steps: u32,
    steps_at: u32,
}

impl FlightComputer for Refused {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        let mut cmd = self.echo.step(frame);
        if frame.seq == self.at {
            self.steps_at += 1;
            if self.steps_at <= self.refused_steps {
                cmd.gimbal_pitch_cmd_rad[0] = 1.0; // rad: beyond what the plant takes
            }
        }
        cmd
    }
    fn telemetry(&self) -> FswTelemetry {
        self.echo.telemetry()
    }
    fn peer_lost(&mut self) {
        self.echo.peer_lost()
    }
}

#[test]
fn a_refused_answer_is_sent_again_a_bounded_number_of_times_then_the_frame_is_stepped() {
    // The plant refuses the answers to frame 40 and offers frame 40 again on each watchdog
    // try. The FSW answers the copies again with the same command (refused each time) up to
    // ANSWERS_AGAIN_MAX, then steps every further copy: here the second step is refused too
    // and the third answered well, so the lockstep flight ends instead of offering and
    // refusing forever (the bound is per frame: stepping a copy does not renew it).
    let done = hang_guard("a_refused_answer_is_sent_again", 120);
    let sets = [
        "run.lockstep_frame_timeout_ms=20".to_string(),
        "run.peer_timeout_frames=1".to_string(),
    ];
    let lc = loop_config_with(100, &sets);
    let (out, ps, fs) = fly_computer("refused", lc, |_| Refused {
        echo: EchoFsw {
            tlm: FswTelemetry::default(),
            faults_at: None,
            lost: 0,
        },
        at: 40,
        refused_steps: 2,
        steps_at: 0,
    });
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    let again = u64::from(zulu_fsw_app::ANSWERS_AGAIN_MAX);
    // The first answer, each answer again, and the second step's: all refused (the plant
    // offers one copy per watchdog try, so none is lost to a full buffer).
    assert_eq!(ps.rejected.out_of_range, 1 + again + 1, "{:?}", ps.rejected);
    // At least those; a try that timed out on a descheduled FSW adds copies of other frames.
    assert!(fs.frames_reoffered >= again, "{fs:?}");
    assert_eq!((ps.frames, ps.commands_accepted), (100, 100));
    assert!(ps.peer_timeouts >= 1, "{ps:?}");
    let _ = std::fs::remove_dir_all(out);
}

/// Ends the test process, saying why, if `done` is not set within `secs`: a lockstep loop
/// that never ends would otherwise hang the test run instead of failing it.
fn hang_guard(test: &'static str, secs: u64) -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = done.clone();
    std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(secs));
        if !flag.load(std::sync::atomic::Ordering::Relaxed) {
            eprintln!("{test}: still flying after {secs} s: the lockstep flight hangs");
            std::process::exit(101);
        }
    });
    done
}

/// The forgers' iceoryx2 nodes and publishers, kept open from the frame they first sent
/// until the flight ends.
struct Forgers {
    _nodes: Vec<Iox2Node>,
    frames: Iox2Publisher<SensorFrame>,
    plant_health: Iox2Publisher<zulu_msgs::Health>,
    commands: Iox2Publisher<ActuatorCommand>,
    fsw_health: Iox2Publisher<zulu_msgs::Health>,
}

/// Forged samples sent once, at frame `FORGE_AT` of a running lockstep flight.
const FORGE_AT: u64 = 100;
const FORGED_FRAMES: u64 = 10;
const FORGED_COMMANDS: u64 = 5;

/// [`ToyPlant`], with forgers in the same test process: at frame [`FORGE_AT`] two other nodes,
/// named "plant" and "fsw" like the genuine ones, open publishers on the run's bus and send
/// what would change or end the flight if it were obeyed: sensor frames numbered ahead of
/// the plant's (they arrive before the genuine ones, with another altitude), the plant's
/// `Health { state: FINISHED }` to the FSW, the FSW's to the plant, and actuator commands for
/// the next frames with `cutoff` and a full pitch gimbal.
struct ForgedPlant {
    toy: ToyPlant,
    prefix: RunPrefix,
    forgers: Option<Forgers>,
}

impl PlantModel for ForgedPlant {
    fn time_s(&self) -> f64 {
        self.toy.time_s()
    }
    fn sensors(&self) -> SensorFrame {
        self.toy.sensors()
    }
    fn truth(&self) -> PlantTruth {
        self.toy.truth()
    }
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        if self.toy.k == FORGE_AT {
            let mut plant = Iox2Node::open(&self.prefix, "plant").unwrap();
            let mut fsw = Iox2Node::open(&self.prefix, "fsw").unwrap();
            let mut f = Forgers {
                frames: plant.publisher(Topic::SensorFrame).unwrap(),
                plant_health: plant.publisher(Topic::PlantHealth).unwrap(),
                commands: fsw.publisher(Topic::ActuatorCommand).unwrap(),
                fsw_health: fsw.publisher(Topic::FswHealth).unwrap(),
                _nodes: vec![plant, fsw],
            };
            let finished = zulu_msgs::Health {
                state: zulu_msgs::NodeState::Finished as u8,
                ..Default::default()
            };
            for i in 1..=FORGED_FRAMES {
                let mut frame = self.toy.sensors();
                frame.seq += i;
                frame.stamp = Time::from_secs_f64(frame.seq as f64 * self.toy.dt);
                frame.nav_alt_ft += 5_000.0;
                f.frames.publish(&frame).unwrap();
            }
            f.plant_health.publish(&finished).unwrap();
            f.fsw_health.publish(&finished).unwrap();
            for i in 1..=FORGED_COMMANDS {
                let seq = self.toy.k + i;
                f.commands
                    .publish(&ActuatorCommand {
                        seq,
                        stamp: Time::from_secs_f64(seq as f64 * self.toy.dt),
                        gimbal_pitch_cmd_rad: [0.1, 0.0, 0.0],
                        cutoff: Flag::TRUE,
                        phase: 5,
                        ..Default::default()
                    })
                    .unwrap();
            }
            self.forgers = Some(f);
        }
        self.toy.step_frame(cmd)
    }
}

/// Forged samples from other publishers in the same process, sent into a running lockstep
/// flight, are never obeyed: the records are byte-identical to the untouched flight's, the
/// flight ends as it does, and every forged sample is counted as foreign, per topic.
#[test]
fn forged_samples_of_other_publishers_change_nothing_and_are_counted() {
    // An obeyed forged FINISHED would end the FSW and leave the lockstep plant waiting.
    let done = hang_guard("forged_samples_of_other_publishers", 120);
    let frames = 400;
    let (calm, calm_ps, calm_fs) = fly("forged_calm", frames, None);
    let prefix = RunPrefix::unique();
    let out = out_dir("forged");
    let lc = loop_config(frames);
    let (p2, o2, lc2) = (prefix.clone(), out.clone(), lc.clone());
    let fsw = std::thread::spawn(move || {
        let mut node = Iox2Node::open(&p2, "fsw").unwrap();
        let mut fc = EchoFsw {
            tlm: FswTelemetry::default(),
            faults_at: None,
            lost: 0,
        };
        run_fsw(&mut node, &mut fc, &lc2, &o2).unwrap()
    });
    let mut node = Iox2Node::open(&prefix, "plant").unwrap();
    let mut plant = ForgedPlant {
        toy: ToyPlant {
            k: 0,
            dt: 0.01,
            alt_ft: 1000.0,
            vel_ft_s: 0.0,
        },
        prefix: prefix.clone(),
        forgers: None,
    };
    let ps = run_plant(&mut node, &mut plant, &lc, &out).unwrap();
    let fs = fsw.join().unwrap();
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    assert!(plant.forgers.is_some(), "the forgers sent");
    drop((plant, node));
    prefix.remove_files();
    zulu_harness::record_csv::convert_run_records(&out).unwrap();
    for file in ["plant_truth.csv", "plant_sensors.csv"] {
        let (a, b) = (
            std::fs::read(calm.join(file)).unwrap(),
            std::fs::read(out.join(file)).unwrap(),
        );
        assert!(a == b, "{file} differs from the untouched flight's");
    }
    // The FSW's record: every command, and what it accepted (its cycle times are wall clock).
    let (a, b) = (
        Table::read(&calm.join("fsw_record.csv")).unwrap(),
        Table::read(&out.join("fsw_record.csv")).unwrap(),
    );
    assert_eq!(a.rows.len(), b.rows.len());
    let compared: Vec<usize> = a
        .names
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            c.starts_with("command.")
                || ["telemetry.seq", "telemetry.frames_accepted"].contains(&c.as_str())
        })
        .map(|(i, _)| i)
        .collect();
    assert!(compared.len() > 10);
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        for &i in &compared {
            assert_eq!(ra[i].to_bits(), rb[i].to_bits(), "{}", a.names[i]);
        }
    }
    assert_eq!(
        (ps.frames, ps.end_reason.as_str()),
        (calm_ps.frames, calm_ps.end_reason.as_str())
    );
    assert_eq!(ps.insertion_time_s, None, "no forged cutoff taken");
    assert_eq!(fs.end_reason, calm_fs.end_reason);
    assert_eq!(fs.frames_stepped, frames);
    assert_eq!(
        fs.foreign_samples,
        zulu_fsw_app::ForeignFromPlant {
            sensor_frame: FORGED_FRAMES,
            plant_health: 1
        }
    );
    assert_eq!(
        ps.foreign_samples,
        zulu_plant_app::ForeignFromFsw {
            actuator_command: FORGED_COMMANDS,
            fsw_health: 1
        }
    );
    assert_eq!((ps.rejected_total, ps.held_frames), (0, 0));
    for d in [calm, out] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A publisher already there beside the peer's at the start-up handshake: the FSW cannot
/// tell which is the plant, pins none, and does not fly; it fails at its connect timeout and
/// says why.
#[test]
fn two_publishers_at_the_handshake_pin_none_and_the_fsw_says_so() {
    let prefix = RunPrefix::unique();
    let out = out_dir("two_at_start");
    let lc = loop_config_with(100, &["run.connect_timeout_s=0.5".to_string()]);
    let mut plant = Iox2Node::open(&prefix, "plant").unwrap();
    let mut other = Iox2Node::open(&prefix, "plant").unwrap();
    let _frames = plant.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    let _health = plant
        .publisher::<zulu_msgs::Health>(Topic::PlantHealth)
        .unwrap();
    let _cmds = plant
        .subscriber::<ActuatorCommand>(Topic::ActuatorCommand)
        .unwrap();
    let _forged = other.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
    let mut fc = EchoFsw {
        tlm: FswTelemetry::default(),
        faults_at: None,
        lost: 0,
    };
    let e = run_fsw(&mut fsw, &mut fc, &lc, &out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("did not connect"), "{e}");
    assert!(
        e.contains("sensor_frame had 2 publishers, so none was pinned"),
        "{e}"
    );
    assert_eq!(fc.tlm.frames_accepted, 0, "nothing flown");
    drop((fsw, plant, other));
    prefix.remove_files();
    let _ = std::fs::remove_dir_all(out);
}

/// A command that passed every check but that the model's step still refuses does not end
/// the process: counted (`step_refusals`), the frame flown with the last command the model
/// took, the flight goes on to its end.
#[test]
fn a_command_the_step_refuses_is_counted_and_held_not_fatal() {
    struct Picky {
        toy: ToyPlant,
        refused: Vec<u64>,
    }
    impl PlantModel for Picky {
        fn time_s(&self) -> f64 {
            self.toy.time_s()
        }
        fn sensors(&self) -> SensorFrame {
            self.toy.sensors()
        }
        fn truth(&self) -> PlantTruth {
            self.toy.truth()
        }
        // No limits of its own at the check (`refuses` keeps its default)...
        fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
            // ...yet the step refuses the answers to frames 30 and 31.
            if (30..=31).contains(&cmd.seq) {
                self.refused.push(cmd.seq);
                return Err(PlantError::CommandOutOfRange {
                    field: "seq",
                    index: 0,
                    value: cmd.seq as f64,
                    min: 0.0,
                    max: 29.0,
                });
            }
            self.toy.step_frame(cmd)
        }
    }
    let prefix = RunPrefix::unique();
    let out = out_dir("step_refused");
    let lc = loop_config(100);
    let (p2, o2, lc2) = (prefix.clone(), out.clone(), lc.clone());
    let fsw = std::thread::spawn(move || {
        let mut node = Iox2Node::open(&p2, "fsw").unwrap();
        let mut fc = EchoFsw {
            tlm: FswTelemetry::default(),
            faults_at: None,
            lost: 0,
        };
        run_fsw(&mut node, &mut fc, &lc2, &o2).unwrap()
    });
    let mut node = Iox2Node::open(&prefix, "plant").unwrap();
    let mut plant = Picky {
        toy: ToyPlant {
            k: 0,
            dt: 0.01,
            alt_ft: 1000.0,
            vel_ft_s: 0.0,
        },
        refused: Vec::new(),
    };
    let ps = run_plant(&mut node, &mut plant, &lc, &out).expect("the plant flies on");
    let fs = fsw.join().unwrap();
    drop(node);
    prefix.remove_files();
    assert_eq!(
        plant.refused,
        [30, 31],
        "each refused once, then the held command"
    );
    assert_eq!(ps.step_refusals, 2);
    assert_eq!(ps.frames, 100, "every frame integrated");
    assert_eq!(fs.frames_stepped, 100);
    assert!(ps.end_reason.contains("duration"), "{}", ps.end_reason);
}

/// [`ToyPlant`] that, at frame `at`, also sends through its own (pinned) sensor publisher two
/// frames numbered far ahead of the clock: seq 2^64-1, and one a million frames (2.8 h) on.
struct FarAhead {
    toy: ToyPlant,
    made: Made,
    at: u64,
}

impl PlantModel for FarAhead {
    fn time_s(&self) -> f64 {
        self.toy.time_s()
    }
    fn sensors(&self) -> SensorFrame {
        self.toy.sensors()
    }
    fn truth(&self) -> PlantTruth {
        self.toy.truth()
    }
    fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        if self.toy.k == self.at {
            let p = self.made.publisher::<SensorFrame>(Topic::SensorFrame);
            for seq in [u64::MAX, self.toy.k + 1_000_000] {
                let mut f = self.toy.sensors();
                f.seq = seq;
                p.borrow_mut().publish(&f).unwrap();
            }
        }
        self.toy.step_frame(cmd)
    }
}

/// Real time: a frame numbered far ahead is refused before its seq is used (counted in
/// `frames_ahead_of_clock`): the FSW's schedule stays on the clock and it goes on answering
/// the plant's frames to the end. Used first, the seq would have moved the next release
/// hours away (the FSW asleep, the flight never ending: the guard fails the test).
#[test]
fn a_realtime_frame_numbered_far_ahead_is_refused_and_never_moves_the_schedule() {
    let done = hang_guard("a_realtime_frame_numbered_far_ahead", 120);
    let frames = 150;
    let lc = loop_config_with(frames, &["run.mode=realtime".to_string()]);
    assert_eq!(lc.mode, Mode::Realtime);
    let toy = ToyPlant {
        k: 0,
        dt: 0.01,
        alt_ft: 1000.0,
        vel_ft_s: 0.0,
    };
    let (out, ps, fs) = fly_models(
        "rt_far_ahead",
        lc,
        |_| EchoFsw {
            tlm: FswTelemetry::default(),
            faults_at: None,
            lost: 0,
        },
        |made| FarAhead { toy, made, at: 30 },
    );
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    assert_eq!(fs.frames_ahead_of_clock, 2, "{fs:?}");
    assert_eq!(fs.end_reason, "plant finished the flight");
    assert_eq!(ps.frames, frames);
    // Frames after the refused ones were answered (a loaded machine may miss a few).
    let rec = Table::read(&out.join("fsw_record.csv")).unwrap();
    let cseq = rec.col("command.seq").unwrap();
    let last = rec.rows.iter().map(|r| r[cseq] as u64).max().unwrap();
    assert!(last >= frames - 20, "last frame answered: {last}");
    assert!(
        rec.rows.iter().all(|r| (r[cseq] as u64) < frames),
        "only the plant's frames were answered"
    );
    let _ = std::fs::remove_dir_all(out);
}
