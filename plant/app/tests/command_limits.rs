//! One validation per command: what the plant process takes (`check_command`, then the
//! model's own limits, `PlantModel::refuses`) the 6-DOF's `step_frame` never refuses.
//! Property-style: deterministic pseudo-random commands across and at the boundaries of both
//! checks, in every stage of the vehicle.

use zulu_msgs::{ActuatorCommand, Flag, ENGINE_SLOTS, RCS_JETS};
use zulu_plant::{Plant, PlantConfig};
use zulu_plant_app::command_check::{check_command, MAX_GIMBAL_CMD_RAD};
use zulu_plant_app::{PlantModel, SixDof};

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick(&mut self, v: &[f64]) -> f64 {
        v[(self.next() % v.len() as u64) as usize]
    }
}

fn plant() -> SixDof {
    let v = zulu_vehicle::VehicleData::embedded().unwrap();
    SixDof(Plant::new(v, PlantConfig::default(), 0.01).unwrap())
}

/// Gimbal values at and around every boundary of both checks for `slot` in the plant's
/// current stage, and random ones across them.
fn gimbal_value(rng: &mut Rng, p: &SixDof, slot: usize, pitch: bool) -> f64 {
    let m = p.0.model();
    let mut edges = vec![
        0.0,
        MAX_GIMBAL_CMD_RAD,
        -MAX_GIMBAL_CMD_RAD,
        std::f64::consts::FRAC_PI_2,
    ];
    if let Some((_, e)) = m.engine(p.0.state().stage, slot) {
        let mount = if pitch {
            e.mount_pitch_rad
        } else {
            e.mount_yaw_rad
        };
        for d in [e.max_deflection_rad, e.max_deflection_rad + 1e-6] {
            edges.extend([mount + d, mount - d]);
        }
        // Mostly across the engine's travel, its tolerance included.
        if !rng.next().is_multiple_of(4) {
            let d = e.max_deflection_rad + 1.5e-6;
            return rng.uniform(mount - d, mount + d);
        }
    }
    let base = rng.pick(&edges);
    match rng.next() % 4 {
        0 => base,
        1 => base + rng.pick(&[-1e-9, 1e-9, -1e-15, 1e-15]),
        2 => f64::from_bits(base.to_bits().wrapping_add(rng.next() % 3).wrapping_sub(1)),
        _ => rng.uniform(-0.5, 0.5),
    }
}

fn command(rng: &mut Rng, p: &SixDof) -> ActuatorCommand {
    let s = p.sensors();
    let mut c = ActuatorCommand {
        seq: s.seq,
        stamp: s.stamp,
        phase: 2,
        ..Default::default()
    };
    for slot in 0..ENGINE_SLOTS {
        c.gimbal_pitch_cmd_rad[slot] = gimbal_value(rng, p, slot, true);
        c.gimbal_yaw_cmd_rad[slot] = gimbal_value(rng, p, slot, false);
    }
    for j in 0..RCS_JETS {
        let edge = rng.pick(&[1.0, -1.0, 0.0, 1.0 + 1e-12, -1.0 - 1e-12]);
        c.rcs_throttle[j] = if rng.next().is_multiple_of(2) {
            edge
        } else {
            rng.uniform(-1.05, 1.05)
        };
    }
    if rng.next().is_multiple_of(50) {
        c.gimbal_yaw_cmd_rad[(rng.next() % 3) as usize] = f64::NAN;
    }
    c
}

#[test]
fn nothing_the_process_takes_is_refused_by_the_step() {
    let mut rng = Rng(0x5eed_0fc0_ffee);
    let mut p = plant();
    let (mut taken, mut refused_by_model) = (0u32, 0u32);
    let mut stages = Vec::new();
    // The events that fly the vehicle through its stages, at these frames.
    let events = |k: u64, c: &mut ActuatorCommand| match k {
        1 => c.ignite_stage1 = Flag::TRUE,
        300 => c.separate_stage1 = Flag::TRUE,
        301 => c.ignite_stage2 = Flag::TRUE,
        600 => c.separate_stage2 = Flag::TRUE,
        601 => c.ignite_stage3 = Flag::TRUE,
        _ => {}
    };
    let mut good = ActuatorCommand::default();
    for k in 0..900u64 {
        let stage = p.0.state().stage;
        if !stages.contains(&stage) {
            stages.push(stage);
        }
        // A batch of candidates against the state of this frame.
        for _ in 0..40 {
            let c = command(&mut rng, &p);
            let checked = check_command(&c, c.seq, c.stamp, k.checked_sub(1));
            if checked.is_err() {
                continue;
            }
            if p.refuses(&c).is_some() {
                refused_by_model += 1;
                continue;
            }
            taken += 1;
            let mut q = SixDof(p.0.clone());
            q.step_frame(&c).unwrap_or_else(|e| {
                panic!(
                    "frame {k}, stage {stage}: {c:?} passed both checks, refused by the step: {e}"
                )
            });
        }
        let s = p.sensors();
        good.seq = s.seq;
        good.stamp = s.stamp;
        good.gimbal_pitch_cmd_rad = [0.0; ENGINE_SLOTS];
        good.gimbal_yaw_cmd_rad = [0.0; ENGINE_SLOTS];
        for slot in 0..ENGINE_SLOTS {
            if let Some((_, e)) = p.0.model().engine(stage, slot) {
                good.gimbal_pitch_cmd_rad[slot] = e.mount_pitch_rad;
                good.gimbal_yaw_cmd_rad[slot] = e.mount_yaw_rad;
            }
        }
        (good.ignite_stage1, good.separate_stage1, good.ignite_stage2) =
            (Flag::FALSE, Flag::FALSE, Flag::FALSE);
        (good.separate_stage2, good.ignite_stage3) = (Flag::FALSE, Flag::FALSE);
        events(k, &mut good);
        p.step_frame(&good).unwrap();
    }
    assert!(stages.len() >= 3, "flew through stages {stages:?}");
    assert!(taken > 1000, "{taken} commands taken");
    // The pair existed: values inside the process's own bound the model refuses, now at the
    // check, counted as out of range, instead of in the step.
    assert!(
        refused_by_model > 100,
        "{refused_by_model} refused by the model's limits"
    );
}
