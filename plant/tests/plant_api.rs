//! The frame-level API on the analytic Zulu-like vehicle: staging only on command, exact
//! jettisoned masses, typed errors for bad input, bit-exact determinism, actuator limits.

use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::zulu_like;
use zulu_plant::config::GustConfig;
use zulu_plant::{Plant, PlantConfig, PlantError};

const DT: f64 = 0.01;
const MOUNT: f64 = 0.7 * std::f64::consts::PI / 180.0;

fn plant(config: PlantConfig) -> Plant {
    Plant::from_model(zulu_like(), config, DT).unwrap()
}

/// Gimbals at the mount, RCS off, no events.
fn neutral() -> ActuatorCommand {
    ActuatorCommand {
        gimbal_pitch_cmd_rad: [MOUNT; 3],
        ..Default::default()
    }
}

/// A crude open-loop FSW: hold the mounts, ignite at 5 s, then raise each event level at the
/// given times (None = never). Returns the command for time `t`.
fn fsw(t: f64, sep1: Option<f64>, sep2: Option<f64>) -> ActuatorCommand {
    let mut c = neutral();
    c.ignite_stage1 = Flag::new(t >= 5.0);
    c.separate_stage1 = Flag::new(sep1.is_some_and(|s| t >= s));
    c.ignite_stage2 = Flag::new(sep1.is_some_and(|s| t >= s));
    c.separate_stage2 = Flag::new(sep2.is_some_and(|s| t >= s));
    c.ignite_stage3 = Flag::new(sep2.is_some_and(|s| t >= s));
    c
}

fn run_until(p: &mut Plant, t_end: f64, sep1: Option<f64>, sep2: Option<f64>) {
    while p.time_s() < t_end - 1e-9 {
        let c = fsw(p.time_s(), sep1, sep2);
        p.step_frame(&c).unwrap();
    }
}

#[test]
fn first_frame_and_release_state() {
    let p = plant(PlantConfig::default());
    assert_eq!(p.frame(), 0);
    assert_eq!(p.time_s(), 0.0);
    let s = p.sensors();
    let t = p.truth();
    assert_eq!(s.seq, 0);
    assert_eq!(s.stage, 1);
    assert!((s.nav_alt_ft - 43_031.0).abs() < 1e-6, "{}", s.nav_alt_ft);
    assert!((s.nav_gamma_rad.to_degrees() - 45.034).abs() < 1e-9);
    assert!(s.nav_heading_rad.abs() < 1e-12);
    assert!((s.nav_euler_rad[1].to_degrees() - 49.766).abs() < 1e-9);
    assert!((t.vel_ft_s - 436.7).abs() < 1e-9);
    // alpha = theta - gamma with no wind: 4.732 deg (seed: a0 = 4.73 deg).
    assert!(
        (t.alpha_rad.to_degrees() - 4.732).abs() < 1e-3,
        "{}",
        t.alpha_rad.to_degrees()
    );
    assert!(t.downrange_nmi.abs() < 1e-9 && t.crossrange_nmi.abs() < 1e-9);
    assert_eq!(t.thrust_lbf, [0.0; 3]);
    assert_eq!(s.engine_on.map(Flag::is_set), [false; 3]);
    assert_eq!(s.gimbal_pitch_rad[..2], [MOUNT, MOUNT]);
    // Specific force before ignition: aero only, mostly drag (-x) and lift (-z).
    assert!(s.accel_specific_force_ft_s2[0] < 0.0 && s.accel_specific_force_ft_s2[2] < 0.0);
    // 48 psf at release (seed-analysis envelope: 48 +/- 3 psf).
    assert!((t.qbar_psf - 48.0).abs() < 3.0, "qbar {}", t.qbar_psf);
}

/// Staging on command: the mass drops by exactly each jettisoned mass, and the stage, the
/// engine set and the thrust switch.
#[test]
fn staging_drops_exactly_the_jettisoned_masses() {
    let mut p = plant(PlantConfig::default());
    run_until(&mut p, 91.2, Some(91.2), Some(170.0));
    // The stage-1 engines burned out at 91 s: from here until separation the mass is constant.
    assert_eq!(p.sensors().stage, 1);
    let before = p.state().body.mass_slug;
    assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    p.step_frame(&fsw(p.time_s(), Some(91.2), Some(170.0)))
        .unwrap();
    let after = p.state().body.mass_slug;
    assert_eq!(p.sensors().stage, 2);
    // Stage 2 ignited in the same frame: it burned for 10 ms (T / (Isp g0) * dt).
    let burned = 380_000.0 / (270.0 * 32.174) * DT;
    assert!(
        (before - after - 826.6 - burned).abs() < 1e-9,
        "drop {}",
        before - after
    );
    assert!(p.sensors().engine_on[2].is_set() && !p.sensors().engine_on[0].is_set());
    assert!((p.truth().thrust_lbf[2] - 380_000.0).abs() < 1e-6);
    // Stage 2 burns out at 91.2 + 75 s; separation at 170 s drops exactly 395.4.
    run_until(&mut p, 170.0, Some(91.2), Some(170.0));
    let before = p.state().body.mass_slug;
    let mut c = fsw(p.time_s(), Some(91.2), Some(170.0));
    c.ignite_stage3 = Flag::FALSE; // separate only, ignite a frame later
    p.step_frame(&c).unwrap();
    assert_eq!(p.sensors().stage, 3);
    assert!((before - p.state().body.mass_slug - 395.4).abs() < 1e-9);
    assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    // The stage-3 engine starts at its mount.
    assert!((p.sensors().gimbal_pitch_rad[2] - MOUNT).abs() < 1e-12);
    p.step_frame(&fsw(p.time_s(), Some(91.2), Some(170.0)))
        .unwrap();
    assert!((p.truth().thrust_lbf[2] - 88_000.0).abs() < 1e-6);
    // Cutoff shuts it down for good.
    let mut c = fsw(p.time_s(), Some(91.2), Some(170.0));
    c.cutoff = Flag::TRUE;
    p.step_frame(&c).unwrap();
    assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    let m = p.state().body.mass_slug;
    c.cutoff = Flag::FALSE;
    p.step_frame(&c).unwrap();
    assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    assert_eq!(p.state().body.mass_slug, m);
}

/// A FSW that never commands separation never separates: stage 1 stays, its engines burn
/// out, and the later stages' levels (stage-2 separation, stage-3 ignition) do nothing.
#[test]
fn no_separation_without_the_command() {
    let mut p = plant(PlantConfig::default());
    while p.time_s() < 120.0 {
        let mut c = fsw(p.time_s(), None, None);
        c.ignite_stage3 = Flag::new(p.time_s() > 100.0);
        c.separate_stage2 = Flag::new(p.time_s() > 100.0); // not applicable while stage 1 flies
        p.step_frame(&c).unwrap();
        assert_eq!(p.sensors().stage, 1, "separated at {}", p.time_s());
    }
    let t = p.truth();
    assert_eq!(t.thrust_lbf, [0.0; 3]);
    // Mass: release minus the stage-1 propellant only (2 engines, 86 s), nothing jettisoned.
    let burned = 2.0 * 324_000.0 / (260.0 * 32.174) * 86.0;
    // Within one 1 ms substep of flow (0.077 slug): the burnout falls inside an RK4 substep.
    assert!(
        (t.mass_slug - (12_800.0 - burned)).abs() < 0.08,
        "mass {} vs {}",
        t.mass_slug,
        12_800.0 - burned
    );
}

/// The stage-2 core engine may ignite while stage 1 is still attached (the seed ignites it a
/// little before the stage-1 burnout); it keeps burning, on its own ignition clock, through
/// the separation. The stage-3 engine cannot ignite before the second separation.
#[test]
fn core_engine_ignites_before_separation_and_keeps_burning() {
    let mut p = plant(PlantConfig::default());
    let cmd = |t: f64| {
        let mut c = fsw(t, None, None);
        c.ignite_stage2 = Flag::new(t >= 85.0);
        c.separate_stage1 = Flag::new(t >= 91.2);
        c.ignite_stage3 = Flag::new(t >= 85.0);
        c
    };
    while p.time_s() < 85.0 - 1e-9 {
        p.step_frame(&cmd(p.time_s())).unwrap();
    }
    p.step_frame(&cmd(p.time_s())).unwrap();
    assert_eq!(p.sensors().stage, 1);
    assert_eq!(p.sensors().engine_on.map(Flag::is_set), [true, true, true]);
    assert_eq!(p.state().engines[2].ignition_time_s, Some(85.0));
    while p.time_s() < 91.2 + 0.05 {
        p.step_frame(&cmd(p.time_s())).unwrap();
    }
    assert_eq!(p.sensors().stage, 2);
    assert_eq!(
        p.sensors().engine_on.map(Flag::is_set),
        [false, false, true]
    );
    assert_eq!(p.state().engines[2].ignition_time_s, Some(85.0));
    // The core burns 75 s from 85 s: out at 160 s; no stage-3 thrust while stage 2 flies.
    while p.time_s() < 165.0 {
        p.step_frame(&cmd(p.time_s())).unwrap();
    }
    assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    assert!(!p.state().events.ignite_stage3);
}

/// No ignition command, no thrust; ignition at 5 s gives thrust from 5 s.
#[test]
fn engines_light_only_on_command() {
    let mut p = plant(PlantConfig::default());
    for _ in 0..1000 {
        p.step_frame(&neutral()).unwrap();
        assert_eq!(p.truth().thrust_lbf, [0.0; 3]);
    }
    assert_eq!(p.state().body.mass_slug, 12_800.0);
    let mut c = neutral();
    c.ignite_stage1 = Flag::TRUE;
    p.step_frame(&c).unwrap();
    assert_eq!(p.truth().thrust_lbf, [324_000.0, 324_000.0, 0.0]);
    assert_eq!(p.sensors().engine_on.map(Flag::is_set), [true, true, false]);
}

/// Bad commands are typed errors and leave the state exactly as it was.
#[test]
fn bad_commands_are_typed_errors_and_change_nothing() {
    let mut p = plant(PlantConfig::default());
    p.step_frame(&neutral()).unwrap();
    let before = *p.state();
    let cases: Vec<(ActuatorCommand, &str)> = vec![
        (
            ActuatorCommand {
                gimbal_pitch_cmd_rad: [f64::NAN, MOUNT, MOUNT],
                ..neutral()
            },
            "nan",
        ),
        (
            ActuatorCommand {
                gimbal_yaw_cmd_rad: [0.0, f64::INFINITY, 0.0],
                ..neutral()
            },
            "inf",
        ),
        (
            ActuatorCommand {
                rcs_throttle: [0.0, f64::NAN],
                ..neutral()
            },
            "nan",
        ),
        (
            ActuatorCommand {
                rcs_throttle: [1.5, 0.0],
                ..neutral()
            },
            "range",
        ),
        (
            ActuatorCommand {
                gimbal_pitch_cmd_rad: [MOUNT + 0.2, MOUNT, MOUNT],
                ..neutral()
            },
            "range",
        ),
        (
            ActuatorCommand {
                gimbal_yaw_cmd_rad: [0.0, -0.1, 0.0],
                ..neutral()
            },
            "range",
        ),
        (
            ActuatorCommand {
                gimbal_pitch_cmd_rad: [MOUNT, MOUNT, 2.0],
                ..neutral()
            },
            "range",
        ),
    ];
    for (cmd, kind) in cases {
        let e = p.step_frame(&cmd).unwrap_err();
        match (kind, &e) {
            ("nan" | "inf", PlantError::NonFiniteCommand { .. }) => {}
            ("range", PlantError::CommandOutOfRange { .. }) => {}
            _ => panic!("{kind}: unexpected {e:?}"),
        }
        assert!(!e.to_string().is_empty());
        assert_eq!(
            *p.state(),
            before,
            "state changed by a rejected command ({e})"
        );
    }
    assert_eq!(p.frame(), 1);
    // The error names the field and index.
    let e = p
        .step_frame(&ActuatorCommand {
            rcs_throttle: [0.0, -2.0],
            ..neutral()
        })
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "actuator command field `rcs_throttle[1]` = -2 is outside [-1, 1]"
    );
}

#[test]
fn bad_construction_is_a_typed_error() {
    assert!(matches!(
        Plant::from_model(zulu_like(), PlantConfig::default(), 0.0),
        Err(PlantError::FrameDt(_))
    ));
    assert!(matches!(
        Plant::from_model(zulu_like(), PlantConfig::default(), f64::NAN),
        Err(PlantError::FrameDt(_))
    ));
    let bad = PlantConfig {
        substep_s: 0.5,
        ..Default::default()
    };
    match Plant::from_model(zulu_like(), bad, DT) {
        Err(PlantError::Config(e)) => assert_eq!(e.key, "substep_s"),
        other => panic!("{other:?}"),
    }
    let mut v = zulu_like();
    v.release.mass_slug = -1.0;
    assert!(matches!(
        Plant::from_model(v, PlantConfig::default(), DT),
        Err(PlantError::Vehicle(_))
    ));
    let mut v = zulu_like();
    v.stages[1].engines[2].as_mut().unwrap().isp_s = 0.0;
    assert!(matches!(
        Plant::from_model(v, PlantConfig::default(), DT),
        Err(PlantError::Vehicle(_))
    ));
}

/// Everything on (turbulence, shear, a gust, sensor noise, dispersions): two plants fed the
/// same commands are bit-identical; another turbulence seed is not.
#[test]
fn same_inputs_give_bit_identical_states() {
    let mut config = PlantConfig::default();
    config.wind.turbulence.enabled = true;
    config.wind.shear.enabled = true;
    config.wind.gusts.push(GustConfig {
        start_s: 2.0,
        duration_s: 1.0,
        peak_ned_ft_s: [0.0, 30.0, 5.0],
    });
    config.sensors.enabled = true;
    config.sensors.gyro_noise_rad_s = 1e-4;
    config.sensors.gyro_bias_rad_s = 1e-4;
    config.sensors.accel_noise_ft_s2 = 0.1;
    config.dispersions.cg_offset_ft[0] = [0.0, 0.5, 0.0];
    config.dispersions.disturbance_torque_ft_lbf[0] = [0.0, 0.0, 1000.0];
    config.dispersions.thrust_scale = [1.01, 0.99, 1.0];
    let mut a = plant(config.clone());
    let mut b = plant(config.clone());
    config.wind.turbulence.seed = 99;
    let mut c = plant(config);
    for k in 0..800 {
        let mut cmd = fsw(a.time_s(), None, None);
        cmd.gimbal_pitch_cmd_rad[0] = MOUNT + 0.02 * (k as f64 * 0.05).sin();
        cmd.rcs_throttle = [0.3, -0.2];
        a.step_frame(&cmd).unwrap();
        b.step_frame(&cmd).unwrap();
        c.step_frame(&cmd).unwrap();
    }
    assert_eq!(a.state(), b.state());
    let (ta, tb) = (a.truth(), b.truth());
    // Debug prints each f64 in its shortest round-trip form: equal text = equal bits.
    let bits = |t: &zulu_msgs::PlantTruth| format!("{t:?}");
    assert_eq!(bits(&ta), bits(&tb));
    assert_eq!(a.sensors(), b.sensors());
    assert_ne!(a.state().body.r_eci_ft, c.state().body.r_eci_ft);
    // The turbulence did something, and the wind shows in the truth.
    assert!(ta.wind_ned_ft_s[1] > 10.0, "{:?}", ta.wind_ned_ft_s);
}

/// Through the API: commands alternating between the travel limits move the gimbals at no
/// more than 25 deg/s and never beyond mount +/- 5 deg.
#[test]
fn gimbal_rate_and_position_limits_hold_in_flight() {
    let mut p = plant(PlantConfig::default());
    let lim = 5f64.to_radians();
    let rate = 25f64.to_radians();
    let mut last = p.sensors().gimbal_pitch_rad;
    let mut last_yaw = p.sensors().gimbal_yaw_rad;
    let mut reached = false;
    for k in 0..600 {
        let up = (k / 100) % 2 == 0;
        let mut c = neutral();
        c.gimbal_pitch_cmd_rad = if up {
            [MOUNT + lim, MOUNT - lim, MOUNT]
        } else {
            [MOUNT - lim, MOUNT + lim, MOUNT]
        };
        c.gimbal_yaw_cmd_rad = if up {
            [lim, -lim, 0.0]
        } else {
            [-lim, lim, 0.0]
        };
        p.step_frame(&c).unwrap();
        let g = p.sensors().gimbal_pitch_rad;
        let y = p.sensors().gimbal_yaw_rad;
        for s in 0..2 {
            assert!(((g[s] - last[s]) / DT).abs() <= rate * (1.0 + 1e-9));
            assert!(((y[s] - last_yaw[s]) / DT).abs() <= rate * (1.0 + 1e-9));
            assert!((g[s] - MOUNT).abs() <= lim + 1e-12 && y[s].abs() <= lim + 1e-12);
            reached |= (g[s] - MOUNT).abs() > lim - 1e-6;
        }
        last = g;
        last_yaw = y;
    }
    assert!(reached, "the limit was never reached");
}

/// The combined output the plant process publishes is bit for bit the two separate ones, with
/// sensor noise on (the noise is state, drawn per frame) and through both staging events.
#[test]
fn sensors_and_truth_are_sensors_and_truth_bit_for_bit() {
    let mut config = PlantConfig::default();
    config.sensors.enabled = true;
    config.sensors.gyro_noise_rad_s = 2e-4;
    config.sensors.accel_bias_ft_s2 = 0.03;
    config.sensors.nav_altitude_noise_ft = 10.0;
    let mut p = plant(config);
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for k in 0..12_000 {
        let t = p.time_s();
        if k % 7 == 0 {
            let (s, tr) = p.sensors_and_truth();
            assert_eq!(s, p.sensors(), "sensor frame at {t} s");
            assert_eq!(tr, p.truth(), "truth at {t} s");
            assert_eq!(
                bits(&s.accel_specific_force_ft_s2),
                bits(&p.sensors().accel_specific_force_ft_s2)
            );
            assert_eq!(tr.qbar_psf.to_bits(), p.truth().qbar_psf.to_bits());
        }
        p.step_frame(&fsw(t, Some(60.0), Some(100.0))).unwrap();
    }
    assert_eq!(p.truth().stage, 3, "flown through both separations");
}
