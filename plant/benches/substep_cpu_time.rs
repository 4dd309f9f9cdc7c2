//! On-CPU time per RK4 substep and per 10 ms frame, beside wall time: on a shared 2-core
//! machine the wall-clock figures of `plant_step` include the time other processes hold the
//! core, while the time this thread spent on a CPU (`/proc/thread-self/schedstat`, field 1)
//! does not. Prints one line per case: substeps, wall ns/substep, on-CPU ns/substep, ratio.
//!
//! Run: `cargo bench -p zulu_plant --bench substep_cpu_time`

use std::hint::black_box;
use std::time::Instant;

use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::zulu_like;
use zulu_plant::dynamics::{self, StepInput};
use zulu_plant::{Plant, PlantConfig, VehicleModel};

/// Nanoseconds this thread has run on a CPU (0 if the kernel does not say).
fn on_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(0)
}

fn command(k: u64) -> ActuatorCommand {
    let mount = 0.7f64.to_radians();
    let wiggle = 0.01 * (k as f64 * 0.1).sin();
    ActuatorCommand {
        gimbal_pitch_cmd_rad: [mount + wiggle, mount - wiggle, mount],
        gimbal_yaw_cmd_rad: [wiggle, wiggle, 0.0],
        ignite_stage1: Flag::new(k >= 500),
        ..Default::default()
    }
}

fn measure(name: &str, vehicle: VehicleModel) {
    let mut p = Plant::from_model(vehicle, PlantConfig::default(), 0.01).unwrap();
    for k in 0..3000 {
        p.step_frame(&command(k)).unwrap();
    }
    let model = p.model().clone();
    let cmd = command(3000);
    let input = StepInput {
        gimbal_pitch_cmd_rad: cmd.gimbal_pitch_cmd_rad,
        gimbal_yaw_cmd_rad: cmd.gimbal_yaw_cmd_rad,
        rcs_throttle: cmd.rcs_throttle,
    };
    let n = 300_000u64;
    let mut s = *p.state();
    let (w0, c0) = (Instant::now(), on_cpu_ns());
    for _ in 0..n {
        s = dynamics::step(black_box(&model), black_box(&s), black_box(&input), 0.001);
    }
    let (wall, cpu) = (
        w0.elapsed().as_nanos() as f64 / n as f64,
        (on_cpu_ns() - c0) as f64 / n as f64,
    );
    black_box(s);
    println!("{name}/rk4_substep_1ms: {n} substeps, wall {wall:.0} ns, on-CPU {cpu:.0} ns, wall/cpu {:.2}", wall / cpu);
    // 200 runs of 100 frames (1 s) from the same 30 s state.
    let (runs, per_run) = (200u64, 100u64);
    let frames = runs * per_run;
    let (w0, c0) = (Instant::now(), on_cpu_ns());
    for _ in 0..runs {
        let mut q = p.clone();
        for k in 0..per_run {
            q.step_frame(black_box(&command(3000 + k))).unwrap();
        }
        black_box(q.state());
    }
    let (wall, cpu) = (
        w0.elapsed().as_nanos() as f64 / frames as f64,
        (on_cpu_ns() - c0) as f64 / frames as f64,
    );
    println!(
        "{name}/frame_10ms: {frames} frames, wall {wall:.0} ns, on-CPU {cpu:.0} ns, wall/cpu {:.2}",
        wall / cpu
    );
}

fn main() {
    // `cargo bench` passes --bench; a plain `cargo test --benches` run passes nothing and
    // should stay quick.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let zulu = zulu_plant::from_vehicle_data::vehicle_model(
        &zulu_vehicle::VehicleData::embedded().unwrap(),
    )
    .unwrap();
    measure("zulu", zulu);
    measure("analytic", zulu_like());
}
