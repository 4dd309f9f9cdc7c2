//! The dispersion keys a Monte Carlo campaign draws (launch_configs/README.md, `[plant]`),
//! each flown for 12 s against the same flight undispersed: the record shows the effect the
//! key documents, by the amount it documents.

mod common;

use std::path::{Path, PathBuf};

use common::{config, fly, out_dir, stderr};
use zulu_harness::output::flight_table::FlightTable;
use zulu_harness::table::Table;

/// 12 s of the nominal config with `sets` (stage-1 ignition at 5 s) into a folder of its own.
fn fly12(name: &str, sets: &[&str]) -> PathBuf {
    let out = out_dir("dispersion_keys", name);
    let mut all = vec!["run.duration_s=12".to_string()];
    all.extend(sets.iter().map(|s| s.to_string()));
    let o = fly(&config("nominal_iox2.toml"), &out, &all);
    assert!(
        matches!(o.status.code(), Some(0..=6)),
        "{name}: {}",
        stderr(&o)
    );
    out
}

fn flight(out: &Path) -> FlightTable {
    FlightTable::read(&out.join("flight.csv")).unwrap()
}

fn col(ft: &FlightTable, name: &str) -> Vec<f64> {
    ft.col(name).unwrap().to_vec()
}

/// Column `name` of `plant_sensors.csv`, row for row.
fn sensor_col(out: &Path, name: &str) -> Vec<f64> {
    let t = Table::read(&out.join("plant_sensors.csv")).unwrap();
    let c = t.col(name).unwrap();
    t.rows.iter().map(|r| r[c]).collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn thrust_per_stage_isp_and_ignition_delay_act_on_the_engines() {
    let nominal = flight(&fly12("nominal_engines", &[]));
    let (t, thrust1, mass) = (
        col(&nominal, "t_s"),
        col(&nominal, "thrust1_lbf"),
        col(&nominal, "mass_slug"),
    );
    let stage = flight(&fly12(
        "stage_thrust",
        &["plant.dispersions.stage_thrust_scale=[1.1, 1.0, 1.0]"],
    ));
    let st1 = col(&stage, "thrust1_lbf");
    for k in (0..t.len()).filter(|&k| t[k] > 5.5) {
        assert!(
            close(st1[k], 1.1 * thrust1[k], 1e-6 * thrust1[k]),
            "t = {}",
            t[k]
        );
    }
    // Isp of slot 0 up 10 %: the two stage-1 engines burn the same thrust curve, so the mass
    // lost falls to (1/1.1 + 1) / 2 of nominal.
    let isp = flight(&fly12(
        "isp",
        &["plant.dispersions.isp_scale=[1.1, 1.0, 1.0]"],
    ));
    let m = col(&isp, "mass_slug");
    let last = t.len() - 1;
    let ratio = (m[0] - m[last]) / (mass[0] - mass[last]);
    assert!(close(ratio, (1.0 / 1.1 + 1.0) / 2.0, 1e-6), "{ratio}");
    assert_eq!(
        col(&isp, "thrust1_lbf"),
        thrust1,
        "Isp leaves the thrust alone"
    );
    // Ignition delay of stage 1: no thrust for 0.5 s after the command at 5 s.
    let delayed = flight(&fly12(
        "ignition_delay",
        &["plant.dispersions.ignition_delay_s=[0.5, 0.0, 0.0]"],
    ));
    let (td, d1) = (col(&delayed, "t_s"), col(&delayed, "thrust1_lbf"));
    let first_thrust = (0..td.len()).find(|&k| d1[k] > 0.0).map(|k| td[k]).unwrap();
    let nominal_first = (0..t.len())
        .find(|&k| thrust1[k] > 0.0)
        .map(|k| t[k])
        .unwrap();
    assert!(
        close(first_thrust - nominal_first, 0.5, 0.011),
        "{first_thrust} vs {nominal_first}"
    );
}

#[test]
fn misalignment_and_actuator_rate_act_on_the_gimbals() {
    let nominal = flight(&fly12("nominal_gimbals", &[]));
    let t = col(&nominal, "t_s");
    let mean_over = |v: &[f64]| {
        let w: Vec<f64> = (0..t.len()).filter(|&k| t[k] > 9.0).map(|k| v[k]).collect();
        w.iter().sum::<f64>() / w.len() as f64
    };
    // A 0.01 rad (0.57 deg) yaw misalignment of slot 0: the loop trims the gimbals against it.
    let mis = flight(&fly12(
        "misalignment",
        &["plant.dispersions.thrust_misalignment_rad=[[0.0, 0.01], [0.0, 0.0], [0.0, 0.0]]"],
    ));
    let trim = |ft: &FlightTable| mean_over(&col(ft, "dz1_deg")) + mean_over(&col(ft, "dz2_deg"));
    let shift = trim(&mis) - trim(&nominal);
    assert!(shift < -0.2, "gimbal yaw trim moved by {shift} deg");
    // Half the rate limit: no gimbal moves faster than 12.5 deg/s.
    let slow = flight(&fly12(
        "actuator_rate",
        &["plant.dispersions.actuator_rate_scale=0.5"],
    ));
    let (ts, dy1) = (col(&slow, "t_s"), col(&slow, "dy1_deg"));
    let fastest = (1..ts.len())
        .map(|k| ((dy1[k] - dy1[k - 1]) / (ts[k] - ts[k - 1])).abs())
        .fold(0.0, f64::max);
    assert!(fastest <= 12.5 * (1.0 + 1e-9) && fastest > 5.0, "{fastest}");
}

#[test]
fn density_and_wind_direction_act_on_the_air() {
    let nominal = flight(&fly12("nominal_air", &[]));
    let dense = flight(&fly12("density", &["plant.dispersions.density_scale=1.2"]));
    let (q0, q1) = (col(&nominal, "qbar_psf")[0], col(&dense, "qbar_psf")[0]);
    assert!(close(q1, 1.2 * q0, 1e-9 * q0), "{q1} vs {q0}");
    // The cross-wind shear turned by 180 deg blows from the other side: sideslip reversed.
    let shear = flight(&fly12("shear", &["plant.wind.shear.enabled=true"]));
    let turned = flight(&fly12(
        "shear_turned",
        &[
            "plant.wind.shear.enabled=true",
            "plant.dispersions.wind_direction_offset_deg=180",
        ],
    ));
    let (b0, b1) = (col(&shear, "beta_deg")[100], col(&turned, "beta_deg")[100]);
    assert!(b0.abs() > 1.0, "{b0}");
    assert!(close(b1, -b0, 0.1 * b0.abs()), "{b1} vs {b0}");
}

#[test]
fn release_offsets_move_the_state_at_release() {
    let n = flight(&fly12("nominal_release", &[]));
    let r = flight(&fly12(
        "release",
        &[
            "plant.dispersions.release.alt_offset_ft=1000",
            "plant.dispersions.release.speed_offset_ft_s=50",
            "plant.dispersions.release.heading_offset_deg=10",
            "plant.dispersions.release.gamma_offset_deg=2",
            "plant.dispersions.release.alpha_offset_deg=1",
            "plant.dispersions.release.lat_offset_deg=3",
            "plant.dispersions.release.rates_offset_rad_s=[0.0, 0.01, 0.0]",
        ],
    ));
    let at0 = |ft: &FlightTable, c: &str| col(ft, c)[0];
    assert!(close(at0(&r, "alt_ft") - at0(&n, "alt_ft"), 1000.0, 1e-6));
    assert!(close(at0(&r, "vel_ft_s") - at0(&n, "vel_ft_s"), 50.0, 1e-6));
    assert!(close(
        at0(&r, "heading_deg") - at0(&n, "heading_deg"),
        10.0,
        1e-6
    ));
    assert!(close(
        at0(&r, "gamma_deg") - at0(&n, "gamma_deg"),
        2.0,
        1e-6
    ));
    // The body pitches with gamma and by the alpha offset: alpha up by 1 deg.
    assert!(close(
        at0(&r, "theta_deg") - at0(&n, "theta_deg"),
        3.0,
        1e-6
    ));
    assert!(close(
        at0(&r, "alpha_deg") - at0(&n, "alpha_deg"),
        1.0,
        0.02
    ));
    assert!(close(at0(&r, "lat_deg") - at0(&n, "lat_deg"), 3.0, 1e-9));
    assert!(close(
        at0(&r, "q_deg_s") - at0(&n, "q_deg_s"),
        0.01f64.to_degrees(),
        1e-9
    ));
}

#[test]
fn fixed_sensor_biases_and_scale_factors_act_on_the_readings() {
    let n = fly12("nominal_sensors", &[]);
    let d = fly12(
        "sensor_fixed",
        &[
            "plant.sensors.gyro_bias_fixed_rad_s=[0.0, 0.001, 0.0]",
            "plant.sensors.accel_scale_factor=[0.01, 0.0, 0.0]",
        ],
    );
    // Frame 0 is the same state in both flights: the reading differs by the error alone.
    let g = |o: &Path| sensor_col(o, "gyro_rate_rad_s.1")[0];
    assert!(close(g(&d) - g(&n), 0.001, 1e-12), "{} {}", g(&d), g(&n));
    let a = |o: &Path| sensor_col(o, "accel_specific_force_ft_s2.0")[0];
    assert!(close(a(&d), 1.01 * a(&n), 1e-12 * a(&n).abs().max(1.0)));
    // An unset key changes nothing: the other channels are the nominal ones.
    let gz = |o: &Path| sensor_col(o, "gyro_rate_rad_s.2")[0];
    assert_eq!(gz(&d), gz(&n));
}

#[test]
fn a_dispersion_out_of_range_is_refused_naming_its_key() {
    let out = out_dir("dispersion_keys", "refused");
    for (set, key) in [
        (
            "plant.dispersions.isp_scale=[1.5, 1.0, 1.0]",
            "plant.dispersions.isp_scale[0]",
        ),
        (
            "plant.dispersions.ignition_delay_s=[0.0, -1.0, 0.0]",
            "plant.dispersions.ignition_delay_s[1]",
        ),
        (
            "plant.dispersions.release.heading_offset_deg=90",
            "plant.dispersions.release.heading_offset_deg",
        ),
        (
            "plant.sensors.gyro_scale_factor=[0.0, 0.0, 0.5]",
            "plant.sensors.gyro_scale_factor[2]",
        ),
        (
            "plant.dispersions.density_scale=nan",
            "plant.dispersions.density_scale",
        ),
    ] {
        let o = fly(&config("nominal_iox2.toml"), &out, &[set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "{set}: {}", stderr(&o));
    }
}
