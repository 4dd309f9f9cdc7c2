//! Hostile bytes through the receive path of every Zulu bus message: the bodies of the fuzz
//! targets (`fuzz_targets/`), of the unit tests that feed every single-byte corruption and
//! random bytes to each type, and of the stable test that replays the committed corpus
//! (`tests/tests/fuzz_corpus.rs`, which includes this file by path), so CI without nightly
//! runs the same functions.
//!
//! Each input goes where a subscriber's sample goes, and then where the receiving loop takes
//! it:
//! * [`shared_memory`]: the bytes of a message in iceoryx2 shared memory, read as the type
//!   (valid for every bit pattern) and handed through [`zulu_bus::accept`], as the iceoryx2
//!   subscriber does;
//! * [`cdr_sample`]: a serialized ROS 2 sample (encapsulation header and CDR payload) through
//!   [`zulu_bus::ros2::decode`], the ROS 2 subscriber's decoding;
//! * then, for the types a Zulu process receives and validates, the receiver's value check:
//!   the FSW's `check_frame` (sensor frames) and `check_ground_command`, the plant's
//!   `check_command`.
//!
//! Every outcome is a [`Verdict`]; a panic anywhere is the bug the fuzzer looks for. An
//! accepted message is also checked against what acceptance promises (flags 0/1, padding
//! zero, finite values where the receiver requires them).

use zulu_bus::{accept, BusMessage, BusRejects, Received, RejectCause};
use zulu_fsw::frame_validation::{check_frame, Anchor, TimingRules};
use zulu_fsw::ground_command::{check_ground_command, GroundContext};
use zulu_fsw::SensorLimits;
use zulu_msgs::{
    ActuatorCommand, Flag, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame, Time,
};
use zulu_plant_app::command_check::check_command;

/// The message types, in the order the first input byte selects them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    SensorFrame,
    ActuatorCommand,
    FswTelemetry,
    PlantTruth,
    Health,
    GroundCommand,
    GroundCommandVerdict,
}

impl Kind {
    pub const ALL: [Kind; 7] = [
        Kind::SensorFrame,
        Kind::ActuatorCommand,
        Kind::FswTelemetry,
        Kind::PlantTruth,
        Kind::Health,
        Kind::GroundCommand,
        Kind::GroundCommandVerdict,
    ];

    /// The type selected by `byte` (every byte selects one).
    pub fn of(byte: u8) -> Kind {
        Kind::ALL[byte as usize % Kind::ALL.len()]
    }

    /// The selector byte of this type.
    pub fn byte(self) -> u8 {
        Kind::ALL.iter().position(|k| *k == self).unwrap_or(0) as u8
    }

    /// Size of the type in shared memory.
    pub fn size(self) -> usize {
        match self {
            Kind::SensorFrame => size_of::<SensorFrame>(),
            Kind::ActuatorCommand => size_of::<ActuatorCommand>(),
            Kind::FswTelemetry => size_of::<FswTelemetry>(),
            Kind::PlantTruth => size_of::<PlantTruth>(),
            Kind::Health => size_of::<Health>(),
            Kind::GroundCommand => size_of::<GroundCommand>(),
            Kind::GroundCommandVerdict => size_of::<GroundCommandVerdict>(),
        }
    }
}

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// A message the receiver takes.
    Accepted,
    /// Refused by the subscriber (malformed bytes).
    Bus(RejectCause),
    /// A message whose values the receiver refuses (the check's cause, by name).
    Value(&'static str),
}

/// Verdicts counted by cause: every input lands in exactly one count.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Tally {
    pub inputs: u64,
    pub accepted: u64,
    pub bus: BusRejects,
    pub value: std::collections::BTreeMap<&'static str, u64>,
}

impl Tally {
    pub fn count(&mut self, v: Verdict) {
        self.inputs += 1;
        match v {
            Verdict::Accepted => self.accepted += 1,
            Verdict::Bus(c) => self.bus.count(c),
            Verdict::Value(name) => *self.value.entry(name).or_default() += 1,
        }
    }

    /// Whether every input was counted once.
    pub fn adds_up(&self) -> bool {
        self.accepted + self.bus.rejected() + self.value.values().sum::<u64>() == self.inputs
    }
}

/// The FSW's view when a frame arrives: frame 99 at 0.99 s accepted last, 100 Hz.
const ANCHOR: Anchor = Anchor {
    seq: 99,
    stamp_ns: 990_000_000,
};
const RULES: TimingRules = TimingRules {
    period_s: 0.01,
    tolerance_s: 0.002,
    max_gap_s: 0.2,
    relaxed: false,
};

/// The frame the plant's check expects an answer to: frame 100 at 1.0 s, 99 answered last.
const ANSWERING_SEQ: u64 = 100;
const ANSWERING_STAMP: Time = Time { sec: 1, nanosec: 0 };

/// A bus message and its receiver's value check (none for the types no Zulu loop validates
/// beyond their bytes), with what acceptance promises.
trait Receiver: BusMessage {
    fn values(&self) -> Verdict {
        Verdict::Accepted
    }
}

impl Receiver for SensorFrame {
    /// Both as the first frame (no anchor) and as the next one after frame 99.
    fn values(&self) -> Verdict {
        let f = self;
        let first = check_frame(f, None, &SensorLimits::default(), &RULES);
        match check_frame(f, Some(ANCHOR), &SensorLimits::default(), &RULES) {
            Ok(_) => {
                assert!(
                    first.is_ok(),
                    "accepted after an anchor, refused alone: {f:?}"
                );
                assert!(
                    f.gyro_rate_rad_s.iter().all(|v| v.is_finite()) && f.nav_alt_ft.is_finite(),
                    "accepted a non-finite frame: {f:?}"
                );
                Verdict::Accepted
            }
            Err(r) => Verdict::Value(frame_cause(r)),
        }
    }
}

impl Receiver for ActuatorCommand {
    fn values(&self) -> Verdict {
        match check_command(
            self,
            ANSWERING_SEQ,
            ANSWERING_STAMP,
            Some(ANSWERING_SEQ - 1),
        ) {
            Ok(()) => {
                assert!(self.rcs_throttle.iter().all(|u| u.abs() <= 1.0), "{self:?}");
                Verdict::Accepted
            }
            Err(r) => Verdict::Value(command_cause(r)),
        }
    }
}

impl Receiver for GroundCommand {
    fn values(&self) -> Verdict {
        let ctx = GroundContext {
            last_seq: Some(5),
            now: Some(Time::from_secs_f64(20.0)),
            max_age_s: 5.0,
        };
        match check_ground_command(self, &ctx) {
            Ok(_) => {
                assert!(self.heading_change_rad.is_finite(), "{self:?}");
                Verdict::Accepted
            }
            Err(r) => Verdict::Value(ground_cause(r)),
        }
    }
}

impl Receiver for FswTelemetry {}
impl Receiver for PlantTruth {}
impl Receiver for Health {}
impl Receiver for GroundCommandVerdict {}

fn frame_cause(r: zulu_fsw::frame_validation::Rejection) -> &'static str {
    use zulu_fsw::frame_validation::Rejection::*;
    match r {
        NonFinite => "non_finite",
        OutOfRange => "out_of_range",
        Duplicate => "duplicate",
        OutOfOrder => "out_of_order",
        Stale => "stale",
    }
}

fn command_cause(r: zulu_plant_app::command_check::Rejection) -> &'static str {
    use zulu_plant_app::command_check::Rejection::*;
    match r {
        NonFinite => "non_finite",
        OutOfRange => "out_of_range",
        Duplicate => "duplicate",
        OutOfOrder => "out_of_order",
        Stale => "stale",
    }
}

fn ground_cause(r: zulu_fsw::ground_command::GroundRejection) -> &'static str {
    use zulu_fsw::ground_command::GroundRejection::*;
    match r {
        NonFinite => "non_finite",
        UnknownCode => "unknown_code",
        OutOfRange => "out_of_range",
        Duplicate => "duplicate",
        OutOfOrder => "out_of_order",
        SeqJump => "seq_jump",
        Stale => "stale",
    }
}

fn judge<M: Receiver>(r: Received<M>) -> Verdict {
    match r {
        Received::Message(m) => {
            assert!(m.wire_check().is_ok(), "accepted with a wire fault: {m:?}");
            m.values()
        }
        Received::Rejected(why) => Verdict::Bus(why),
    }
}

/// `bytes` as the shared-memory bytes of an `M`: shorter is zero-filled, longer cut (in
/// shared memory the size is the service's, always exact).
fn from_shared<M: Receiver>(bytes: &[u8]) -> Verdict {
    let mut m = M::new_zeroed();
    let dst = m.as_mut_bytes();
    let n = dst.len().min(bytes.len());
    dst[..n].copy_from_slice(&bytes[..n]);
    judge(accept(m))
}

/// `bytes` as a serialized ROS 2 sample of an `M`.
fn from_cdr<M: Receiver>(sample: &[u8]) -> Verdict {
    judge(zulu_bus::ros2::decode::<M>(sample))
}

/// One message's shared-memory bytes of type `kind`.
pub fn shared_memory_of(kind: Kind, bytes: &[u8]) -> Verdict {
    match kind {
        Kind::SensorFrame => from_shared::<SensorFrame>(bytes),
        Kind::ActuatorCommand => from_shared::<ActuatorCommand>(bytes),
        Kind::FswTelemetry => from_shared::<FswTelemetry>(bytes),
        Kind::PlantTruth => from_shared::<PlantTruth>(bytes),
        Kind::Health => from_shared::<Health>(bytes),
        Kind::GroundCommand => from_shared::<GroundCommand>(bytes),
        Kind::GroundCommandVerdict => from_shared::<GroundCommandVerdict>(bytes),
    }
}

/// One serialized ROS 2 sample of type `kind`.
pub fn cdr_sample_of(kind: Kind, sample: &[u8]) -> Verdict {
    match kind {
        Kind::SensorFrame => from_cdr::<SensorFrame>(sample),
        Kind::ActuatorCommand => from_cdr::<ActuatorCommand>(sample),
        Kind::FswTelemetry => from_cdr::<FswTelemetry>(sample),
        Kind::PlantTruth => from_cdr::<PlantTruth>(sample),
        Kind::Health => from_cdr::<Health>(sample),
        Kind::GroundCommand => from_cdr::<GroundCommand>(sample),
        Kind::GroundCommandVerdict => from_cdr::<GroundCommandVerdict>(sample),
    }
}

/// Fuzz entry: `data[0]` selects the type ([`Kind::of`]), the rest is its shared-memory bytes.
pub fn shared_memory(data: &[u8]) -> Option<Verdict> {
    let (&sel, rest) = data.split_first()?;
    Some(shared_memory_of(Kind::of(sel), rest))
}

/// Fuzz entry: `data[0]` selects the type, the rest is a serialized ROS 2 sample.
pub fn cdr_sample(data: &[u8]) -> Option<Verdict> {
    let (&sel, rest) = data.split_first()?;
    Some(cdr_sample_of(Kind::of(sel), rest))
}

/// A message of each type that its receiver accepts (frame 100 at 1.0 s after frame 99, the
/// answer to it, a ground command after command 5 at 20 s), every flag set where it has any:
/// its shared-memory bytes and its serialized ROS 2 sample (little-endian CDR).
pub fn valid(kind: Kind) -> (Vec<u8>, Vec<u8>) {
    fn both<M: BusMessage>(m: &M) -> (Vec<u8>, Vec<u8>) {
        let mut cdr = vec![0x00, 0x01, 0x00, 0x00];
        cdr.extend(cdr_encoding::to_vec::<M, byteorder::LittleEndian>(m).unwrap());
        (m.as_bytes().to_vec(), cdr)
    }
    let t = Time::from_secs_f64(1.0);
    match kind {
        Kind::SensorFrame => both(&SensorFrame {
            seq: 100,
            stamp: t,
            gyro_rate_rad_s: [0.01, -0.02, 0.003],
            accel_specific_force_ft_s2: [60.0, 0.5, -1.0],
            nav_euler_rad: [0.01, 0.8, 1.5],
            nav_vel_ned_ft_s: [700.0, 20.0, -300.0],
            nav_lat_rad: 0.6,
            nav_lon_rad: -2.0,
            nav_alt_ft: 43_500.0,
            nav_gamma_rad: 0.4,
            nav_heading_rad: 0.05,
            gimbal_pitch_rad: [0.012; 3],
            gimbal_yaw_rad: [-0.001; 3],
            engine_on: [Flag::TRUE, Flag::TRUE, Flag::TRUE],
            stage: 1,
            ..Default::default()
        }),
        Kind::ActuatorCommand => both(&ActuatorCommand {
            seq: 100,
            stamp: t,
            gimbal_pitch_cmd_rad: [0.01, 0.012, 0.0],
            gimbal_yaw_cmd_rad: [0.001, -0.001, 0.0],
            rcs_throttle: [0.25, -0.5],
            ignite_stage1: Flag::TRUE,
            separate_stage1: Flag::TRUE,
            ignite_stage2: Flag::TRUE,
            separate_stage2: Flag::TRUE,
            ignite_stage3: Flag::TRUE,
            cutoff: Flag::TRUE,
            phase: 2,
            safe_mode: Flag::TRUE,
        }),
        Kind::FswTelemetry => both(&FswTelemetry {
            seq: 100,
            stamp: t,
            phase: 2,
            safe_mode: Flag::TRUE,
            alpha_est_rad: 0.01,
            consecutive_bad: 3,
            overruns: 7,
            ground_safe_hold: Flag::TRUE,
            ..Default::default()
        }),
        Kind::PlantTruth => both(&PlantTruth {
            seq: 100,
            stamp: t,
            stage: 2,
            alt_ft: 43_500.0,
            wind_ned_ft_s: [1.0, 2.0, 3.0],
            ..Default::default()
        }),
        Kind::Health => both(&Health {
            seq: 3,
            stamp: t,
            node: 1,
            state: 1,
            peer_last_seq: 99,
            ..Default::default()
        }),
        Kind::GroundCommand => both(&GroundCommand {
            seq: 6,
            stamp: Time::from_secs_f64(19.5),
            code: 3,
            heading_change_rad: 0.01,
            ..Default::default()
        }),
        Kind::GroundCommandVerdict => both(&GroundCommandVerdict {
            seq: 1,
            stamp: t,
            command_seq: 6,
            command_code: 3,
            code: 0,
            ..Default::default()
        }),
    }
}

/// What the launcher's config parser made of one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigVerdict {
    /// A launch config `zulu fly` takes, and so does each process with the file it is given.
    Accepted,
    /// Refused with an error that names the file (or the `--set` argument) and stays short.
    Refused,
}

/// The name a fuzzed config is parsed under (it only names the source in messages).
pub const FUZZ_CONFIG_FILE: &str = "fuzz.toml";

/// The longest error message a refused config may produce (bytes): every echo of the input
/// is bounded (`zulu_runtime::config::bounded_echo`), so a 1 MB line or key cannot flood the
/// terminal.
pub const MAX_CONFIG_ERROR_BYTES: usize = 2_048;

/// Fuzz entry: `data` as the text of a launch config (invalid UTF-8 replaced); its leading
/// lines `#set KEY=VALUE` (TOML comments) are also given as `--set` arguments, so the
/// override path is fuzzed with the file. Panics on what must not happen: an error that
/// does not name its source or is unbounded, or an accepted config whose resolved form (what
/// `config.toml` records) or whose per-process files the launcher writes are refused or read
/// back differently.
pub fn config_text(data: &[u8]) -> ConfigVerdict {
    use std::path::Path;
    use zulu_harness::config::{ProcessConfig, ZuluConfig};

    let text = String::from_utf8_lossy(data);
    let sets: Vec<String> = text
        .lines()
        .map_while(|l| l.strip_prefix("#set "))
        .map(str::to_string)
        .collect();
    let file = Path::new(FUZZ_CONFIG_FILE);
    let cfg = match ZuluConfig::parse(&text, file, &sets) {
        Ok(cfg) => cfg,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with(FUZZ_CONFIG_FILE) || msg.starts_with("--set "),
                "an error that does not name its source: {msg}"
            );
            assert!(
                msg.len() <= MAX_CONFIG_ERROR_BYTES,
                "an error of {} bytes: {}",
                msg.len(),
                zulu_runtime::config::bounded_to(&msg, 400)
            );
            return ConfigVerdict::Refused;
        }
    };
    // What the run records as flown reloads to itself.
    let resolved = cfg.to_toml();
    let again = ZuluConfig::parse(&resolved, file, &[])
        .unwrap_or_else(|e| panic!("the resolved form of an accepted config is refused: {e}"));
    assert_eq!(
        again.to_toml(),
        resolved,
        "the resolved config changed on reload"
    );
    // One validation per command: what the launcher accepts, each process accepts.
    let fsw_toml = cfg
        .fsw_process()
        .to_toml()
        .expect("the FSW's file serialises");
    ProcessConfig::<zulu_fsw::FswConfig>::parse(
        &fsw_toml,
        Path::new("fsw_config.toml"),
        "fsw",
        zulu_fsw::FswConfig::validate,
    )
    .unwrap_or_else(|e| panic!("the FSW refuses what the launcher accepted: {e}"));
    let plant_toml = cfg
        .plant_process()
        .to_toml()
        .expect("the plant's file serialises");
    ProcessConfig::<zulu_plant::PlantConfig>::parse(
        &plant_toml,
        Path::new("plant_config.toml"),
        "plant",
        zulu_plant::PlantConfig::validate,
    )
    .unwrap_or_else(|e| panic!("the plant refuses what the launcher accepted: {e}"));
    ConfigVerdict::Accepted
}
