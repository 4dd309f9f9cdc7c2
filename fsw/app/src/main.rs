//! The `fsw` process. Started by `zulu fly` with the run's resolved config.

use std::process::ExitCode;

use zulu_bus::iox2::{Iox2Node, RunPrefix};
use zulu_bus::ros2::Ros2Node;
use zulu_bus::{BusNode, Topic};
use zulu_fsw::{FlightSoftware, FswConfig, FswParams};
use zulu_fsw_app::{
    run_fsw_tapped, FlightComputer, FswAppError, GroundVerdict, WithGroundCommands,
    GROUND_QUEUE_CAPACITY,
};
use zulu_msgs::{ActuatorCommand, FswTelemetry, GroundCommand, SensorFrame};
use zulu_runtime::config::{Mode, ProcessConfig, ProcessTables, Transport};
use zulu_runtime::{ros2_node_config, set_lockstep_nice, LoopConfig, ProcArgs, Role, Ros2Side};

/// The flight-software library as the process's flight computer.
struct Fsw(FlightSoftware);

impl FlightComputer for Fsw {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        self.0.step(frame)
    }
    fn telemetry(&self) -> FswTelemetry {
        self.0.telemetry()
    }
    /// The plant is silent: the library is put in safe mode the way it enters it itself,
    /// by frameless cycles (each counted stale) until `max_bad_cycles` of them; when frames
    /// return, its own recovery rule (`recovery_good_cycles`) decides when control resumes.
    fn peer_lost(&mut self) {
        let limit = self.0.config().max_bad_cycles.max(1);
        for _ in 0..limit {
            if self.0.is_safe() {
                break;
            }
            self.0.step_without_frame();
        }
    }
    fn step_without_frame(&mut self) {
        self.0.step_without_frame();
    }
    /// Validated, counted (telemetry `ground_*`) and, if accepted, applied by the library.
    fn ground_command(&mut self, cmd: &GroundCommand) -> Option<GroundVerdict> {
        Some(self.0.apply_ground_command(cmd))
    }
}

fn run(args: &ProcArgs) -> Result<(), FswAppError> {
    let cfg = ProcessConfig::<FswConfig>::load(&args.config, "fsw", FswConfig::validate)?;
    // The FSW's cycle is the bus frame: a process file whose two rates disagree is refused.
    if f64::from(cfg.own.rate_hz) != cfg.tables.process.frame_rate_hz {
        return Err(FswAppError::RateMismatch {
            file: args.config.clone(),
            fsw_rate_hz: cfg.own.rate_hz,
            frame_rate_hz: cfg.tables.process.frame_rate_hz,
        });
    }
    let lc = LoopConfig::new(&cfg.tables, Role::Fsw, args.epoch_ns);
    // Before any thread starts (they inherit it): loading, the bus, the recorders.
    if cfg.tables.run.mode == Mode::Lockstep {
        if let Err(w) = set_lockstep_nice(lc.lockstep_nice) {
            zulu_runtime::say(&format!("fsw: warning: {w}"));
        }
    }
    let params = FswParams::for_config(&cfg.own).map_err(FswAppError::Params)?;
    let fc =
        Fsw(FlightSoftware::new(params, cfg.own.clone()).map_err(FswAppError::FlightSoftware)?);
    match cfg.tables.run.transport {
        Transport::Iceoryx2 => {
            let prefix = RunPrefix::new(&args.prefix).map_err(FswAppError::RunPrefix)?;
            let mut node = Iox2Node::open(&prefix, "fsw")?;
            let side =
                Ros2Side::new(&cfg.tables, Role::Fsw, None).map_err(FswAppError::Ros2Side)?;
            fly(&mut node, side, &cfg.tables, fc, &lc, args)
        }
        Transport::Ros2 => {
            let mut node = Ros2Node::open(ros2_node_config(&cfg.tables, Role::Fsw))?;
            let side = Ros2Side::new(&cfg.tables, Role::Fsw, Some(&node))
                .map_err(FswAppError::Ros2Side)?;
            fly(&mut node, side, &cfg.tables, fc, &lc, args)
        }
    }
}

/// Flies on `node` with the process's ROS 2 side running beside the loop. With `[ros2]
/// ground_commands = true` the side also subscribes `/zulu/ground_command` (any node's
/// samples: the ground station is foreign by design) into an inbox the flight computer drains
/// at its frame boundaries; otherwise there is no such subscriber at all.
fn fly<N: BusNode>(
    node: &mut N,
    mut side: Ros2Side,
    cfg: &ProcessTables,
    fc: Fsw,
    lc: &LoopConfig,
    args: &ProcArgs,
) -> Result<(), FswAppError> {
    let inbox = if cfg.ros2.ground_commands {
        side.subscribe::<GroundCommand>(Topic::GroundCommand.name(), GROUND_QUEUE_CAPACITY)
            .map_err(FswAppError::Ros2Side)?
    } else {
        None
    };
    let lossless = lc.mode == zulu_runtime::config::Mode::Lockstep;
    let mut fc =
        WithGroundCommands::new(fc, inbox, &args.out, lossless).map_err(FswAppError::GroundOpen)?;
    side.start().map_err(FswAppError::Ros2Side)?;
    let flown = run_fsw_tapped(node, &mut fc, lc, &args.out, side.tap());
    let recorded = fc.finish();
    let side_stats = side.stop();
    flown.and(recorded)?;
    zulu_runtime::record_side_counts(
        &args.out,
        zulu_runtime::stats::FSW_STATS_FILE,
        side_stats.as_ref(),
        |s: &mut zulu_runtime::stats::FswStats, c| s.side = c,
    )?;
    Ok(())
}

/// `fsw --version`: the crate version and the commit of the build (`build.rs`).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("ZULU_GIT_COMMIT"),
    ")"
);

fn main() -> ExitCode {
    let args = ProcArgs::parse_named("fsw", VERSION);
    if let Err(e) = zulu_runtime::start_process() {
        zulu_runtime::say(&format!("fsw: error: {e}"));
        return ExitCode::FAILURE;
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zulu_runtime::say(&format!("fsw: error: {e}"));
            ExitCode::FAILURE
        }
    }
}
