//! Endings that tell the truth, end to end through `zulu fly`: each way a flight ends gives
//! its real reason and exit code, in the final line and in `summary.json`, with every loss
//! and rejection counter under `losses` / `rejections`.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use common::{config, fly, out_dir, stderr, summary};

#[test]
fn a_vehicle_below_ground_ends_the_flight_failed_and_named() {
    let out = out_dir("endings", "below_ground");
    // Half thrust: stage 1 cannot hold the climb and the vehicle falls to the ground.
    let o = fly(
        &config("nominal_iox2.toml"),
        &out,
        &[
            "plant.dispersions.thrust_scale=[0.5, 0.5, 0.5]",
            "run.duration_s=200",
            "run.progress_period_s=50",
        ],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("below ground"), "{err}");
    let s = summary(&out);
    assert_eq!(s["completed"], false);
    let why = s["end_reason"].as_str().unwrap();
    assert!(why.contains("below ground"), "{why}");
    assert!(!why.contains("run.duration_s"), "{why}");
    assert!(s["final_alt_ft"].as_f64().unwrap() < 0.0, "{s}");
    assert!(s["final_t_s"].as_f64().unwrap() < 200.0);
    // The records pair up: every answer has its truth.
    assert_eq!(s["record_mismatches"]["answers_without_truth"], 0);
}

#[test]
fn a_flight_to_its_duration_says_so_and_lists_every_loss_counter() {
    let out = out_dir("endings", "duration");
    let o = fly(&config("nominal_iox2.toml"), &out, &["run.duration_s=4"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("without orbit insertion (plant: duration 4.00 s reached)"),
        "{err}"
    );
    let s = summary(&out);
    assert_eq!(s["end_reason"], "plant: duration 4.00 s reached");
    let losses = s["losses"].as_object().unwrap();
    let rejections = s["rejections"].as_object().unwrap();
    for k in [
        "plant.truth_records_dropped",
        "plant.monitor_dropped",
        "plant.held_frames",
        "plant.side_outlet_refused",
        "fsw.publish_failures",
        "fsw.records_dropped",
        "fsw.monitor_dropped",
        "fsw.side_inbound_dropped",
    ] {
        assert_eq!(losses[k], 0, "{k}: {losses:?}");
    }
    for k in [
        "plant.commands_out_of_range",
        "plant.step_refusals",
        "fsw.frames_non_finite",
        "fsw.frames_stale",
        "fsw.foreign_frames_answered",
        "fsw.foreign_sensor_frame",
        "fsw.foreign_plant_health",
        "fsw.frames_ahead_of_clock",
        "plant.foreign_actuator_command",
        "plant.foreign_fsw_health",
    ] {
        assert_eq!(rejections[k], 0, "{k}: {rejections:?}");
    }
    assert!(!err.contains("losses:"), "all zero: no losses line: {err}");
}

/// zulu stopped by SIGINT, SIGTERM or SIGHUP says which, in the final line and the summary.
#[test]
fn a_stop_signal_is_named() {
    for (sig, name) in [
        (libc::SIGTERM, "SIGTERM"),
        (libc::SIGHUP, "SIGHUP"),
        (libc::SIGINT, "SIGINT"),
    ] {
        let out = out_dir("endings", &format!("signal_{sig}"));
        // Paced at real time: a long flight the signal arrives in.
        let mut child = Command::new(common::zulu())
            .arg("fly")
            .arg(config("nominal_iox2.toml"))
            .arg("--out")
            .arg(&out)
            .args(["--set", "run.lockstep_speedup_max=1"])
            .args(["--set", "run.progress_period_s=1"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
        let mut text = String::new();
        // The first progress line: both processes fly.
        for line in lines.by_ref() {
            let line = line.unwrap();
            text += &line;
            text.push('\n');
            if line.starts_with("zulu: t =") {
                break;
            }
        }
        // SAFETY: kill(2) on the child this test started.
        unsafe { libc::kill(child.id() as libc::pid_t, sig) };
        for line in lines {
            text += &line.unwrap();
            text.push('\n');
        }
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(1), "{name}: {text}");
        assert!(
            text.contains(&format!("interrupted by {name}")),
            "{name}: {text}"
        );
        if sig != libc::SIGINT {
            assert!(!text.contains("Ctrl-C"), "{name}: {text}");
        }
        let s = summary(&out);
        let why = s["end_reason"].as_str().unwrap();
        assert!(why.contains(name), "{name}: {why}");
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn a_set_value_with_a_newline_is_refused_naming_it() {
    let out = out_dir("endings", "set_newline");
    let o = fly(
        &config("nominal_iox2.toml"),
        &out,
        &["run.duration_s=20\nfoo"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--set run.duration_s=20"), "{err}");
    assert!(err.contains("one line"), "{err}");
    // 100 kB: a single argument of the kernel is at most 128 kB (1 MB: the unit test).
    let big = format!("run.prefix={}", "p".repeat(100_000));
    let o = fly(&config("nominal_iox2.toml"), &out, &[big.as_str()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.len() < 1000, "{} bytes of error", err.len());
    assert!(err.contains(&format!("({} bytes)", big.len())), "{err}");
}

/// One frame: a one-row flight.csv; the plots are drawn from it, nothing hangs.
#[test]
fn a_one_frame_flight_draws_its_plots() {
    let out = out_dir("endings", "one_frame");
    let o = fly(&config("nominal_iox2.toml"), &out, &["run.duration_s=0.01"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let csv = std::fs::read_to_string(out.join("flight.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    for f in zulu_harness::output::plots::plot_files() {
        assert!(out.join("plots").join(f).is_file(), "{f}");
    }
}
