//! What the end-to-end test files share: the `zulu` launcher with the `plant` and `fsw` it
//! starts, the shipped configs, fresh output folders, and one `zulu fly` run.
//!
//! `zulu`, `fsw` and `plant` live in other packages, and `cargo test` does not build another
//! package's binaries: `tests/run.sh` builds them first; a test run that lacks them says how.

#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The launcher, or why it cannot fly (its processes are not built next to it).
pub fn zulu_checked() -> Result<PathBuf, String> {
    let zulu = workspace_binary("zulu");
    for sibling in ["zulu", "plant", "fsw"] {
        let p = zulu.with_file_name(sibling);
        if !p.is_file() {
            return Err(format!(
                "{} is not built. Build the workspace's binaries first (tests/run.sh does, or: \
                 cargo build --release --workspace --bins)",
                p.display()
            ));
        }
    }
    Ok(zulu)
}

/// A binary of the workspace, in the profile directory the test itself was built into
/// (`target/<profile>/deps/<test>` runs; `target/<profile>/<name>` is the binary).
pub fn workspace_binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test's own path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("a test runs from target/<profile>/deps");
    profile_dir.join(name)
}

/// The launcher; panics with the build hint when its processes are missing.
pub fn zulu() -> PathBuf {
    zulu_checked().unwrap_or_else(|e| panic!("{e}"))
}

/// A shipped config, `launch_configs/<name>`.
pub fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../launch_configs")
        .join(name)
}

/// An empty output folder of its own for test `name` of `suite`, under the system temp dir.
pub fn out_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_{suite}_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `zulu fly <config> --out <out> --set <each of sets>`, run to its end.
pub fn fly<S: AsRef<OsStr>>(config: &Path, out: &Path, sets: &[S]) -> Output {
    let mut cmd = Command::new(zulu());
    cmd.arg("fly").arg(config).arg("--out").arg(out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    cmd.output().expect("run zulu")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The run's `summary.json`.
pub fn summary(out: &Path) -> serde_json::Value {
    let p = out.join("summary.json");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// The exit code `zulu fly` documents for each outcome (`zulu --help`, harness/README.md
/// "Outcomes"), written out here rather than taken from the harness: a changed code fails.
pub fn outcome_code(outcome: &str) -> i32 {
    match outcome {
        "orbit" => 0,
        "aborted" => 1,
        "suborbital" => 3,
        "burnout_before_target" => 4,
        "loss_of_control" => 5,
        "ground_impact" => 6,
        other => panic!("no outcome `{other}`"),
    }
}

/// Asserts that the run `o` into `out` ended with `outcome`: its exit code, summary.json's
/// `outcome` and `exit_code`, and `completed` (true only for `orbit`). Its stderr on failure.
pub fn assert_outcome(o: &Output, out: &Path, outcome: &str) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(outcome_code(outcome)),
        "exit code for {outcome}: {err}"
    );
    let s = summary(out);
    assert_eq!(s["outcome"], outcome, "{err}");
    assert_eq!(s["exit_code"], outcome_code(outcome), "{err}");
    assert_eq!(s["completed"], outcome == "orbit", "{err}");
}

/// A flight `run.duration_s` ends before the FSW commands cutoff: `burnout_before_target`
/// (exit 4), the outcome of every short test flight.
pub fn assert_short_flight(o: &Output, out: &Path) {
    assert_outcome(o, out, "burnout_before_target");
}
