//! Scripted faults (`[[plant.faults]]`, docs/faults.md "Injected faults"), one short flight per
//! kind: what the sensors, actuators and engines then show in the records, what summary.json
//! says was injected and when, and what the FSW detected.

mod common;

use std::path::{Path, PathBuf};

use common::{config, fly, out_dir, stderr, summary};
use zulu_harness::output::flight_table::FlightTable;
use zulu_harness::table::Table;

/// Flies 12 s of the nominal config (stage-1 ignition at 5 s) with `faults` (a TOML array
/// of inline tables) into a folder of its own; the run's outputs and its stderr.
fn fly_with_faults(name: &str, faults: &str) -> (PathBuf, String, Option<i32>) {
    let out = out_dir("injected_faults", name);
    let o = fly(
        &config("nominal_iox2.toml"),
        &out,
        &[
            "run.duration_s=12".to_string(),
            format!("plant.faults={faults}"),
        ],
    );
    (out, stderr(&o), o.status.code())
}

fn sensors(out: &Path) -> Table {
    Table::read(&out.join("plant_sensors.csv")).unwrap()
}

/// The column `name` of `t` with its time column, as (t_s, value) rows.
fn series(t: &Table, name: &str) -> Vec<(f64, f64)> {
    let (c, sec, ns) = (
        t.col(name).unwrap(),
        t.col("stamp.sec").unwrap(),
        t.col("stamp.nanosec").unwrap(),
    );
    t.rows
        .iter()
        .map(|r| (r[sec] + r[ns] * 1e-9, r[c]))
        .collect()
}

fn flight(out: &Path) -> FlightTable {
    FlightTable::read(&out.join("flight.csv")).unwrap()
}

/// Asserts summary.json lists the one fault `kind` on `target`, applied from `start_s`.
fn assert_injected(out: &Path, kind: &str, target: &str, start_s: f64) -> serde_json::Value {
    let s = summary(out);
    let inj = &s["faults"]["injected"];
    assert_eq!(inj.as_array().map(Vec::len), Some(1), "{inj}");
    assert_eq!(inj[0]["kind"], kind);
    assert_eq!(inj[0]["target"], target);
    assert_eq!(inj[0]["start_s"], start_s);
    assert_eq!(inj[0]["applied"], true);
    s
}

#[test]
fn a_stuck_gyro_holds_its_first_value_and_no_range_check_sees_it() {
    let (out, err, code) = fly_with_faults(
        "stuck",
        r#"[{kind = "sensor_stuck", channel = "gyro_y", start_s = 7.0}]"#,
    );
    let s = assert_injected(&out, "sensor_stuck", "gyro_y", 7.0);
    let q = series(&sensors(&out), "gyro_rate_rad_s.1");
    let held: Vec<f64> = q.iter().filter(|(t, _)| *t >= 7.0).map(|r| r.1).collect();
    assert!(
        held.len() > 400 && held.iter().all(|v| *v == held[0]),
        "{err}"
    );
    let before: Vec<f64> = q
        .iter()
        .filter(|(t, _)| *t < 7.0 && *t > 6.0)
        .map(|r| r.1)
        .collect();
    assert!(
        before.windows(2).any(|w| w[0] != w[1]),
        "the gyro moved before the fault"
    );
    // A plausible value: the FSW's range checks cannot tell (no rejected frame).
    assert_eq!(s["faults"]["fsw_detected"]["rejected_frames"], 0, "{err}");
    assert!(matches!(code, Some(0..=6)), "{err}");
}

#[test]
fn a_zeroed_accelerometer_reads_zero_in_its_window_only() {
    let (out, err, _) = fly_with_faults(
        "zero",
        r#"[{kind = "sensor_zero", channel = "accel_x", start_s = 6.0, duration_s = 2.0}]"#,
    );
    assert_injected(&out, "sensor_zero", "accel_x", 6.0);
    let a = series(&sensors(&out), "accel_specific_force_ft_s2.0");
    for (t, v) in &a {
        if (6.0..8.0).contains(t) {
            assert_eq!(*v, 0.0, "t = {t}: {err}");
        } else if *t > 5.5 {
            assert!(
                *v > 10.0,
                "t = {t}: thrust acceleration outside the window, {v}"
            );
        }
    }
    let s = summary(&out);
    assert_eq!(s["faults"]["injected"][0]["end_s"], 8.0);
    assert_eq!(s["faults"]["injected"][0]["active_until_s"], 8.0);
}

#[test]
fn a_bias_step_offsets_the_gyro_from_the_truth_by_the_bias() {
    let (out, err, _) = fly_with_faults(
        "bias",
        r#"[{kind = "sensor_bias_step", channel = "gyro_z", start_s = 6.0, bias = 0.02}]"#,
    );
    assert_injected(&out, "sensor_bias_step", "gyro_z", 6.0);
    let ft = flight(&out);
    let (t, r_deg) = (ft.col("t_s").unwrap(), ft.col("r_deg_s").unwrap());
    let g = series(&sensors(&out), "gyro_rate_rad_s.2");
    // flight.csv row k is sensor frame k (same seq): perfect sensors plus the bias.
    for (k, (ts, gz)) in g.iter().enumerate().take(t.len()) {
        let want = r_deg[k].to_radians() + if *ts >= 6.0 { 0.02 } else { 0.0 };
        assert!(
            (gz - want).abs() < 1e-9,
            "t = {}: {gz} vs {want}: {err}",
            t[k]
        );
    }
}

#[test]
fn a_noise_burst_adds_noise_of_its_sigma_in_its_window_only() {
    let (out, err, _) = fly_with_faults(
        "burst",
        r#"[{kind = "sensor_noise_burst", channel = "gyro_x", start_s = 6.0, duration_s = 3.0, sigma = 0.01}]"#,
    );
    assert_injected(&out, "sensor_noise_burst", "gyro_x", 6.0);
    let ft = flight(&out);
    let p_deg = ft.col("p_deg_s").unwrap();
    let g = series(&sensors(&out), "gyro_rate_rad_s.0");
    let (mut inside, mut outside) = (Vec::new(), Vec::new());
    for (k, (ts, gx)) in g.iter().enumerate().take(p_deg.len()) {
        let e = gx - p_deg[k].to_radians();
        if (6.0..9.0).contains(ts) {
            inside.push(e);
        } else {
            outside.push(e);
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert!(
        (rms(&inside) - 0.01).abs() < 0.002,
        "{}: {err}",
        rms(&inside)
    );
    assert!(rms(&outside) < 1e-12, "{}", rms(&outside));
}

#[test]
fn a_gyro_dropout_is_rejected_frame_by_frame_and_puts_the_fsw_in_safe_mode() {
    let (out, err, code) = fly_with_faults(
        "dropout",
        r#"[{kind = "sensor_dropout", channel = "gyro_x", start_s = 8.0, duration_s = 0.3}]"#,
    );
    let s = assert_injected(&out, "sensor_dropout", "gyro_x", 8.0);
    // 30 frames (8.00 .. 8.29 s at 100 Hz), each rejected as non-finite.
    assert_eq!(s["rejections"]["fsw.frames_non_finite"], 30, "{err}");
    assert_eq!(s["faults"]["fsw_detected"]["rejected_frames"], 30, "{err}");
    assert!(
        s["faults"]["fsw_detected"]["safe_mode_cycles"]
            .as_u64()
            .unwrap()
            > 0
    );
    // One entry, counted whatever its cause (bad frames here: no peer was lost).
    assert_eq!(s["faults"]["fsw_detected"]["safe_mode_entries"], 1, "{err}");
    assert_eq!(s["fsw_safe_mode_entries"], 1);
    assert_eq!(
        s["faults"]["fsw_detected"]["peer_loss_safe_mode_entries"],
        0
    );
    // An FSW that gave up control is the outcome loss_of_control (exit 5).
    assert_eq!(code, Some(5), "{err}");
    assert_eq!(s["outcome"], "loss_of_control");
    assert!(
        err.contains("rejections: fsw.frames_non_finite 30"),
        "{err}"
    );
}

#[test]
fn a_navigation_dropout_holds_the_navigation_fields() {
    let (out, err, _) = fly_with_faults(
        "nav",
        r#"[{kind = "nav_dropout", start_s = 6.0, duration_s = 2.0}]"#,
    );
    assert_injected(&out, "nav_dropout", "navigation", 6.0);
    let t = sensors(&out);
    for col in [
        "nav_alt_ft",
        "nav_vel_ned_ft_s.0",
        "nav_euler_rad.1",
        "nav_gamma_rad",
    ] {
        let v: Vec<f64> = series(&t, col)
            .into_iter()
            .filter(|(ts, _)| (6.0..8.0).contains(ts))
            .map(|r| r.1)
            .collect();
        assert!(
            v.len() == 200 && v.iter().all(|x| *x == v[0]),
            "{col}: {err}"
        );
        let after: Vec<f64> = series(&t, col)
            .into_iter()
            .filter(|(ts, _)| *ts >= 8.0)
            .map(|r| r.1)
            .collect();
        assert!(after[0] != v[0], "{col} moves again after the window");
    }
}

#[test]
fn a_stuck_gimbal_does_not_move_whatever_the_fsw_commands() {
    let (out, err, code) = fly_with_faults(
        "gimbal_stuck",
        r#"[{kind = "gimbal_stuck", slot = 0, axis = "pitch", start_s = 6.0}]"#,
    );
    assert_injected(&out, "gimbal_stuck", "slot 0 pitch", 6.0);
    let ft = flight(&out);
    let (t, dy1, dy2) = (
        ft.col("t_s").unwrap(),
        ft.col("dy1_deg").unwrap(),
        ft.col("dy2_deg").unwrap(),
    );
    let stuck: Vec<f64> = (0..t.len())
        .filter(|&k| t[k] >= 6.01)
        .map(|k| dy1[k])
        .collect();
    assert!(stuck.iter().all(|v| *v == stuck[0]), "{err}");
    let other: Vec<f64> = (0..t.len())
        .filter(|&k| t[k] >= 6.01)
        .map(|k| dy2[k])
        .collect();
    assert!(
        other.windows(2).any(|w| w[0] != w[1]),
        "the healthy engine still moves"
    );
    assert!(matches!(code, Some(0..=6)), "{err}");
}

#[test]
fn a_hard_over_drives_the_gimbal_to_its_limit() {
    let (out, err, code) = fly_with_faults(
        "hard_over",
        r#"[{kind = "gimbal_hard_over", slot = 1, axis = "yaw", start_s = 6.0, direction = -1.0}]"#,
    );
    assert_injected(&out, "gimbal_hard_over", "slot 1 yaw", 6.0);
    let ft = flight(&out);
    let (t, dz2) = (ft.col("t_s").unwrap(), ft.col("dz2_deg").unwrap());
    // 5 deg of travel at 25 deg/s: at the limit (mount 0 in yaw) within 0.5 s, held there.
    for k in (0..t.len()).filter(|&k| t[k] >= 6.5 && t[k] < 12.0) {
        assert!(
            (dz2[k] + 5.0).abs() < 1e-6,
            "t = {}: dz2 = {}: {err}",
            t[k],
            dz2[k]
        );
    }
    assert!(matches!(code, Some(0..=6)), "{err}");
}

#[test]
fn a_slow_gimbal_moves_at_its_reduced_rate_at_most() {
    let (out, err, _) = fly_with_faults(
        "slow",
        r#"[{kind = "gimbal_slow", slot = 0, axis = "pitch", start_s = 5.0, rate_factor = 0.1}]"#,
    );
    assert_injected(&out, "gimbal_slow", "slot 0 pitch", 5.0);
    let ft = flight(&out);
    let (t, dy1) = (ft.col("t_s").unwrap(), ft.col("dy1_deg").unwrap());
    let mut fastest: f64 = 0.0;
    for k in 1..t.len() {
        if t[k - 1] >= 5.0 {
            fastest = fastest.max(((dy1[k] - dy1[k - 1]) / (t[k] - t[k - 1])).abs());
        }
    }
    // 10 % of the 25 deg/s rate limit, and it is used.
    assert!(fastest <= 2.5 * (1.0 + 1e-9), "{fastest}: {err}");
    assert!(fastest > 1.0, "{fastest}");
}

#[test]
fn a_thrust_loss_ramps_the_engine_down_to_its_fraction() {
    let (out, err, _) = fly_with_faults(
        "thrust_loss",
        r#"[{kind = "thrust_loss", slot = 0, start_s = 7.0, fraction = 0.6, ramp_s = 1.0}]"#,
    );
    assert_injected(&out, "thrust_loss", "slot 0", 7.0);
    let ft = flight(&out);
    let (t, t1, t2) = (
        ft.col("t_s").unwrap(),
        ft.col("thrust1_lbf").unwrap(),
        ft.col("thrust2_lbf").unwrap(),
    );
    // The two stage-1 engines are alike: engine 1 at 60 % of engine 2 after the ramp,
    // 80 % half way down it, equal before.
    for k in 0..t.len() {
        let ratio = t1[k] / t2[k];
        if t[k] >= 8.0 {
            assert!((ratio - 0.6).abs() < 1e-9, "t = {}: {ratio}: {err}", t[k]);
        } else if (t[k] - 7.5).abs() < 1e-9 {
            assert!((ratio - 0.8).abs() < 0.01, "t = {}: {ratio}", t[k]);
        } else if t[k] > 5.5 && t[k] < 7.0 {
            assert!((ratio - 1.0).abs() < 1e-12, "t = {}: {ratio}", t[k]);
        }
    }
}

#[test]
fn an_engine_out_ends_its_thrust_for_the_rest_of_the_flight() {
    let (out, err, code) = fly_with_faults(
        "engine_out",
        r#"[{kind = "engine_out", slot = 1, start_s = 7.0, ramp_s = 0.5}]"#,
    );
    let s = assert_injected(&out, "engine_out", "slot 1", 7.0);
    assert_eq!(s["faults"]["injected"][0]["end_s"], serde_json::Value::Null);
    let ft = flight(&out);
    let (t, t1, t2) = (
        ft.col("t_s").unwrap(),
        ft.col("thrust1_lbf").unwrap(),
        ft.col("thrust2_lbf").unwrap(),
    );
    for k in (0..t.len()).filter(|&k| t[k] >= 7.5) {
        assert_eq!(t2[k], 0.0, "t = {}: {err}", t[k]);
        assert!(t1[k] > 0.0);
    }
    assert!(matches!(code, Some(0..=6)), "{err}");
}

#[test]
fn rcs_jets_failed_off_and_on_ignore_their_commands() {
    // Pre-ignition drift (0-5 s): the RCS holds pitch and roll.
    let (out, err, _) = fly_with_faults(
        "rcs",
        r#"[{kind = "rcs_failed_off", jet = 0, start_s = 1.0, duration_s = 2.0}, {kind = "rcs_failed_on", jet = 1, start_s = 2.0, duration_s = 1.0, throttle = 1.0}]"#,
    );
    let s = summary(&out);
    assert_eq!(s["faults"]["injected"][0]["kind"], "rcs_failed_off");
    assert_eq!(s["faults"]["injected"][1]["target"], "jet 1");
    let ft = flight(&out);
    let (t, r1, r2) = (
        ft.col("t_s").unwrap(),
        ft.col("rcs1_lbf").unwrap(),
        ft.col("rcs2_lbf").unwrap(),
    );
    for k in 0..t.len() {
        // flight.csv row k shows the throttle the plant applied over frame k - 1.
        let tk = t[k] - 0.01;
        if (1.0..3.0).contains(&tk) && k > 0 {
            assert_eq!(r1[k], 0.0, "t = {}: {err}", t[k]);
        }
        if (2.0..3.0).contains(&tk) && k > 0 {
            assert_eq!(r2[k], 800.0, "t = {}: {err}", t[k]);
        }
    }
    assert!(
        r1.iter().any(|v| *v != 0.0),
        "jet 0 fires outside its window"
    );
}

#[test]
fn a_bad_fault_is_refused_naming_its_key() {
    let out = out_dir("injected_faults", "refused");
    let cases = [
        (
            r#"[{kind = "engine_out", slot = 5, start_s = 1.0}]"#,
            "plant.faults[0].slot",
        ),
        (
            r#"[{kind = "gimbal_slow", slot = 0, axis = "pitch", start_s = 1.0, rate_factor = 2.0}]"#,
            "plant.faults[0].rate_factor",
        ),
        (
            r#"[{kind = "melt", start_s = 1.0}]"#,
            "unknown variant `melt`",
        ),
        (
            r#"[{kind = "sensor_zero", channel = "gyro_w", start_s = 1.0}]"#,
            "unknown variant `gyro_w`",
        ),
        (
            r#"[{kind = "nav_dropout", start_s = -1.0}]"#,
            "plant.faults[0].start_s",
        ),
    ];
    for (faults, want) in cases {
        let o = fly(
            &config("nominal_iox2.toml"),
            &out,
            &[format!("plant.faults={faults}")],
        );
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{faults}: {e}");
        assert!(e.contains(want), "{faults}: wanted {want} in {e}");
    }
}
