//! What the flight computer's sensors read, and the truth record, at one plant state.
//!
//! * Rate gyros: inertial body rates (+ bias + noise when enabled).
//! * Accelerometer at `accelerometer_ft` (seed Init.m: (-225, 0, 0) ft): specific force
//!   `F/m + w' x rho + w x (w x rho)`, `rho` = sensor - CG (seed Fig. 3.4).
//! * Navigation: Euler angles of the body w.r.t. local geodetic NED (3-2-1), earth-relative
//!   velocity in NED, geodetic latitude / longitude / altitude (WGS-84), and the flight-path
//!   angle and heading of the earth-relative velocity (seed Fig. 3.3).
//! * Gimbal feedback: actual actuator positions; `engine_on` when thrust > 0.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use zulu_msgs::{Flag, Padding, PlantTruth, SensorFrame, Time, ENGINE_SLOTS};

use crate::dynamics::{derivative, substep_frame, Loads};
use crate::env::earth::{self, FT_PER_NMI, WGS84_A_FT};
use crate::model::Model;
use crate::state::PlantState;

/// Navigation quantities of a state, noise-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Navigation {
    pub euler_rad: [f64; 3],
    pub vel_ned_ft_s: [f64; 3],
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub alt_ft: f64,
    pub gamma_rad: f64,
    pub heading_rad: f64,
    pub downrange_nmi: f64,
    pub crossrange_nmi: f64,
}

/// Euler angles phi, theta, psi (3-2-1) of the rotation `c_body_ned` (NED to body).
pub fn euler_321(c_body_ned: &Matrix3<f64>) -> [f64; 3] {
    let c = c_body_ned;
    [
        c[(1, 2)].atan2(c[(2, 2)]),
        (-c[(0, 2)]).clamp(-1.0, 1.0).asin(),
        c[(0, 1)].atan2(c[(0, 0)]),
    ]
}

/// NED-to-body rotation of Euler angles phi, theta, psi (3-2-1).
pub fn dcm_body_from_ned(euler_rad: &[f64; 3]) -> Matrix3<f64> {
    let (sf, cf) = euler_rad[0].sin_cos();
    let (st, ct) = euler_rad[1].sin_cos();
    let (sp, cp) = euler_rad[2].sin_cos();
    Matrix3::new(
        ct * cp,
        ct * sp,
        -st,
        sf * st * cp - cf * sp,
        sf * st * sp + cf * cp,
        sf * ct,
        cf * st * cp + sf * sp,
        cf * st * sp - sf * cp,
        cf * ct,
    )
}

/// The navigation solution of `s` (exact: the truth the sensors add noise to).
pub fn navigation(model: &Model, s: &PlantState) -> Navigation {
    let rb = &s.body;
    let c_ecef_eci = earth::dcm_ecef_from_eci(if model.omega_earth_rad_s != 0.0 {
        s.t_s
    } else {
        0.0
    });
    let r_ecef = c_ecef_eci * rb.r_eci_ft;
    let geo = earth::ecef_to_geodetic(&r_ecef);
    let c_ned_ecef = earth::dcm_ned_from_ecef(geo.lat_rad, geo.lon_rad);
    let w_e = Vector3::new(0.0, 0.0, model.omega_earth_rad_s);
    let v_ned = c_ned_ecef * (c_ecef_eci * (rb.v_eci_ft_s - w_e.cross(&rb.r_eci_ft)));
    let c_eci_body = UnitQuaternion::new_unchecked(rb.q_body_to_eci)
        .to_rotation_matrix()
        .into_inner();
    let c_body_ned = (c_ned_ecef * c_ecef_eci * c_eci_body).transpose();
    let horizontal = (v_ned.x * v_ned.x + v_ned.y * v_ned.y).sqrt();
    let up = r_ecef.normalize();
    let along = up.dot(&model.release_dir_ecef);
    let across = up.dot(&model.release_right_ecef);
    let radial = up.dot(&model.release_up_ecef);
    Navigation {
        euler_rad: euler_321(&c_body_ned),
        vel_ned_ft_s: [v_ned.x, v_ned.y, v_ned.z],
        lat_rad: geo.lat_rad,
        lon_rad: geo.lon_rad,
        alt_ft: geo.alt_ft,
        gamma_rad: (-v_ned.z).atan2(horizontal),
        heading_rad: v_ned.y.atan2(v_ned.x),
        downrange_nmi: along.atan2(radial) * WGS84_A_FT / FT_PER_NMI,
        crossrange_nmi: across.clamp(-1.0, 1.0).asin() * WGS84_A_FT / FT_PER_NMI,
    }
}

/// Loads at the state, plus the accelerometer's specific force (body, ft/s^2, noise-free).
pub fn loads_and_specific_force(model: &Model, s: &PlantState) -> (Loads, [f64; 3]) {
    let frame = substep_frame(model, s, &s.body, s.t_s, 0.0);
    let (rate, l) = derivative(model, s, &frame, &s.body, s.t_s);
    let w = s.body.omega_body_rad_s;
    let a = &model.vehicle.accelerometer_ft;
    let rho = Vector3::new(
        a[0] - l.mass.cg_ft[0],
        a[1] - l.mass.cg_ft[1],
        a[2] - l.mass.cg_ft[2],
    );
    let f =
        l.force_body_lbf / s.body.mass_slug + rate.omega_dot.cross(&rho) + w.cross(&w.cross(&rho));
    (l, [f.x, f.y, f.z])
}

fn engine_positions(s: &PlantState) -> ([f64; ENGINE_SLOTS], [f64; ENGINE_SLOTS]) {
    let mut p = [0.0; ENGINE_SLOTS];
    let mut y = [0.0; ENGINE_SLOTS];
    for k in 0..ENGINE_SLOTS {
        p[k] = s.engines[k].pitch_rad;
        y[k] = s.engines[k].yaw_rad;
    }
    (p, y)
}

/// Total angle of attack: between the body x axis and the air-relative velocity (rad).
pub fn total_angle_of_attack_rad(v_air_body: &[f64; 3]) -> f64 {
    let [u, v, w] = *v_air_body;
    (v * v + w * w).sqrt().atan2(u)
}

/// The sensor frame of state `s` (sequence number = frames stepped).
pub fn sensors(model: &Model, s: &PlantState) -> SensorFrame {
    let mut frame = sensors_without_faults(model, s);
    crate::faults::apply_to_sensors(&model.config.faults, &s.faults, s.t_s, &mut frame);
    frame
}

/// The sensor frame of state `s` as healthy sensors give it (their noise and biases, none of
/// the scripted faults): what a stuck channel holds.
pub fn sensors_without_faults(model: &Model, s: &PlantState) -> SensorFrame {
    let nav = navigation(model, s);
    let (l, f) = loads_and_specific_force(model, s);
    let mut frame = sensor_frame(s, &nav, &l, f);
    fixed_errors(model, &mut frame);
    frame
}

/// The deterministic per-axis sensor errors (`sensors.*_fixed_*`, `*_scale_factor`), each
/// applied only when non-zero: an undispersed frame is bit for bit unchanged.
fn fixed_errors(model: &Model, frame: &mut SensorFrame) {
    let c = &model.config.sensors;
    for k in 0..3 {
        if c.gyro_scale_factor[k] != 0.0 {
            frame.gyro_rate_rad_s[k] *= 1.0 + c.gyro_scale_factor[k];
        }
        if c.gyro_bias_fixed_rad_s[k] != 0.0 {
            frame.gyro_rate_rad_s[k] += c.gyro_bias_fixed_rad_s[k];
        }
        if c.accel_scale_factor[k] != 0.0 {
            frame.accel_specific_force_ft_s2[k] *= 1.0 + c.accel_scale_factor[k];
        }
        if c.accel_bias_fixed_ft_s2[k] != 0.0 {
            frame.accel_specific_force_ft_s2[k] += c.accel_bias_fixed_ft_s2[k];
        }
    }
}

/// The sensor frame and the truth record of state `s`, bit for bit those of [`sensors`] and
/// [`truth`], with the navigation solution and the loads evaluated once for both (they are
/// most of the cost of each; the plant publishes both every frame).
pub fn sensors_and_truth(model: &Model, s: &PlantState) -> (SensorFrame, PlantTruth) {
    let nav = navigation(model, s);
    let (l, f) = loads_and_specific_force(model, s);
    let mut frame = sensor_frame(s, &nav, &l, f);
    fixed_errors(model, &mut frame);
    crate::faults::apply_to_sensors(&model.config.faults, &s.faults, s.t_s, &mut frame);
    (frame, truth_record(s, &nav, &l, f))
}

fn sensor_frame(s: &PlantState, nav: &Navigation, l: &Loads, f: [f64; 3]) -> SensorFrame {
    let e = &s.sensor_errors;
    let w = s.body.omega_body_rad_s;
    let (gp, gy) = engine_positions(s);
    let mut engine_on = [Flag::FALSE; ENGINE_SLOTS];
    for k in 0..ENGINE_SLOTS {
        engine_on[k] = Flag::new(l.thrust_lbf[k] > 0.0);
    }
    SensorFrame {
        seq: s.frame,
        stamp: Time::from_secs_f64(s.t_s),
        gyro_rate_rad_s: [0, 1, 2].map(|k| w[k] + e.gyro_bias_rad_s[k] + e.gyro_noise_rad_s[k]),
        accel_specific_force_ft_s2: [0, 1, 2]
            .map(|k| f[k] + e.accel_bias_ft_s2[k] + e.accel_noise_ft_s2[k]),
        nav_euler_rad: [0, 1, 2].map(|k| nav.euler_rad[k] + e.nav_euler_noise_rad[k]),
        nav_vel_ned_ft_s: [0, 1, 2].map(|k| nav.vel_ned_ft_s[k] + e.nav_vel_noise_ft_s[k]),
        nav_lat_rad: nav.lat_rad,
        nav_lon_rad: nav.lon_rad,
        nav_alt_ft: nav.alt_ft + e.nav_alt_noise_ft,
        nav_gamma_rad: nav.gamma_rad,
        nav_heading_rad: nav.heading_rad,
        gimbal_pitch_rad: gp,
        gimbal_yaw_rad: gy,
        engine_on,
        stage: s.stage as u8 + 1,
        _pad0: Padding::ZERO,
    }
}

/// The truth record of state `s`.
pub fn truth(model: &Model, s: &PlantState) -> PlantTruth {
    let nav = navigation(model, s);
    let (l, f) = loads_and_specific_force(model, s);
    truth_record(s, &nav, &l, f)
}

fn truth_record(s: &PlantState, nav: &Navigation, l: &Loads, f: [f64; 3]) -> PlantTruth {
    let rb = &s.body;
    let q = rb.q_body_to_eci;
    let (gp, gy) = engine_positions(s);
    let i = &l.mass.inertia_slug_ft2;
    PlantTruth {
        seq: s.frame,
        stamp: Time::from_secs_f64(s.t_s),
        stage: s.stage as u8 + 1,
        _pad0: Padding::ZERO,
        pos_eci_ft: [rb.r_eci_ft.x, rb.r_eci_ft.y, rb.r_eci_ft.z],
        vel_eci_ft_s: [rb.v_eci_ft_s.x, rb.v_eci_ft_s.y, rb.v_eci_ft_s.z],
        quat_body_to_eci: [q.w, q.i, q.j, q.k],
        omega_body_rad_s: [
            rb.omega_body_rad_s.x,
            rb.omega_body_rad_s.y,
            rb.omega_body_rad_s.z,
        ],
        lat_rad: nav.lat_rad,
        lon_rad: nav.lon_rad,
        alt_ft: nav.alt_ft,
        vel_ft_s: Vector3::from(nav.vel_ned_ft_s).norm(),
        vel_inertial_ft_s: rb.v_eci_ft_s.norm(),
        mach: l.air.mach,
        qbar_psf: l.air.qbar_psf,
        qalpha_psf_deg: l.air.qbar_psf
            * total_angle_of_attack_rad(&l.air.v_air_body_ft_s).to_degrees(),
        alpha_rad: l.air.alpha_rad,
        beta_rad: l.air.beta_rad,
        gamma_rad: nav.gamma_rad,
        heading_rad: nav.heading_rad,
        euler_rad: nav.euler_rad,
        downrange_nmi: nav.downrange_nmi,
        crossrange_nmi: nav.crossrange_nmi,
        mass_slug: rb.mass_slug,
        cg_ft: l.mass.cg_ft,
        inertia_slug_ft2: [i[0], i[1], i[2]],
        thrust_lbf: l.thrust_lbf,
        gimbal_pitch_rad: gp,
        gimbal_yaw_rad: gy,
        rcs_lbf: l.rcs_lbf,
        accel_ft_s2: f,
        wind_ned_ft_s: l.air.wind_ned_ft_s,
    }
}
