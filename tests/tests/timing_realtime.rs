//! Real-time flights on the two cores (docs/timing.md): `zulu fly launch_configs/realtime_iox2.toml`
//! with the FSW at 100 Hz on core 1 under SCHED_FIFO and the plant on core 0, its timing
//! measured per cycle into `timing.json` and held to the config's `[timing]` budgets.
//!
//! Real-time flights must not share the cores with another flight: cargo runs test binaries
//! one at a time, and the tests of this binary take [`CORES`] so they never overlap either.
//! See docs/timing.md for what each figure means.
//!
//! The two strict tests (zero misses over 20 s; exactly one miss from a stall) are
//! `#[ignore]`d in the default run: they are real budget tests that fail, as they should, on
//! a host that cannot schedule a 100 Hz SCHED_FIFO thread on time (this project's shared CI
//! VM: a bare Python SCHED_FIFO sleeper, nothing else running, measured p99 49.5 ms, max
//! 88 ms late, 88 of 1000 wake-ups more than 1 ms late). On a real-time host
//! `ZULU_REALTIME_TESTS=1 ./tests/run.sh` runs them.
//!
//! The default run flies the short stalled flight instead: it asserts only what holds
//! however badly the host schedules us (a 15 ms busy-wait is at least 15 ms; a command sent
//! after its due time cannot be back in time), so it passes on this VM and fails when the
//! timing machinery is broken.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::Mutex;

mod common;
use common::stderr;

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("timing", name)
}

/// Held by every test that flies in real time: one real-time flight on the cores at a time.
static CORES: Mutex<()> = Mutex::new(());

const DURATION_S: f64 = 20.0;
const RATE_HZ: f64 = 100.0;

/// Flies the default real-time config for [`DURATION_S`] with extra `--set`s.
fn fly_realtime(out: &Path, sets: &[String]) -> Output {
    fly_realtime_for(DURATION_S, out, sets)
}

/// Flies the default real-time config for `duration_s` with extra `--set`s.
fn fly_realtime_for(duration_s: f64, out: &Path, sets: &[String]) -> Output {
    let mut all = vec![format!("run.duration_s={duration_s}")];
    all.extend_from_slice(sets);
    common::fly(&common::config("realtime_iox2.toml"), out, &all)
}

/// Flies the real-time config for `duration_s` with a 15 ms stall injected into the FSW at
/// `stall_at_s`; the flight must fail its budgets. Returns its stderr.
fn fly_stalled(duration_s: f64, stall_at_s: f64, out: &Path) -> String {
    let o = fly_realtime_for(
        duration_s,
        out,
        &[
            format!("timing.inject_stall_at_s={stall_at_s}"),
            "timing.inject_stall_ms=15".to_string(),
        ],
    );
    let err = stderr(&o);
    // A broken budget fails the run (aborted, exit 1), not only a short flight's exit 4.
    assert_eq!(
        o.status.code(),
        Some(1),
        "a 15 ms stall passed the budgets: {err}"
    );
    err
}

fn timing_json(out: &Path) -> serde_json::Value {
    let p = out.join("timing.json");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).expect("timing.json is JSON")
}

fn f(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("timing.json: {} is not a number: {x}", path.join(".")))
}

/// The default budgets of `launch_configs/realtime_iox2.toml` (`[timing]`).
fn default_budgets() -> (f64, f64) {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch_configs/realtime_iox2.toml"),
    )
    .expect("realtime_iox2.toml");
    let t: toml::Table = text.parse().expect("realtime_iox2.toml is TOML");
    let num = |k: &str| {
        t["timing"][k]
            .as_float()
            .or_else(|| t["timing"][k].as_integer().map(|i| i as f64))
            .unwrap_or_else(|| panic!("realtime_iox2.toml: timing.{k}"))
    };
    (num("compute_budget_us"), num("jitter_budget_us"))
}

/// Rows of a timing CSV as (header, rows of numbers).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let num = |s: &str| match s {
        "true" => 1.0,
        "false" => 0.0,
        s => s.parse().unwrap_or(f64::NAN),
    };
    let rows = lines.map(|l| l.split(',').map(num).collect()).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Every field docs/timing.md promises in `timing.json`, present and sane; the three histograms.
fn assert_timing_json_complete(t: &serde_json::Value, out: &Path) {
    for k in [
        "frames",
        "deadline_misses",
        "overruns",
        "sched_policy",
        "fsw_core",
        "plant_core",
        "rate_hz",
        "transport",
        "frames_skipped",
        "missed_releases",
        "late_commands",
    ] {
        assert!(!t[k].is_null(), "timing.json lacks {k}: {t}");
    }
    for d in [
        "release_jitter_us",
        "fsw_compute_us",
        "sensor_to_command_us",
    ] {
        for p in ["p50", "p99", "p999", "max"] {
            let v = f(t, &[d, p]);
            assert!(v.is_finite() && v >= 0.0, "{d}.{p} = {v}");
        }
        assert!(
            f(t, &[d, "p50"]) <= f(t, &[d, "p99"])
                && f(t, &[d, "p99"]) <= f(t, &[d, "p999"])
                && f(t, &[d, "p999"]) <= f(t, &[d, "max"]),
            "{d} percentiles out of order: {}",
            t[d]
        );
    }
    assert_eq!(t["transport"], "iceoryx2");
    assert_eq!(
        (t["fsw_core"].as_u64(), t["plant_core"].as_u64()),
        (Some(1), Some(0))
    );
    assert_eq!(f(t, &["rate_hz"]), RATE_HZ);
    for png in [
        "timing_release_jitter_us.png",
        "timing_fsw_compute_us.png",
        "timing_sensor_to_command_us.png",
    ] {
        let len = std::fs::metadata(out.join(png))
            .unwrap_or_else(|e| panic!("{png}: {e}"))
            .len();
        assert!(len > 10_000, "{png} is only {len} bytes");
    }
}

/// Rows of a timing CSV where column `flag` is set.
fn count_set(header: &[String], rows: &[Vec<f64>], flag: &str) -> u64 {
    let c = col(header, flag);
    rows.iter().filter(|r| r[c] != 0.0).count() as u64
}

/// CI-safe (runs by default, on this VM too): a 6 s real-time flight with a 15 ms stall at
/// 3 s, under the default budgets. Host descheduling can add misses, overruns and jitter
/// anywhere, so nothing here counts them exactly; what it asserts holds on any host: the
/// stalled cycle computes >= 15 ms and overruns; its command leaves after its frame was due,
/// so the FSW counts it late and the plant records that same frame as a miss; `timing.json`
/// agrees with the per-cycle CSVs it summarises; the live telemetry carries the counters;
/// and `zulu fly` fails naming the compute budget and its overshoot.
#[test]
fn a_short_realtime_flight_with_a_stall_records_the_stall_as_a_miss_and_fails_the_compute_budget() {
    let _cores = CORES.lock().unwrap_or_else(|e| e.into_inner());
    let out = out_dir("ci_stall");
    let stall_at_s = 3.0;
    let err = fly_stalled(6.0, stall_at_s, &out);
    let t = timing_json(&out);
    assert_timing_json_complete(&t, &out);

    // The compute budget line, with its figures: max >= the stall, over by max - budget.
    let (compute_budget_us, _) = default_budgets();
    let line = err
        .split("timing budget broken: ")
        .find(|l| l.starts_with("FSW compute time: max "))
        .unwrap_or_else(|| panic!("no compute budget line: {err}"));
    let nums: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    let (max_us, budget_us, over_us) = (nums[0], nums[1], nums[2]);
    assert!(max_us >= 15_000.0, "{line}");
    assert_eq!(budget_us, compute_budget_us, "{line}");
    assert!((over_us - (max_us - budget_us)).abs() < 0.2, "{line}");
    assert!(
        (max_us - f(&t, &["fsw_compute_us", "max"])).abs() < 0.2,
        "{line} vs {t}"
    );

    // The stalled cycle: the first one at or after the stall time computing >= 15 ms.
    let (fh, frows) = csv(&out.join("fsw_timing.csv"));
    let (fseq, compute) = (col(&fh, "seq"), col(&fh, "compute_ns"));
    let (overrun, late) = (col(&fh, "overrun"), col(&fh, "deadline_miss"));
    let stall_seq = stall_at_s * RATE_HZ;
    let stalled = frows
        .iter()
        .find(|r| r[fseq] >= stall_seq && r[compute] >= 15e6)
        .unwrap_or_else(|| panic!("no cycle of >= 15 ms at or after seq {stall_seq}"));
    let seq = stalled[fseq];
    assert!(
        (stall_seq..stall_seq + 10.0).contains(&seq),
        "stalled cycle answered seq {seq}, stall at seq {stall_seq}"
    );
    assert!(stalled[overrun] != 0.0, "the 15 ms cycle is no overrun");
    assert!(
        stalled[late] != 0.0,
        "the FSW did not count its 15 ms late command"
    );

    // The plant recorded that frame as a deadline miss.
    let (ph, prows) = csv(&out.join("plant_timing.csv"));
    let (pseq, miss) = (col(&ph, "seq"), col(&ph, "deadline_miss"));
    let row = prows
        .iter()
        .find(|r| r[pseq] == seq)
        .unwrap_or_else(|| panic!("plant_timing.csv has no seq {seq}"));
    assert!(
        row[miss] != 0.0,
        "the plant took the stalled frame's command in time"
    );

    // timing.json's counts are the CSVs' counts.
    assert_eq!(f(&t, &["frames"]), prows.len() as f64, "{t}");
    assert_eq!(
        f(&t, &["deadline_misses"]),
        count_set(&ph, &prows, "deadline_miss") as f64
    );
    assert_eq!(
        f(&t, &["overruns"]),
        count_set(&fh, &frows, "overrun") as f64
    );
    assert!(
        f(&t, &["frames"]) >= 5.0 * RATE_HZ,
        "a 6 s flight flew {} frames",
        t["frames"]
    );

    // Live: the FSW's telemetry after the stall carries its counters.
    let fsw: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("fsw_stats.json")).expect("fsw_stats.json"),
    )
    .expect("fsw_stats.json is JSON");
    let late_fsw = count_set(&fh, &frows, "deadline_miss") as f64;
    assert_eq!(f(&fsw, &["deadline_misses"]), late_fsw, "{fsw}");
    let (th, trows) = csv(&out.join("fsw_record.csv"));
    let tcol = |name: &str| col(&th, &format!("telemetry.{name}"));
    let after_stall = trows
        .iter()
        .find(|r| r[tcol("seq")] > seq)
        .expect("telemetry after the stall");
    assert!(after_stall[tcol("deadline_misses")] >= 1.0);
    assert!(after_stall[tcol("overruns")] >= 1.0);
    assert!(after_stall[tcol("max_cycle_time_ns")] >= 15e6);
    let last = trows.last().expect("fsw_record.csv has rows");
    assert!(last[tcol("deadline_misses")] <= late_fsw);
    assert!(last[tcol("missed_releases")] <= f(&fsw, &["missed_releases"]));
    assert_eq!(
        last[tcol("publish_failures")],
        f(&fsw, &["publish_failures"])
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
#[ignore = "needs a quiet real-time host: on this shared VM a bare SCHED_FIFO sleeper wakes up to 88 ms late (docs/timing.md); run with ZULU_REALTIME_TESTS=1 tests/run.sh"]
fn a_20_s_realtime_iceoryx2_flight_has_no_deadline_miss_and_meets_the_default_budgets() {
    let _cores = CORES.lock().unwrap_or_else(|e| e.into_inner());
    let out = out_dir("nominal");
    let o = fly_realtime(&out, &[]);
    common::assert_short_flight(&o, &out);
    let t = timing_json(&out);

    // The documented fields, all of them, and the histograms.
    assert_timing_json_complete(&t, &out);
    assert_eq!(t["sched_policy"], "SCHED_FIFO");

    // Every frame of the 20 s flew and was answered in its own frame.
    let frames = f(&t, &["frames"]);
    let expected = DURATION_S * RATE_HZ;
    assert!(
        (frames - expected).abs() <= 2.0,
        "{frames} frames in {DURATION_S} s at {RATE_HZ} Hz"
    );
    assert_eq!(f(&t, &["deadline_misses"]), 0.0, "{t}");
    assert_eq!(f(&t, &["overruns"]), 0.0, "{t}");
    for k in ["frames_skipped", "missed_releases", "late_commands"] {
        assert_eq!(f(&t, &[k]), 0.0, "{k}: {t}");
    }
    // Every answered frame has its latency; none of the FSW's cycles went without a frame.
    assert_eq!(f(&t, &["sensor_to_command_us", "count"]), frames, "{t}");

    let (compute_budget_us, jitter_budget_us) = default_budgets();
    assert!(
        f(&t, &["fsw_compute_us", "max"]) <= compute_budget_us,
        "compute {} over budget {compute_budget_us}",
        t["fsw_compute_us"]
    );
    assert!(
        f(&t, &["release_jitter_us", "p999"]) <= jitter_budget_us,
        "jitter {} over budget {jitter_budget_us}",
        t["release_jitter_us"]
    );
    // The answer is back inside the frame (10 ms), and typically within microseconds: the
    // FSW is released before the plant publishes and polls for the frame, so the median is
    // within the compute budget (the goal, reported in docs/timing.md: <= 10 us).
    assert!(f(&t, &["sensor_to_command_us", "max"]) < 9_500.0, "{t}");
    assert!(
        f(&t, &["sensor_to_command_us", "p50"]) < compute_budget_us,
        "{t}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
#[ignore = "needs a quiet real-time host: on this shared VM a bare SCHED_FIFO sleeper wakes up to 88 ms late (docs/timing.md); run with ZULU_REALTIME_TESTS=1 tests/run.sh"]
fn an_injected_15_ms_stall_is_exactly_one_deadline_miss_counted_and_reported() {
    let _cores = CORES.lock().unwrap_or_else(|e| e.into_inner());
    let out = out_dir("stall");
    let stall_at_s = 10.0;
    let err = fly_stalled(DURATION_S, stall_at_s, &out);
    assert!(
        err.contains("deadline misses: 1 > allowed 0 (over by 1)"),
        "the miss is not reported with its excess: {err}"
    );
    assert!(
        err.contains("FSW compute time: max"),
        "the stalled cycle's compute time is not reported: {err}"
    );
    let t = timing_json(&out);
    assert_eq!(f(&t, &["deadline_misses"]), 1.0, "{t}");
    assert_eq!(f(&t, &["overruns"]), 1.0, "{t}");
    // The stalled cycle's command reaches the plant during the next frame: late, counted.
    // The stall (15 ms from a release 0.2 ms before the frame) ends before the release
    // after next, so no release is skipped and the next cycle finds only its own frame.
    assert_eq!(f(&t, &["late_commands"]), 1.0, "{t}");
    assert_eq!(f(&t, &["missed_releases"]), 0.0, "{t}");
    assert_eq!(f(&t, &["frames_skipped"]), 0.0, "{t}");
    let stalled_us = f(&t, &["fsw_compute_us", "max"]);
    assert!(
        (15_000.0..20_000.0).contains(&stalled_us),
        "the stalled cycle took {stalled_us} us"
    );

    // The one miss is the frame the stalled cycle answered, at the stall's time.
    let (ph, prows) = csv(&out.join("plant_timing.csv"));
    let (seq, miss) = (col(&ph, "seq"), col(&ph, "deadline_miss"));
    let missed: Vec<f64> = prows
        .iter()
        .filter(|r| r[miss] != 0.0)
        .map(|r| r[seq])
        .collect();
    let (fh, frows) = csv(&out.join("fsw_timing.csv"));
    let (fseq, compute) = (col(&fh, "seq"), col(&fh, "compute_ns"));
    let stalled: Vec<f64> = frows
        .iter()
        .filter(|r| r[compute] >= 15e6)
        .map(|r| r[fseq])
        .collect();
    assert_eq!(stalled.len(), 1, "stalled cycles: {stalled:?}");
    assert_eq!(missed, stalled, "the miss is not the stalled cycle's frame");
    let missed_t_s = missed[0] / RATE_HZ;
    assert!(
        (stall_at_s..stall_at_s + 0.05).contains(&missed_t_s),
        "missed frame at t = {missed_t_s} s, stall at {stall_at_s} s"
    );
    let _ = std::fs::remove_dir_all(&out);
}
