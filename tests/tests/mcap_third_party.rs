//! `flight.mcap` opened by a third-party reader: Python `mcap` + `mcap-ros2-support` from PyPI
//! (venv cached under `$HOME/.cache/zulu/` by `tests/python/setup_venv.sh`) decode every
//! message of a `zulu fly` run from its ros2msg schema and CDR bytes; every bus topic must
//! have its channel, the counts per channel must match the run's records (checked here and,
//! independently, by `read_mcap.py` given the run directory) and the decoded values the
//! flown ones.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

fn record_rows(path: &Path) -> u64 {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .count() as u64
        - 1
}

fn last_cell(path: &Path, column: &str) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == column).unwrap();
    lines.last().unwrap().split(',').nth(i).unwrap().to_string()
}

#[test]
fn python_mcap_ros2_decodes_every_message_of_a_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mcap_third_party");
    let _ = std::fs::remove_dir_all(&dir);
    let out = common::fly(
        &common::config("nominal_iox2.toml"),
        &dir,
        &["run.duration_s=20"],
    );
    common::assert_short_flight(&out, &dir);

    let venv = Command::new(root.join("python/setup_venv.sh"))
        .output()
        .unwrap();
    assert!(
        venv.status.success(),
        "tests/python/setup_venv.sh failed: {}",
        String::from_utf8_lossy(&venv.stderr)
    );
    let venv = PathBuf::from(String::from_utf8(venv.stdout).unwrap().trim());
    let read = Command::new(venv.join("bin/python"))
        .arg(root.join("python/read_mcap.py"))
        .arg(dir.join("flight.mcap"))
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        read.status.success(),
        "read_mcap.py: {}",
        String::from_utf8_lossy(&read.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&read.stdout).unwrap();

    assert_eq!(
        got["mismatches"],
        serde_json::json!([]),
        "read_mcap.py: {got}"
    );

    // Every bus topic, its record file and the rows it must hold in this 20 s run.
    let truth = record_rows(&dir.join("plant_truth.csv"));
    assert_eq!(truth, 2000, "20 s at 100 Hz");
    let heartbeats = |file: &str| record_rows(&dir.join(file));
    let expected = [
        (
            "/zulu/sensor_frame",
            record_rows(&dir.join("plant_sensors.csv")),
        ),
        (
            "/zulu/actuator_command",
            record_rows(&dir.join("fsw_record.csv")),
        ),
        (
            "/zulu/fsw_telemetry",
            record_rows(&dir.join("fsw_record.csv")),
        ),
        ("/zulu/plant_truth", truth),
        ("/zulu/fsw/health", heartbeats("fsw_health.csv")),
        ("/zulu/plant/health", heartbeats("plant_health.csv")),
    ];
    let counts = got["counts"].as_object().unwrap();
    for (topic, rows) in expected {
        assert_eq!(
            counts.get(topic).and_then(|c| c.as_u64()),
            Some(rows),
            "{topic}: channel missing or its count differs from the record ({rows} rows): {got}"
        );
    }
    assert_eq!(
        counts.len(),
        expected.len(),
        "one channel per bus topic: {got}"
    );
    // Lockstep: one sensor frame per truth sample and per command; a heartbeat every
    // `run.health_period_frames` (10) frames plus the final one.
    assert_eq!(expected[0].1, truth, "one SensorFrame per frame");
    assert_eq!(expected[1].1, truth, "one ActuatorCommand per frame");
    for (topic, rows) in &expected[4..] {
        assert!(
            (truth / 10..=truth / 10 + 2).contains(rows),
            "{topic}: {rows} heartbeats in {truth} frames"
        );
    }
    for (topic, enc) in got["encodings"].as_object().unwrap() {
        assert_eq!(enc[1], "ros2msg", "{topic}");
        assert_eq!(enc[2], "cdr", "{topic}");
    }
    assert_eq!(got["log_time_is_stamp"], true);

    // Values: the last PlantTruth as Python decoded it equals the record bit for bit.
    let last = &got["last"]["/zulu/plant_truth"];
    let alt: f64 = last_cell(&dir.join("plant_truth.csv"), "alt_ft")
        .parse()
        .unwrap();
    assert_eq!(
        last["alt_ft"].as_f64().unwrap().to_bits(),
        alt.to_bits(),
        "{last}"
    );
    let q3: f64 = last_cell(&dir.join("plant_truth.csv"), "quat_body_to_eci.3")
        .parse()
        .unwrap();
    assert_eq!(
        last["quat_body_to_eci"][3].as_f64().unwrap().to_bits(),
        q3.to_bits()
    );
    assert_eq!(last["stage"], 1);
    assert_eq!(last["seq"], truth - 1);
    let cmd = &got["last"]["/zulu/actuator_command"];
    assert_eq!(cmd["ignite_stage1"], true, "{cmd}");
    assert_eq!(cmd["cutoff"], false, "{cmd}");
    assert_eq!(cmd["phase"], 2, "stage1 at 20 s: {cmd}");
    let frame = &got["last"]["/zulu/sensor_frame"];
    assert_eq!(frame["seq"], truth - 1, "{frame}");
    assert_eq!(frame["stage"], 1, "{frame}");
    let nav_alt: f64 = last_cell(&dir.join("plant_sensors.csv"), "nav_alt_ft")
        .parse()
        .unwrap();
    assert_eq!(
        frame["nav_alt_ft"].as_f64().unwrap().to_bits(),
        nav_alt.to_bits()
    );
    // The last heartbeat of each process says it finished.
    assert_eq!(got["last"]["/zulu/fsw/health"]["state"], 4, "{got}");
    assert_eq!(got["last"]["/zulu/fsw/health"]["node"], 1, "{got}");
    assert_eq!(got["last"]["/zulu/plant/health"]["state"], 4, "{got}");
    assert_eq!(got["last"]["/zulu/plant/health"]["node"], 2, "{got}");
}
