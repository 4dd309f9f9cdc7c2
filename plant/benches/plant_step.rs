//! Cost of the plant: one RK4 substep of the pure core, and one 10 ms FSW frame through the
//! `Plant` API (10 substeps of 1 ms + events + command validation), at a stage-1 powered
//! flight condition (engines lit, qbar ~ 200 psf, gimbals moving). Target: <= 1 us per RK4
//! substep on the project machine.
//!
//! Run: `cargo bench -p zulu_plant --bench plant_step`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::zulu_like;
use zulu_plant::dynamics::{self, StepInput};
use zulu_plant::{Plant, PlantConfig};

const MOUNT: f64 = 0.7 * std::f64::consts::PI / 180.0;

fn command(k: u64) -> ActuatorCommand {
    let wiggle = 0.01 * (k as f64 * 0.1).sin();
    ActuatorCommand {
        gimbal_pitch_cmd_rad: [MOUNT + wiggle, MOUNT - wiggle, MOUNT],
        gimbal_yaw_cmd_rad: [wiggle, wiggle, 0.0],
        ignite_stage1: Flag::TRUE,
        ..Default::default()
    }
}

/// A plant flown open-loop to 30 s (stage 1 burning), ready for measurement.
fn powered_plant(vehicle: zulu_plant::VehicleModel, config: PlantConfig) -> Plant {
    let mut p = Plant::from_model(vehicle, config, 0.01).unwrap();
    for k in 0..3000 {
        let mut c = command(k);
        c.ignite_stage1 = Flag::new(k >= 500);
        p.step_frame(&c).unwrap();
    }
    p
}

fn benches(c: &mut Criterion) {
    let zulu = zulu_plant::from_vehicle_data::vehicle_model(
        &zulu_vehicle::VehicleData::embedded().unwrap(),
    )
    .unwrap();
    bench_vehicle(c, "zulu", zulu);
    bench_vehicle(c, "analytic", zulu_like());
}

fn bench_vehicle(c: &mut Criterion, vehicle_name: &str, vehicle: zulu_plant::VehicleModel) {
    for (name, config) in [
        ("nominal", PlantConfig::default()),
        ("winds_noise", {
            let mut c = PlantConfig::default();
            c.wind.turbulence.enabled = true;
            c.wind.shear.enabled = true;
            c.sensors.enabled = true;
            c.sensors.gyro_noise_rad_s = 1e-4;
            c
        }),
    ] {
        let plant = powered_plant(vehicle.clone(), config);
        let model = plant.model().clone();
        let state = *plant.state();
        let cmd = command(0);
        let input = StepInput {
            gimbal_pitch_cmd_rad: cmd.gimbal_pitch_cmd_rad,
            gimbal_yaw_cmd_rad: cmd.gimbal_yaw_cmd_rad,
            rcs_throttle: cmd.rcs_throttle,
        };
        c.bench_function(&format!("{vehicle_name}/{name}/rk4_substep_1ms"), |b| {
            b.iter(|| {
                dynamics::step(
                    black_box(&model),
                    black_box(&state),
                    black_box(&input),
                    0.001,
                )
            })
        });
        // Every iteration steps one frame from the same 30 s state (the clone is made outside
        // the timed part), so the flight condition stays the measured one.
        let cmd = command(3000);
        c.bench_function(&format!("{vehicle_name}/{name}/frame_10ms"), |b| {
            b.iter_batched_ref(
                || plant.clone(),
                |p| p.step_frame(black_box(&cmd)).unwrap(),
                BatchSize::SmallInput,
            )
        });
        c.bench_function(&format!("{vehicle_name}/{name}/sensors_and_truth"), |b| {
            b.iter(|| (black_box(&plant).sensors(), black_box(&plant).truth()))
        });
    }
}

criterion_group!(plant_step, benches);
criterion_main!(plant_step);
