//! Shared test fixtures: the real gain table and constants from `fsw/data`, and small
//! guidance/estimator tables built here (the generated `commands.csv` and
//! `estimator_gains.csv` are the trajectory tool's; these tests must not depend on them).

#![allow(dead_code)]

use zulu_fsw::{EstimatorTable, FswConfig, FswParams, GainTable, GuidanceProfile, TimeTable};
pub use zulu_msgs::{SensorFrame, Time};

pub fn data_dir() -> std::path::PathBuf {
    FswParams::source_dir()
}

/// A hand-made profile: theta/gamma commands, stage-1 thrust 2 x 450,308 lbf from 5 s to
/// 90.5 s, thrust3 from 90.5 s (overlap before the 91.2 s separation) to 310 s, then zero.
pub fn guidance() -> GuidanceProfile {
    let rows: Vec<(f64, [f64; 6])> = vec![
        (0.0, [48.766, 45.0, 0.0, 0.0, 0.0, 12800.0]),
        (4.99, [48.766, 26.0, 0.0, 0.0, 0.0, 12800.0]),
        (5.0, [48.766, 26.0, 450_308.0, 450_308.0, 0.0, 12800.0]),
        (30.0, [62.78, 57.9, 450_308.0, 450_308.0, 0.0, 10600.0]),
        (90.5, [30.0, 28.0, 400_000.0, 400_000.0, 0.0, 6200.0]),
        (90.6, [30.0, 28.0, 400_000.0, 400_000.0, 370_000.0, 6190.0]),
        (91.2, [30.0, 28.0, 0.0, 0.0, 370_000.0, 5302.8]),
        (100.0, [28.0, 27.0, 0.0, 0.0, 370_000.0, 4932.0]),
        (170.0, [10.0, 10.0, 0.0, 0.0, 370_000.0, 1988.5]),
        (170.01, [10.0, 10.0, 0.0, 0.0, 87_000.0, 1593.1]),
        (310.0, [0.0, 0.0, 0.0, 0.0, 87_000.0, 459.0]),
        (310.1, [0.0, 0.0, 0.0, 0.0, 0.0, 459.0]),
        (400.0, [0.0, 0.0, 0.0, 0.0, 0.0, 459.0]),
    ];
    let (t, r): (Vec<f64>, Vec<[f64; 6]>) = rows.into_iter().unzip();
    GuidanceProfile::from_table(TimeTable::new("test guidance", t, r).unwrap()).unwrap()
}

/// T30 values (seed l.770, l.769): Cz_alpha -0.3678/deg, Cy_beta -0.062/deg; cz0 is the
/// intercept, taken 0 here.
pub fn estimator() -> EstimatorTable {
    let t = vec![0.0, 100.0, 400.0];
    let r = vec![
        [-0.3678, 0.0, -0.062],
        [-0.10, 0.0, -0.02],
        [-0.10, 0.0, -0.02],
    ];
    EstimatorTable::from_table(TimeTable::new("test estimator", t, r).unwrap()).unwrap()
}

pub fn gains() -> GainTable {
    GainTable::load(&data_dir().join("fcs_gains.csv")).unwrap()
}

pub fn params() -> FswParams {
    let constants = FswParams::load_constants(&data_dir().join("fsw_params.toml")).unwrap();
    FswParams::from_parts(gains(), guidance(), estimator(), constants).unwrap()
}

pub fn fsw() -> zulu_fsw::FlightSoftware {
    zulu_fsw::FlightSoftware::new(params(), FswConfig::default()).unwrap()
}

/// The error text `FlightSoftware::new` gives for `cfg` (the test's config must be refused).
pub fn config_error(cfg: FswConfig) -> String {
    match zulu_fsw::FlightSoftware::new(params(), cfg) {
        Ok(_) => panic!("the config was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The engines' pitch mount (fsw_params.toml, seed 0.7 deg): gimbal commands are about it.
pub fn mount() -> f64 {
    0.7f64.to_radians()
}

/// Every command of `c` finite and inside its limit: gimbals within +/-5 deg of the mount
/// (pitch) or of zero (yaw), RCS throttles within +/-1.
pub fn within_limits(c: &zulu_msgs::ActuatorCommand) -> bool {
    let five = 5f64.to_radians() + 1e-12;
    c.gimbal_pitch_cmd_rad
        .iter()
        .all(|d| d.is_finite() && (d - mount()).abs() <= five)
        && c.gimbal_yaw_cmd_rad
            .iter()
            .all(|d| d.is_finite() && d.abs() <= five)
        && c.rcs_throttle
            .iter()
            .all(|u| u.is_finite() && u.abs() <= 1.0)
}

/// A plausible frame `k` at 100 Hz in planar flight along north: attitude on the command
/// profile, alpha = theta - gamma, qbar from the altitude.
pub fn frame(k: u64) -> SensorFrame {
    let t = k as f64 * 0.01;
    let g = guidance().at(t);
    let v = 1270.0;
    let gamma = g.gamma_cmd_rad;
    let stage = if t < 91.2 {
        1
    } else if t < 170.0 {
        2
    } else {
        3
    };
    let on = [
        (5.0..91.2).contains(&t),
        (5.0..91.2).contains(&t),
        t >= 90.6,
    ];
    SensorFrame {
        seq: k,
        stamp: Time::from_secs_f64(t),
        gyro_rate_rad_s: [0.0; 3],
        accel_specific_force_ft_s2: [84.0, 0.0, -2.0],
        nav_euler_rad: [0.0, g.theta_cmd_rad, 0.0],
        nav_vel_ned_ft_s: [v * gamma.cos(), 0.0, -v * gamma.sin()],
        nav_lat_rad: 0.0,
        nav_lon_rad: 0.0,
        nav_alt_ft: 43_000.0 + 300.0 * t,
        nav_gamma_rad: gamma,
        nav_heading_rad: 0.0,
        gimbal_pitch_rad: [0.7f64.to_radians(); 3],
        gimbal_yaw_rad: [0.0; 3],
        engine_on: on,
        stage,
    }
}
