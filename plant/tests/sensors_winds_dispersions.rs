//! Sensors (accelerometer lever arm, gyros, navigation frames, downrange/crossrange), winds
//! (shear, gusts) and dispersions (thrust and aero scales, CG offset, disturbance torque),
//! each against a hand calculation on the analytic vehicle.

use std::sync::Arc;

use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::{zulu_like, LinearAero, LinearMass};
use zulu_plant::config::{GustConfig, ShearConfig};
use zulu_plant::env::earth::{FT_PER_NMI, WGS84_A_FT};
use zulu_plant::plant::initial_state;
use zulu_plant::sensors::navigation;
use zulu_plant::vehicle_model::{Damping, MassProps, VehicleModel};
use zulu_plant::{Model, Plant, PlantConfig};

const DT: f64 = 0.01;
const MOUNT: f64 = 0.7 * std::f64::consts::PI / 180.0;

fn neutral() -> ActuatorCommand {
    ActuatorCommand {
        gimbal_pitch_cmd_rad: [MOUNT; 3],
        ..Default::default()
    }
}

const PROPS: MassProps = MassProps {
    mass_slug: 12_800.0,
    inertia_slug_ft2: [2.0e5, 2.0e6, 2.1e6, 0.0, 0.0, 0.0],
    cg_ft: [-228.19, 0.0, 0.0],
};

/// No aero, constant diagonal mass properties, 2,000,000 ft up.
fn vacuum() -> VehicleModel {
    let mut v = zulu_like();
    for s in v.stages.iter_mut() {
        s.aero = Arc::new(LinearAero::default());
        s.damping = Damping::default();
    }
    v.mass = Arc::new(LinearMass {
        light: PROPS,
        heavy: PROPS,
    });
    v.release.alt_ft = 2.0e6;
    v.release.omega_body_rad_s = [0.0; 3];
    v
}

/// Pure yaw at 0.5 rad/s in free fall: the accelerometer, 3.19 ft ahead of the CG, reads only
/// the centripetal term -w^2 rho_x; the gyros read the rate.
#[test]
fn accelerometer_reads_the_centripetal_lever_arm_term() {
    let mut v = vacuum();
    v.release.omega_body_rad_s = [0.0, 0.0, 0.5];
    let p = Plant::from_model(v, PlantConfig::default(), DT).unwrap();
    let s = p.sensors();
    let rho_x = -225.0 - (-228.19);
    assert!(
        (s.accel_specific_force_ft_s2[0] + 0.25 * rho_x).abs() < 1e-9,
        "{:?}",
        s.accel_specific_force_ft_s2
    );
    assert!(
        s.accel_specific_force_ft_s2[1].abs() < 1e-9
            && s.accel_specific_force_ft_s2[2].abs() < 1e-9
    );
    assert_eq!(s.gyro_rate_rad_s, [0.0, 0.0, 0.5]);
    assert_eq!(p.truth().accel_ft_s2, s.accel_specific_force_ft_s2);
}

/// Both RCS jets at +1: 1600 lbf along +z at x = -120 ft. Specific force at the sensor is
/// F/m plus the angular-acceleration term q' x rho, with q' = -(x_jet - x_cg) F / Iyy.
#[test]
fn accelerometer_reads_the_angular_acceleration_lever_arm_term() {
    let mut p = Plant::from_model(vacuum(), PlantConfig::default(), DT).unwrap();
    let cmd = ActuatorCommand {
        rcs_throttle: [1.0, 1.0],
        ..neutral()
    };
    p.step_frame(&cmd).unwrap();
    let s = p.sensors();
    let f = 1600.0;
    let q_dot = -(-120.0 - (-228.19)) * f / PROPS.inertia_slug_ft2[1];
    let rho_x = -225.0 - (-228.19);
    let w = s.gyro_rate_rad_s;
    // f_z = F/m - q' rho_x + (w x (w x rho))_z ; w x (w x rho) with w = (0, q, 0): (-q^2 rho_x, 0, 0)
    let expected_z = f / 12_800.0 - q_dot * rho_x;
    assert!(
        (s.accel_specific_force_ft_s2[2] - expected_z).abs() < 1e-9,
        "{} vs {expected_z}",
        s.accel_specific_force_ft_s2[2]
    );
    assert!((s.accel_specific_force_ft_s2[0] + w[1] * w[1] * rho_x).abs() < 1e-9);
    // And the pitch rate after one frame is q' dt.
    assert!(
        (w[1] - q_dot * DT).abs() < 1e-12,
        "{} vs {}",
        w[1],
        q_dot * DT
    );
    assert_eq!(p.truth().rcs_lbf, [800.0, 800.0]);
}

/// At latitude 30, longitude 45, heading 60 deg, Euler angles (10, 20, 60) deg: the
/// navigation solution returns exactly the release geometry.
#[test]
fn navigation_frames_round_trip_away_from_the_origin() {
    let mut v = zulu_like();
    v.release.lat_rad = 30f64.to_radians();
    v.release.lon_rad = 45f64.to_radians();
    v.release.heading_rad = 60f64.to_radians();
    v.release.gamma_rad = 20f64.to_radians();
    v.release.euler_rad = [10f64.to_radians(), 25f64.to_radians(), 60f64.to_radians()];
    let p = Plant::from_model(v, PlantConfig::default(), DT).unwrap();
    let s = p.sensors();
    for (got, want) in s.nav_euler_rad.iter().zip([10.0, 25.0, 60.0]) {
        assert!(
            (got.to_degrees() - want).abs() < 1e-9,
            "euler {got} vs {want}"
        );
    }
    assert!((s.nav_lat_rad.to_degrees() - 30.0).abs() < 1e-9);
    assert!((s.nav_lon_rad.to_degrees() - 45.0).abs() < 1e-9);
    assert!((s.nav_heading_rad.to_degrees() - 60.0).abs() < 1e-9);
    assert!((s.nav_gamma_rad.to_degrees() - 20.0).abs() < 1e-9);
    let [n, e, d] = s.nav_vel_ned_ft_s;
    assert!((n - 436.7 * 20f64.to_radians().cos() * 0.5).abs() < 1e-9);
    assert!((e - 436.7 * 20f64.to_radians().cos() * 3f64.sqrt() / 2.0).abs() < 1e-9);
    assert!((d + 436.7 * 20f64.to_radians().sin()).abs() < 1e-9);
}

/// Downrange and crossrange from the release point (northbound at the equator): a point one
/// degree further north (geocentric) is 60.1 nmi downrange; one degree east is 60.1 nmi to
/// the right.
#[test]
fn downrange_and_crossrange_in_nmi() {
    let model = Model::new(
        zulu_like(),
        PlantConfig {
            earth_rotation: false,
            ..Default::default()
        },
    )
    .unwrap();
    let mut s = initial_state(&model);
    let r = s.body.r_eci_ft.norm();
    let one_deg_nmi = 1f64.to_radians() * WGS84_A_FT / FT_PER_NMI;
    let d = 1f64.to_radians();
    s.body.r_eci_ft = nalgebra::Vector3::new(r * d.cos(), 0.0, r * d.sin());
    let nav = navigation(&model, &s);
    assert!(
        (nav.downrange_nmi - one_deg_nmi).abs() < 1e-6 && nav.crossrange_nmi.abs() < 1e-9,
        "{nav:?}"
    );
    s.body.r_eci_ft = nalgebra::Vector3::new(r * d.cos(), r * d.sin(), 0.0);
    let nav = navigation(&model, &s);
    assert!(
        (nav.crossrange_nmi - one_deg_nmi).abs() < 1e-6 && nav.downrange_nmi.abs() < 1e-9,
        "{nav:?}"
    );
    assert!((one_deg_nmi - 60.1).abs() < 0.1);
}

/// A 100 ft/s wind towards the east across the northbound vehicle: sideslip
/// asin(-100 / |v_air|) at release, and the truth carries the wind.
#[test]
fn crosswind_shear_gives_the_sideslip_it_should() {
    let mut config = PlantConfig::default();
    config.wind.shear = ShearConfig {
        enabled: true,
        profile: vec![[0.0, 0.0, 100.0], [1.0e6, 0.0, 100.0]],
    };
    let p = Plant::from_model(zulu_like(), config, DT).unwrap();
    let t = p.truth();
    assert_eq!(t.wind_ned_ft_s, [0.0, 100.0, 0.0]);
    let v_air = (436.7f64 * 436.7 + 100.0 * 100.0).sqrt();
    assert!(
        (t.beta_rad - (-100.0 / v_air).asin()).abs() < 1e-9,
        "beta {}",
        t.beta_rad.to_degrees()
    );
    // Earth-relative speed is unchanged; the nav solution does not see the wind.
    assert!((t.vel_ft_s - 436.7).abs() < 1e-9);
    let calm = Plant::from_model(zulu_like(), PlantConfig::default(), DT)
        .unwrap()
        .truth();
    assert!(calm.beta_rad.abs() < 1e-12);
    assert!(t.qbar_psf > calm.qbar_psf);
}

/// A 1-cosine gust shows in the truth wind with its shape; before and after it, calm.
#[test]
fn gust_pulse_appears_in_the_truth() {
    let mut config = PlantConfig::default();
    config.wind.gusts.push(GustConfig {
        start_s: 0.5,
        duration_s: 1.0,
        peak_ned_ft_s: [0.0, 0.0, -40.0],
    });
    let mut p = Plant::from_model(zulu_like(), config, DT).unwrap();
    let mut peak: f64 = 0.0;
    while p.time_s() < 2.0 {
        p.step_frame(&neutral()).unwrap();
        let w = p.truth().wind_ned_ft_s[2];
        let x = (p.time_s() - 0.5) / 1.0;
        let expected = if (0.0..=1.0).contains(&x) {
            -20.0 * (1.0 - (std::f64::consts::TAU * x).cos())
        } else {
            0.0
        };
        assert!(
            (w - expected).abs() < 1e-9,
            "t {} wind {w} vs {expected}",
            p.time_s()
        );
        peak = peak.min(w);
    }
    assert!((peak + 40.0).abs() < 1e-6);
}

/// Thrust scale 1.1 on slot 0: thrust and mass flow scale; CG offset: the truth CG moves;
/// disturbance torque: yaw acceleration N / Izz.
#[test]
fn dispersions_do_what_they_say() {
    let mut config = PlantConfig::default();
    config.dispersions.thrust_scale = [1.1, 1.0, 1.0];
    config.dispersions.cg_offset_ft[0] = [0.0, 0.5, 0.0];
    config.dispersions.disturbance_torque_ft_lbf[0] = [0.0, 0.0, 1000.0];
    let mut p = Plant::from_model(vacuum(), config, DT).unwrap();
    assert!((p.truth().cg_ft[1] - 0.5).abs() < 1e-12);
    p.step_frame(&neutral()).unwrap();
    let r = p.sensors().gyro_rate_rad_s[2];
    assert!(
        (r - 1000.0 / PROPS.inertia_slug_ft2[2] * DT).abs() < 1e-12,
        "r {r}"
    );
    let m0 = p.state().body.mass_slug;
    let cmd = ActuatorCommand {
        ignite_stage1: Flag::TRUE,
        ..neutral()
    };
    p.step_frame(&cmd).unwrap();
    let t = p.truth();
    assert!(
        (t.thrust_lbf[0] - 1.1 * 324_000.0).abs() < 1e-6
            && (t.thrust_lbf[1] - 324_000.0).abs() < 1e-6
    );
    let mdot = 2.1 * 324_000.0 / (260.0 * 32.174);
    assert!((m0 - t.mass_slug - mdot * DT).abs() < 1e-9);
}

/// Aero scales: doubling every coefficient doubles the aero part of the specific force at
/// release (the centripetal term of the 0.0048 rad/s release rate does not scale: < 1e-4).
#[test]
fn aero_scale_scales_the_aero_loads() {
    let f = |scale: f64| {
        let mut config = PlantConfig::default();
        config.dispersions.aero_scale = [scale; 6];
        Plant::from_model(zulu_like(), config, DT)
            .unwrap()
            .sensors()
            .accel_specific_force_ft_s2
    };
    let (one, two) = (f(1.0), f(2.0));
    for k in [0, 2] {
        assert!(
            (two[k] / one[k] - 2.0).abs() < 1e-3,
            "axis {k}: {} vs {}",
            two[k],
            one[k]
        );
    }
}

/// Sensor noise: off by default (gyros read the truth exactly); on, the gyro error has the
/// configured white-noise sigma around a constant bias, and repeats with the seed.
#[test]
fn sensor_noise_has_its_sigma_and_bias() {
    let mut config = PlantConfig::default();
    config.sensors.enabled = true;
    config.sensors.gyro_noise_rad_s = 1e-3;
    config.sensors.gyro_bias_rad_s = 5e-3;
    let mut p = Plant::from_model(vacuum(), config, DT).unwrap();
    let bias = p.state().sensor_errors.gyro_bias_rad_s;
    assert!(bias.iter().any(|b| b.abs() > 1e-5));
    let n = 4000;
    let (mut sum, mut sum2) = ([0.0; 3], [0.0; 3]);
    for _ in 0..n {
        p.step_frame(&neutral()).unwrap();
        let s = p.sensors();
        let w = p.state().body.omega_body_rad_s;
        for k in 0..3 {
            let e = s.gyro_rate_rad_s[k] - w[k] - bias[k];
            sum[k] += e;
            sum2[k] += e * e;
        }
    }
    for k in 0..3 {
        let mean = sum[k] / n as f64;
        let sd = (sum2[k] / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 1e-4, "axis {k} mean {mean}");
        assert!((sd / 1e-3 - 1.0).abs() < 0.06, "axis {k} sigma {sd}");
    }
    let mut clean = Plant::from_model(vacuum(), PlantConfig::default(), DT).unwrap();
    clean.step_frame(&neutral()).unwrap();
    let w = clean.state().body.omega_body_rad_s;
    assert_eq!(clean.sensors().gyro_rate_rad_s, [w.x, w.y, w.z]);
}
