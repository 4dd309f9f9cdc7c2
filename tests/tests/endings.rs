//! Endings that tell the truth, end to end through `zulu fly`: each way a flight ends gives
//! its real reason and exit code, in the final line and in `summary.json`, with every loss
//! and rejection counter under `losses` / `rejections`.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use common::{assert_outcome, assert_short_flight, config, fly, out_dir, stderr, summary};

/// The last line of a run's stderr.
fn final_line(err: &str) -> &str {
    err.lines().last().unwrap_or("")
}

#[test]
fn a_vehicle_below_ground_is_a_ground_impact_named() {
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
    assert_outcome(&o, &out, "ground_impact");
    assert_eq!(o.status.code(), Some(6), "{err}");
    let last = final_line(&err);
    assert!(
        last.starts_with("zulu: ground_impact: the vehicle ended below ground at t = "),
        "{err}"
    );
    assert!(last.contains("below ground (alt -"), "{last}");
    let s = summary(&out);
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
    // The duration ended the flight before any cutoff.
    assert_short_flight(&o, &out);
    assert!(
        final_line(&err).contains("without orbit insertion (plant: duration 4.00 s reached)"),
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
        let (status, text) = signal_in_flight(&out, "1", |child| child.id() as i64, sig);
        assert_eq!(status.code(), Some(1), "{name}: {text}");
        assert!(
            text.contains("zulu: flight failed at t = ")
                && text.contains("; outcome aborted. Outputs in "),
            "{name}: {text}"
        );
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
        assert_eq!(s["outcome"], "aborted", "{name}: {s}");
        assert_eq!(s["exit_code"], 1, "{name}: {s}");
        assert_eq!(s["completed"], false, "{name}: {s}");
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
    assert_short_flight(&o, &out);
    let csv = std::fs::read_to_string(out.join("flight.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    for f in zulu_harness::output::plots::plot_files() {
        assert!(out.join("plots").join(f).is_file(), "{f}");
    }
}

/// The nominal mission: cutoff with a perigee above the default 150 km floor, `orbit`, exit 0,
/// the final line naming it with its perigee and apogee.
#[test]
fn the_nominal_flight_is_an_orbit_and_exits_0() {
    let out = out_dir("endings", "orbit");
    let o = fly(&config("nominal_iox2.toml"), &out, &[] as &[&str]);
    let err = stderr(&o);
    assert_outcome(&o, &out, "orbit");
    assert_eq!(o.status.code(), Some(0), "{err}");
    let s = summary(&out);
    let perigee_km = s["perigee_km"].as_f64().unwrap();
    let apogee_km = s["apogee_km"].as_f64().unwrap();
    assert!(perigee_km >= 150.0, "{s}");
    assert_eq!(s["config"]["run"]["orbit_perigee_floor_km"], 150.0);
    let last = final_line(&err);
    assert!(last.starts_with("zulu: orbit: cutoff at t = "), "{err}");
    assert!(
        last.contains(&format!("perigee {perigee_km:.1} km (floor 150.0 km)"))
            && last.contains(&format!("apogee {apogee_km:.1} km")),
        "{last}"
    );
    let _ = std::fs::remove_dir_all(out);
}

/// The same flight with the floor above its perigee: the same cutoff, `suborbital`, exit 3;
/// the flight itself is the same (the floor is reporting only).
#[test]
fn a_perigee_below_the_floor_is_suborbital_and_exits_3() {
    let (nominal, high) = (
        out_dir("endings", "floor_150"),
        out_dir("endings", "floor_400"),
    );
    let o = fly(&config("nominal_iox2.toml"), &nominal, &[] as &[&str]);
    assert_outcome(&o, &nominal, "orbit");
    let o = fly(
        &config("nominal_iox2.toml"),
        &high,
        &["run.orbit_perigee_floor_km=400"],
    );
    let err = stderr(&o);
    assert_outcome(&o, &high, "suborbital");
    assert_eq!(o.status.code(), Some(3), "{err}");
    let s = summary(&high);
    let perigee_km = s["perigee_km"].as_f64().unwrap();
    assert!(perigee_km < 400.0, "{s}");
    let last = final_line(&err);
    assert!(
        last.starts_with("zulu: suborbital: cutoff at t = ")
            && last.contains(&format!(
                "perigee {perigee_km:.1} km below the floor 400.0 km"
            ))
            && last.contains("apogee "),
        "{err}"
    );
    assert!(
        std::fs::read(nominal.join("flight.csv")).unwrap()
            == std::fs::read(high.join("flight.csv")).unwrap(),
        "the floor changed the flight"
    );
    // Out of range: refused, exit 2, naming the key and what is allowed.
    let o = fly(
        &config("nominal_iox2.toml"),
        &high,
        &["run.orbit_perigee_floor_km=-1"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run.orbit_perigee_floor_km") && err.contains("0 ..= 2000 km"),
        "{err}"
    );
    for d in [nominal, high] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// 20 s of flight: stage 1 still burning, no cutoff: `burnout_before_target`, exit 4.
#[test]
fn a_flight_ended_before_cutoff_is_burnout_before_target_and_exits_4() {
    let out = out_dir("endings", "burnout");
    let o = fly(&config("nominal_iox2.toml"), &out, &["run.duration_s=20"]);
    let err = stderr(&o);
    assert_outcome(&o, &out, "burnout_before_target");
    assert_eq!(o.status.code(), Some(4), "{err}");
    let s = summary(&out);
    assert!(s["insertion_time_s"].is_null(), "{s}");
    assert!(s["perigee_km"].is_null(), "{s}");
    let last = final_line(&err);
    assert!(
        last.starts_with("zulu: burnout_before_target: flight ended at t = 19.99 s")
            && last.contains("(plant: duration 20.00 s reached)"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(out);
}

/// An altitude limit the climb exceeds makes the FSW reject every frame above it: after
/// `max_bad_cycles` it enters safe mode (gimbals to the mount, RCS off), not ordered by the
/// ground, and the vehicle flies uncontrolled: `loss_of_control`, exit 5.
#[test]
fn an_fsw_in_safe_mode_not_ordered_by_the_ground_is_loss_of_control_and_exits_5() {
    let out = out_dir("endings", "loss_of_control");
    let o = fly(
        &config("nominal_iox2.toml"),
        &out,
        &["fsw.limits.alt_max_ft=30000", "run.duration_s=60"],
    );
    let err = stderr(&o);
    assert_outcome(&o, &out, "loss_of_control");
    assert_eq!(o.status.code(), Some(5), "{err}");
    let s = summary(&out);
    assert!(s["fsw_safe_mode_cycles"].as_u64().unwrap() > 0, "{s}");
    assert_eq!(s["fsw_ground_safe_mode_cycles"], 0, "{s}");
    assert!(
        final_line(&err).starts_with("zulu: loss_of_control: the FSW was in safe mode"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(out);
}

/// `zulu --help` lists every exit code with its outcome.
#[test]
fn help_lists_every_exit_code() {
    let o = std::process::Command::new(common::zulu())
        .arg("--help")
        .output()
        .unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for (code, what) in [
        (0, "orbit"),
        (1, "aborted"),
        (2, "the config was refused"),
        (3, "suborbital"),
        (4, "burnout_before_target"),
        (5, "loss_of_control"),
        (6, "ground_impact"),
    ] {
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(&format!("{code}  {what}"))),
            "exit {code} ({what}) not in:\n{help}"
        );
    }
}

/// A process stopped by a stop signal that zulu did not send (someone's `kill`) ends its
/// flight cleanly, but the run is `aborted` (exit 1), naming the process and the signal:
/// never the outcome of a flight that ran to its end.
#[test]
fn a_process_stopped_from_outside_is_an_aborted_run_named() {
    for (victim, sig, name) in [
        ("plant", libc::SIGTERM, "SIGTERM"),
        ("fsw", libc::SIGHUP, "SIGHUP"),
        ("plant", libc::SIGINT, "SIGINT"),
    ] {
        let out = out_dir("endings", &format!("outside_{victim}_{sig}"));
        // The child's pid, as zulu wrote it before the flight.
        let pid_of = |_: &std::process::Child| {
            let text = std::fs::read_to_string(out.join("pids.json")).unwrap();
            let pids: serde_json::Value = serde_json::from_str(&text).unwrap();
            pids[victim].as_i64().unwrap()
        };
        let (status, text) = signal_in_flight(&out, "5", pid_of, sig);
        assert_eq!(status.code(), Some(1), "{victim} {name}: {text}");
        assert!(
            text.contains(&format!("{victim} was stopped by {name}"))
                && text.contains("from outside zulu"),
            "{victim} {name}: {text}"
        );
        let s = summary(&out);
        assert_eq!(s["outcome"], "aborted", "{victim} {name}: {s}");
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// A `run.prefix` that starts with `-` is a valid prefix and reaches the processes as one
/// (never read as an option of theirs).
#[test]
fn a_prefix_that_looks_like_an_option_flies() {
    let out = out_dir("endings", "dash_prefix");
    let prefix = format!("-zulu-dash-{}", std::process::id());
    let o = fly(
        &config("nominal_iox2.toml"),
        &out,
        &[
            format!("run.prefix=\"{prefix}\""),
            "run.duration_s=2".into(),
        ],
    );
    assert_short_flight(&o, &out);
}

/// A `ROS_DOMAIN_ID` that is no domain id is refused before any process starts (exit 2),
/// when the run joins ROS 2; a run that does not is not concerned.
#[test]
fn a_bad_ros_domain_id_is_refused_before_the_processes_start() {
    let fly_with_domain = |cfg: &str, domain_id: &str, out: &std::path::Path| {
        Command::new(common::zulu())
            .arg("fly")
            .arg(config(cfg))
            .arg("--out")
            .arg(out)
            .args(["--set", "run.duration_s=1"])
            .env("ROS_DOMAIN_ID", domain_id)
            .output()
            .unwrap()
    };
    for bad in ["abc", "233", "-5"] {
        let out = out_dir("endings", "bad_domain");
        let o = fly_with_domain("nominal_ros2.toml", bad, &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("ROS_DOMAIN_ID") && err.contains(bad),
            "{bad}: {err}"
        );
        assert!(!out.join("pids.json").exists(), "{bad}: nothing started");
    }
    let out = out_dir("endings", "bad_domain_iox2");
    let o = fly_with_domain("nominal_iox2.toml", "abc", &out);
    assert_short_flight(&o, &out);
}

/// Starts a nominal flight into `out` paced at `speedup`x, waits for its first progress line
/// (both processes fly), sends `sig` to the pid `target` picks (zulu's or a child's), and
/// reads the run to its end: its exit status and stderr.
fn signal_in_flight(
    out: &std::path::Path,
    speedup: &str,
    target: impl Fn(&std::process::Child) -> i64,
    sig: libc::c_int,
) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(common::zulu())
        .arg("fly")
        .arg(config("nominal_iox2.toml"))
        .arg("--out")
        .arg(out)
        .args(["--set", &format!("run.lockstep_speedup_max={speedup}")])
        .args(["--set", "run.progress_period_s=1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut text = String::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        text += &line;
        text.push('\n');
        if line.starts_with("zulu: t =") {
            break;
        }
    }
    // SAFETY: kill(2) on zulu, started here, or on a process it started (pid from pids.json).
    unsafe { libc::kill(target(&child) as libc::pid_t, sig) };
    for line in lines {
        text += &line.unwrap();
        text.push('\n');
    }
    (child.wait().unwrap(), text)
}
