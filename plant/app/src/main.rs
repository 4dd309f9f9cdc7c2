//! The `plant` process. Started by `zulu fly` with the run's resolved config.

use std::process::ExitCode;

use zulu_bus::iox2::{Iox2Node, RunPrefix};
use zulu_bus::ros2::Ros2Node;
use zulu_bus::BusNode;
use zulu_plant::{Plant, PlantConfig};
use zulu_plant_app::{run_plant_tapped, PlantAppError, PlantStats, SixDof};
use zulu_runtime::config::{Mode, ProcessConfig, Transport};
use zulu_runtime::{ros2_node_config, set_lockstep_nice, LoopConfig, ProcArgs, Role, Ros2Side};

fn run(args: &ProcArgs) -> Result<(), PlantAppError> {
    let cfg = ProcessConfig::<PlantConfig>::load(&args.config, "plant", PlantConfig::validate)?;
    let lc = LoopConfig::new(&cfg.tables, Role::Plant, args.epoch_ns);
    // Before any thread starts (they inherit it): loading, the bus, the recorders.
    if cfg.tables.run.mode == Mode::Lockstep {
        if let Err(w) = set_lockstep_nice(lc.lockstep_nice) {
            zulu_runtime::say(&format!("plant: warning: {w}"));
        }
    }
    let vehicle = cfg.own.vehicle_data().map_err(PlantAppError::VehicleData)?;
    let plant =
        Plant::new(vehicle, cfg.own.clone(), lc.frame_dt_s).map_err(PlantAppError::Model)?;
    let mut model = SixDof(plant);
    let stats = match cfg.tables.run.transport {
        Transport::Iceoryx2 => {
            let prefix = RunPrefix::new(&args.prefix).map_err(PlantAppError::RunPrefix)?;
            let mut node = Iox2Node::open(&prefix, "plant")?;
            let side =
                Ros2Side::new(&cfg.tables, Role::Plant, None).map_err(PlantAppError::Ros2Side)?;
            fly(&mut node, side, &mut model, &lc, args)?
        }
        Transport::Ros2 => {
            let mut node = Ros2Node::open(ros2_node_config(&cfg.tables, Role::Plant))?;
            let side = Ros2Side::new(&cfg.tables, Role::Plant, Some(&node))
                .map_err(PlantAppError::Ros2Side)?;
            fly(&mut node, side, &mut model, &lc, args)?
        }
    };
    zulu_runtime::say(&format!(
        "plant: {} at t = {:.2} s ({} frames)",
        stats.end_reason, stats.end_time_s, stats.frames
    ));
    Ok(())
}

/// Flies on `node` with the process's ROS 2 side running beside the loop.
fn fly<N: BusNode>(
    node: &mut N,
    mut side: Ros2Side,
    model: &mut SixDof,
    lc: &LoopConfig,
    args: &ProcArgs,
) -> Result<PlantStats, PlantAppError> {
    side.start().map_err(PlantAppError::Ros2Side)?;
    let flown = run_plant_tapped(node, model, lc, &args.out, side.tap());
    let side_stats = side.stop();
    let mut stats = flown?;
    if let Some(side) = &side_stats {
        stats.side = side.counts();
    }
    zulu_runtime::record_side_counts(
        &args.out,
        zulu_runtime::stats::PLANT_STATS_FILE,
        side_stats.as_ref(),
        |s: &mut PlantStats, c| s.side = c,
    )?;
    Ok(stats)
}

/// `plant --version`: the crate version and the commit of the build (`build.rs`).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("ZULU_GIT_COMMIT"),
    ")"
);

fn main() -> ExitCode {
    let args = ProcArgs::parse_named("plant", VERSION);
    if let Err(e) = zulu_runtime::start_process() {
        zulu_runtime::say(&format!("plant: error: {e}"));
        return ExitCode::FAILURE;
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zulu_runtime::say(&format!("plant: error: {e}"));
            ExitCode::FAILURE
        }
    }
}
