//! Faults of a run's records and of its processes' lifetime, through the real binaries: a
//! full disk mid-flight, a SIGKILLed plant, a SIGKILLed launcher, and two runs sharing an
//! output directory or a fixed iceoryx2 prefix.
//!
//! Timing: the flights are paced (`run.lockstep_speedup_max`) so that a fault lands
//! mid-flight; every wait is bounded and generous (a loaded 2-core machine), and the
//! assertions are on simulated time and on what the run reported, never on wall-clock speed.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{mpsc, RwLock, RwLockReadGuard, RwLockWriteGuard};
use std::time::{Duration, Instant};

mod common;
use common::{config, zulu};

use zulu_bus::iox2::ROOT_DIR;

/// Every launcher start removes the shared memory of runs whose processes are dead, so a test
/// that looks at what a killed run left must not overlap another test's run: it takes this
/// lock exclusively, every other test shared.
static RUNS: RwLock<()> = RwLock::new(());

fn shared_runs() -> RwLockReadGuard<'static, ()> {
    RUNS.read().unwrap_or_else(|p| p.into_inner())
}

fn exclusive_runs() -> RwLockWriteGuard<'static, ()> {
    RUNS.write().unwrap_or_else(|p| p.into_inner())
}

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("records", name)
}

/// A `zulu fly` in flight: its stderr lines come through `lines` (and are kept in `text`).
struct Flight {
    child: Child,
    lines: mpsc::Receiver<String>,
    text: String,
}

impl Flight {
    fn start(cfg: &str, out: &Path, sets: &[&str]) -> Self {
        let mut cmd = Command::new(zulu());
        cmd.arg("fly").arg(config(cfg)).arg("--out").arg(out);
        for s in sets {
            cmd.arg("--set").arg(s);
        }
        let mut child = cmd
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start zulu");
        let pipe = child.stderr.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self {
            child,
            lines,
            text: String::new(),
        }
    }

    /// Waits (at most `limit`) for a stderr line for which `pick` gives a value.
    fn wait_line<T>(&mut self, limit: Duration, mut pick: impl FnMut(&str) -> Option<T>) -> T {
        let t0 = Instant::now();
        loop {
            let left = limit.saturating_sub(t0.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.text.push_str(&l);
                    self.text.push('\n');
                    if let Some(v) = pick(&l) {
                        return v;
                    }
                }
                Err(_) => panic!(
                    "no such line within {limit:?}; stderr so far:\n{}",
                    self.text
                ),
            }
        }
    }

    /// Waits (at most `limit`) for zulu to exit; its whole stderr then.
    fn wait(&mut self, limit: Duration) -> ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                while let Ok(l) = self.lines.recv_timeout(Duration::from_secs(2)) {
                    self.text.push_str(&l);
                    self.text.push('\n');
                }
                return st;
            }
            if t0.elapsed() > limit {
                let _ = self.child.kill();
                panic!(
                    "zulu still running after {limit:?} (a hang); stderr:\n{}",
                    self.drain()
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn drain(&mut self) -> String {
        while let Ok(l) = self.lines.try_recv() {
            self.text.push_str(&l);
            self.text.push('\n');
        }
        self.text.clone()
    }
}

/// Simulated time of a progress line (`zulu: t =   20.00 s  alt = ...`).
fn progress_t(line: &str) -> Option<f64> {
    let rest = line.strip_prefix("zulu: t =")?;
    rest.trim_start().split(' ').next()?.parse().ok()
}

/// The pids `zulu fly` wrote into the run directory (waits for the file, bounded).
fn pids(out: &Path) -> (i32, i32) {
    let t0 = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(out.join("pids.json")) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
                return (
                    v["plant"].as_i64().unwrap() as i32,
                    v["fsw"].as_i64().unwrap() as i32,
                );
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "no pids.json");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn kill(pid: i32, sig: libc::c_int) {
    // SAFETY: kill(2) of a pid this test started (or its launcher did); no pointers.
    unsafe { libc::kill(pid, sig) };
}

/// Gone or a zombie (reparented to an init that may not reap).
fn exited(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with('Z')),
    }
}

/// The `t = ...` of the launcher's failure line (`zulu: flight failed at t = 35.70 s ...`).
fn failure_t(stderr: &str) -> f64 {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("zulu: flight failed at t = "))
        .unwrap_or_else(|| panic!("no failure line in:\n{stderr}"));
    line["zulu: flight failed at t = ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// The last `t_s` of a run's flight.csv.
fn last_csv_t(out: &Path) -> f64 {
    let text = std::fs::read_to_string(out.join("flight.csv")).expect("flight.csv");
    let last = text.lines().last().unwrap();
    last.split(',').next().unwrap().parse().unwrap_or(0.0)
}

/// Every iceoryx2 file of prefix `p` (in /dev/shm and under the iceoryx2 root directory).
fn shm_files(p: &str) -> Vec<PathBuf> {
    zulu_bus::iox2::RunPrefix::new(p).unwrap().files()
}

/// A full disk mid-flight (a 768 KiB tmpfs as the output directory) ends the flight at
/// once and loudly: no hang, exit code 1, the cause (disk full, the file, the OS error, the
/// time the flight stopped) in the launcher's failure report. Skipped with a message where
/// mounting is not permitted.
#[test]
fn a_full_disk_ends_the_flight_with_its_cause_and_never_hangs() {
    let _runs = shared_runs();
    let mnt = out_dir("tmpfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=768k", "zulu_records_test"])
        .arg(&mnt)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root / CAP_SYS_ADMIN)");
        return;
    }
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg("-l").arg(&self.0).status();
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
    let _unmount = Unmount(mnt.clone());
    let out = mnt.join("run");
    // 20x: the records reach the disk (one flush a second) while the flight is on.
    let mut f = Flight::start(
        "nominal_iox2.toml",
        &out,
        &["run.lockstep_speedup_max=20", "run.duration_s=300"],
    );
    let st = f.wait(Duration::from_secs(120));
    let err = f.text.clone();
    assert_eq!(st.code(), Some(1), "{err}");
    assert!(err.contains("zulu: flight failed"), "{err}");
    // The cause, from the process that hit it, in the launcher's report.
    let report = err
        .lines()
        .filter(|l| l.starts_with("zulu: flight failed"))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(report.contains("exited with status 1: "), "{report}");
    assert!(report.contains("disk full writing "), "{report}");
    assert!(report.contains(".rec in "), "{report}");
    assert!(report.contains("os error 28"), "{report}");
    let stopped_t: f64 = report
        .split("flight stopped at t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no stop time in {report}"));
    assert!(
        stopped_t > 0.0 && stopped_t < 250.0,
        "stopped mid-flight, not at the end: {report}"
    );
    // summary.json is whole or absent (then the report names it), never empty or cut short.
    match std::fs::read_to_string(out.join("summary.json")) {
        Ok(text) => {
            let s: serde_json::Value = serde_json::from_str(&text)
                .unwrap_or_else(|e| panic!("summary.json cut short ({e}): {text:?}"));
            assert_eq!(s["outcome"], "aborted", "{s}");
        }
        Err(_) => assert!(err.contains("cannot write summary.json"), "{err}"),
    }
}

/// A SIGKILLed plant loses at most about a flush period of its records: at 5x real time,
/// killed at t >= 20 s, its records reach within 10 s of simulated time (2 s of wall
/// clock) of the kill; and the reported failure time is the last frame the plant reached
/// (the FSW's last frame), not the end of the truncated records.
#[test]
fn a_killed_plant_loses_at_most_a_flush_period_and_the_failure_time_is_true() {
    let _runs = shared_runs();
    let out = out_dir("kill_plant");
    let mut f = Flight::start(
        "nominal_iox2.toml",
        &out,
        &[
            "run.lockstep_speedup_max=5",
            "run.duration_s=120",
            "run.progress_period_s=5",
        ],
    );
    let seen_t = f.wait_line(Duration::from_secs(60), |l| {
        progress_t(l).filter(|t| *t >= 20.0)
    });
    let (plant, _) = pids(&out);
    kill(plant, libc::SIGKILL);
    let st = f.wait(Duration::from_secs(60));
    let err = f.text.clone();
    assert_eq!(st.code(), Some(1), "{err}");
    assert!(
        err.contains("plant was killed by SIGKILL (signal 9)"),
        "{err}"
    );
    let reported = failure_t(&err);
    // The plant had reached `seen_t` when it said so; the kill followed within a few wall
    // seconds at most (5 s of sim per wall second).
    assert!(
        reported >= seen_t && reported < seen_t + 20.0,
        "reported t = {reported}, plant seen at {seen_t}: {err}"
    );
    let records_t = last_csv_t(&out);
    assert!(
        records_t >= reported - 10.0,
        "records end at {records_t} s, the plant reached {reported} s: more than ~1 s of wall clock lost"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// A SIGKILLed launcher takes its children with it (parent-death signal): both exit within
/// a few seconds, their records flushed (SIGTERM is their clean stop). The next run removes
/// what the dead run left (its prefix lock, any iceoryx2 files).
#[test]
fn children_die_with_a_killed_launcher_and_the_next_run_cleans_up() {
    let _runs = shared_runs();
    let out = out_dir("kill_zulu");
    let mut f = Flight::start(
        "nominal_iox2.toml",
        &out,
        &[
            "run.lockstep_speedup_max=5",
            "run.duration_s=120",
            "run.progress_period_s=5",
        ],
    );
    f.wait_line(Duration::from_secs(60), |l| {
        progress_t(l).filter(|t| *t >= 5.0)
    });
    let (plant, fsw) = pids(&out);
    let zulu_pid = f.child.id();
    let prefix_of_run = format!("zulu_{zulu_pid}_");
    kill(zulu_pid as i32, libc::SIGKILL);
    let _ = f.child.wait();
    let t0 = Instant::now();
    while !(exited(plant) && exited(fsw)) {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "plant (pid {plant}, exited: {}) or fsw (pid {fsw}, exited: {}) still flying without their launcher",
            exited(plant),
            exited(fsw)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Their records were flushed on the way out: the truth record holds the flight so far.
    let truth = std::fs::metadata(out.join("plant_truth.rec")).expect("plant_truth.rec");
    assert!(
        truth.len() > 10_000,
        "truth record of {} bytes",
        truth.len()
    );
    assert!(
        leftovers(&prefix_of_run)
            .iter()
            .any(|p| p.to_string_lossy().ends_with(".lock")),
        "the killed launcher left its prefix lock"
    );
    let next = out_dir("kill_zulu_next");
    let mut g = Flight::start("nominal_iox2.toml", &next, &["run.duration_s=1"]);
    let st = g.wait(Duration::from_secs(60));
    assert_eq!(
        st.code(),
        Some(common::outcome_code("burnout_before_target")),
        "1 s of flight, no cutoff: {}",
        g.text
    );
    assert!(
        leftovers(&prefix_of_run).is_empty(),
        "the next run left the dead run's {:?}",
        leftovers(&prefix_of_run)
    );
    for d in [out, next] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A launcher and both its processes SIGKILLed at once (nothing ran any cleanup): the
/// iceoryx2 shared memory they leave is removed by the next run.
#[test]
fn the_shared_memory_of_a_run_killed_outright_is_removed_by_the_next_run() {
    let _runs = exclusive_runs();
    let out = out_dir("kill_all");
    let mut f = Flight::start(
        "nominal_iox2.toml",
        &out,
        &[
            "run.lockstep_speedup_max=5",
            "run.duration_s=120",
            "run.progress_period_s=5",
        ],
    );
    f.wait_line(Duration::from_secs(60), |l| {
        progress_t(l).filter(|t| *t >= 5.0)
    });
    let (plant, fsw) = pids(&out);
    let zulu_pid = f.child.id();
    let prefix_of_run = format!("zulu_{zulu_pid}_");
    for p in [plant, fsw, zulu_pid as i32] {
        kill(p, libc::SIGKILL);
    }
    let _ = f.child.wait();
    let t0 = Instant::now();
    while !(exited(plant) && exited(fsw)) {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "SIGKILL not delivered"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let left = leftovers(&prefix_of_run);
    assert!(
        left.iter()
            .any(|p| p.starts_with("/dev/shm") && !p.starts_with(ROOT_DIR)),
        "a run killed outright leaves shared memory: {left:?}"
    );
    let next = out_dir("kill_all_next");
    let mut g = Flight::start("nominal_iox2.toml", &next, &["run.duration_s=1"]);
    let st = g.wait(Duration::from_secs(60));
    assert_eq!(
        st.code(),
        Some(common::outcome_code("burnout_before_target")),
        "1 s of flight, no cutoff: {}",
        g.text
    );
    assert!(
        g.text.contains("removed the iceoryx2 files of"),
        "{}",
        g.text
    );
    assert_eq!(leftovers(&prefix_of_run), Vec::<PathBuf>::new());
    for d in [out, next] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Every file of a unique run prefix `zulu_<pid>_` (any ns), its lock file included.
fn leftovers(pid_prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut scan = vec![PathBuf::from("/dev/shm")];
    while let Some(dir) = scan.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(pid_prefix) {
                found.push(e.path());
            } else if e.file_type().is_ok_and(|t| t.is_dir()) && e.path().starts_with(ROOT_DIR) {
                // The iceoryx2 root directory and everything under it, the locks included.
                scan.push(e.path());
            }
        }
    }
    found
}

/// Two runs at once into one output directory, or with one fixed `run.prefix`: the second
/// is refused at once (exit 2, the refusal code), naming what is in use; the first flies on;
/// once it has ended both are free again.
#[test]
fn a_second_run_into_a_busy_out_or_prefix_is_refused_at_once() {
    let _runs = shared_runs();
    let (a, b) = (out_dir("lock_a"), out_dir("lock_b"));
    let prefix = format!("zulu-locktest-{}", std::process::id());
    let prefix_set = format!("run.prefix={prefix}");
    let mut first = Flight::start(
        "nominal_iox2.toml",
        &a,
        &[
            "run.lockstep_speedup_max=5",
            "run.duration_s=120",
            "run.progress_period_s=5",
            &prefix_set,
        ],
    );
    first.wait_line(Duration::from_secs(60), progress_t);
    let refused = |out: &Path, sets: &[&str]| {
        let mut g = Flight::start("nominal_iox2.toml", out, sets);
        let st = g.wait(Duration::from_secs(30));
        (st, g.text)
    };
    let (st, err) = refused(&a, &["run.duration_s=1"]);
    assert_eq!(st.code(), Some(2), "{err}");
    assert!(
        err.contains("output directory") && err.contains("in use by another run"),
        "{err}"
    );
    assert!(
        err.contains(&format!("zulu pid {}", first.child.id())),
        "{err}"
    );
    let (st, err) = refused(&b, &["run.duration_s=1", &prefix_set]);
    assert_eq!(st.code(), Some(2), "{err}");
    assert!(
        err.contains("iceoryx2 prefix") && err.contains("in use by another run"),
        "{err}"
    );
    // The first run was not disturbed: its files are still there and it still flies.
    assert!(a.join("pids.json").is_file());
    assert!(
        first.child.try_wait().unwrap().is_none(),
        "the first run still flies"
    );
    kill(first.child.id() as i32, libc::SIGINT);
    let st = first.wait(Duration::from_secs(60));
    assert_eq!(st.code(), Some(1), "interrupted: {}", first.text);
    assert!(shm_files(&prefix).is_empty());
    // Free again: both at once succeed now.
    let mut g = Flight::start("nominal_iox2.toml", &a, &["run.duration_s=1", &prefix_set]);
    let st = g.wait(Duration::from_secs(60));
    assert_eq!(
        st.code(),
        Some(common::outcome_code("burnout_before_target")),
        "1 s of flight, no cutoff: {}",
        g.text
    );
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A process whose launcher is gone before it could ask for the parent-death signal (the
/// race `die_with_parent` checks: its parent is not the pid the launcher gave) refuses to
/// fly, at once, saying why.
#[test]
fn a_process_started_after_its_launcher_died_refuses_to_fly() {
    let _runs = shared_runs();
    let out = out_dir("orphan");
    std::fs::create_dir_all(&out).unwrap();
    for bin in ["plant", "fsw"] {
        let o = Command::new(common::workspace_binary(bin))
            .args([
                "--config",
                "/nonexistent.toml",
                "--prefix",
                "zulu_orphan_test_",
            ])
            .arg("--out")
            .arg(&out)
            // Not this process (the real parent): as if the launcher had died and the
            // process been reparented before it started.
            .env(zulu_runtime::LAUNCHER_PID_ENV, "1")
            .output()
            .expect("run the process");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{bin}: {err}");
        assert!(
            err.contains(&format!(
                "{bin}: error: the launcher (pid 1) is gone already"
            )),
            "{bin}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
