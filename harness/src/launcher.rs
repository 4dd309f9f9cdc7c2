//! `zulu fly`: checks the config, starts `plant` and `fsw`, supervises them, and turns their
//! records into the run's outputs.

use std::io::{BufRead, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, ExitStatus, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::config::{ConfigError, FswSection, LaunchConfig, Mode, Section, Transport};
use crate::error::{BinaryError, OutputError, PlotError};
use crate::flight::merge::{merge_flight, merge_flight_tables, summary_json};
use crate::flight::merge::{MergeError, PairingProblem};
use crate::flight::outcome::{classify, Outcome, OutcomeFacts};
use crate::flight::timing::{timing_samples, BrokenBudget, TimingReport};
use crate::record_csv::ConversionFailed;
use crate::table::TableError;
use zulu_bus::iox2::PrefixError;
use zulu_runtime::stats::StatsError;
use zulu_runtime::stats::{read_stats, FswStats, PlantStats, FSW_STATS_FILE, PLANT_STATS_FILE};
use zulu_runtime::{install_stop_handler, monotonic_ns, stop_requested};

/// The FSW's own resolved config in the run directory (`fsw --config`).
pub const FSW_CONFIG_FILE: &str = "fsw_config.toml";
/// The plant's own resolved config in the run directory (`plant --config`).
pub const PLANT_CONFIG_FILE: &str = "plant_config.toml";
use zulu_bus::iox2::RunPrefix;
use zulu_bus::run_lock::{LockError, RunLock};

/// The lock file `zulu fly` holds in its output directory for the whole run (with its
/// children): a second run into the same directory is refused at once.
pub const OUT_LOCK_FILE: &str = ".zulu_run.lock";

/// Copies a child's stderr to the launcher's, line by line (each in one write: the two
/// children's lines never interleave), and keeps the child's error lines (`<name>: error:
/// ...`, what its `main` prints on a failure): the true cause of its exit, for the report.
/// Reading on (the pipe closes when the child is gone) also keeps a chatty child from
/// blocking on a full pipe.
fn forward_stderr(
    name: &'static str,
    pipe: ChildStderr,
) -> std::io::Result<JoinHandle<Vec<String>>> {
    std::thread::Builder::new()
        .name(format!("{name}-stderr"))
        .spawn(move || {
            let tag = format!("{name}: error: ");
            let mut reader = std::io::BufReader::new(pipe);
            let mut line = Vec::new();
            let mut errors = Vec::new();
            loop {
                line.clear();
                match reader.read_until(b'\n', &mut line) {
                    Ok(0) | Err(_) => break,
                    Ok(_) => {}
                }
                let _ = std::io::stderr().lock().write_all(&line);
                let text = String::from_utf8_lossy(&line);
                if let Some(e) = text.trim_end().strip_prefix(tag.as_str()) {
                    errors.push(e.to_string());
                }
            }
            errors
        })
}

/// The error lines a forwarder kept, once its child has exited. Bounded: a pipe some other
/// process still holds open never ends the read; the lines are then left out.
fn child_errors(forwarder: Option<JoinHandle<Vec<String>>>) -> Vec<String> {
    let Some(h) = forwarder else {
        return Vec::new();
    };
    let t0 = Instant::now();
    while !h.is_finished() && t0.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(5));
    }
    if h.is_finished() {
        h.join().unwrap_or_default()
    } else {
        Vec::new()
    }
}

/// Why a child ended, with its own words when it gave any.
fn describe_with(name: &str, s: ExitStatus, errors: &[String]) -> String {
    match errors.first() {
        Some(e) => format!("{}: {e}", describe(name, s)),
        None => describe(name, s),
    }
}

/// How `zulu fly` ended, when not with a flight to its end. [`FlyError::exit_code`]: 2 for a
/// refusal (the config, a lock another run holds, a bad `run.prefix`), 1 for the rest.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// The config was refused (exit 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// `run.prefix` is no iceoryx2 prefix (exit 2).
    #[error(transparent)]
    Prefix(#[from] PrefixError),
    /// A lock of the output directory or the run prefix: held by another run (exit 2), or
    /// not to be taken (exit 1).
    #[error(transparent)]
    Lock(#[from] LockError),
    /// `--out` names something that is not a directory (exit 2).
    #[error("--out {}: not a directory (the run's outputs go into a directory)", path.display())]
    OutNotDirectory { path: PathBuf },
    /// `ROS_DOMAIN_ID` is no domain id, and the run joins ROS 2 (exit 2).
    #[error("{0}")]
    DomainId(#[source] zulu_bus::BusError),
    #[error("cannot create the output directory {}: {source}", path.display())]
    CreateOut {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A process's resolved config did not serialize.
    #[error("{name}: {source}")]
    ProcessConfig {
        name: &'static str,
        #[source]
        source: toml::ser::Error,
    },
    #[error(transparent)]
    Binary(#[from] BinaryError),
    #[error("cannot start {}: {source}", bin.display())]
    Spawn {
        bin: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write pids.json: {0}")]
    Pids(#[source] std::io::Error),
    /// Waiting on child `child` failed.
    #[error("{child}: {source}")]
    Wait {
        child: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// The flight ran and failed: every cause found.
    #[error(transparent)]
    Failed(Box<FlightFailure>),
}

impl FlyError {
    /// Whether `zulu` refused the run before it started (exit 2), rather than a run that
    /// could not start or failed (exit 1).
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            FlyError::Config(_)
                | FlyError::Prefix(_)
                | FlyError::Lock(LockError::Busy { .. })
                | FlyError::OutNotDirectory { .. }
                | FlyError::DomainId(_)
        )
    }

    /// `zulu`'s exit code for this ending.
    pub fn exit_code(&self) -> u8 {
        if self.is_refusal() {
            2
        } else {
            1
        }
    }
}

/// One cause of a failed flight, as `summary.json`'s `error` and stderr give it.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    /// A process exited unsuccessfully or was killed; `said`: its first error line.
    #[error("{}", describe_with(name, *status, said.as_slice()))]
    Process {
        name: &'static str,
        status: ExitStatus,
        said: Vec<String>,
    },
    #[error("interrupted by {}", zulu_runtime::signal_name(*signal))]
    Interrupted { signal: libc::c_int },
    /// A process stopped cleanly on a stop signal zulu did not send (someone else's kill):
    /// the flight was cut short from outside, whatever the process gave as its ending.
    #[error("{name} was stopped by {} from outside zulu", zulu_runtime::signal_name(*signal))]
    StoppedFromOutside {
        name: &'static str,
        signal: libc::c_int,
    },
    #[error("{process}: {source}")]
    Stats {
        process: &'static str,
        #[source]
        source: StatsError,
    },
    #[error(transparent)]
    Conversion(#[from] ConversionFailed),
    #[error("no flight record: {0}")]
    NoFlightRecord(#[source] MergeError),
    #[error(transparent)]
    Pairing(#[from] PairingProblem),
    #[error("timing histograms: {0}")]
    TimingHistograms(#[source] PlotError),
    /// A `[timing]` budget the run broke, with the figures (`TimingReport::broken_budgets`).
    #[error("timing budget broken: {0}")]
    TimingBudget(#[source] BrokenBudget),
    #[error("no timing record: {0}")]
    NoTimingRecord(#[source] TableError),
    #[error("run outputs: {0}")]
    Outputs(#[source] OutputError),
    /// summary.json could not be written (it is written whole or not at all: never a
    /// truncated file), or not rewritten with the outcome `aborted` after a later output
    /// failed.
    #[error("cannot write summary.json: {0}")]
    Summary(#[source] std::io::Error),
}

/// Where a failed flight got to (from its records and the processes' stats).
#[derive(Debug, Clone)]
pub struct Reached {
    /// The time the flight reached (s).
    pub t_s: f64,
    /// When the records end earlier than `t_s` (by over half a frame): their last time (s).
    pub records_end_t_s: Option<f64>,
    /// `t_s` is only the records' end: neither process wrote its stats (both killed), so the
    /// flight may have gone up to a flush period (a second of wall clock) further.
    pub at_least: bool,
    pub alt_ft: f64,
    pub phase: String,
}

/// A flight that failed: every [`Problem`], how it ended, where the outputs are.
#[derive(Debug)]
pub struct FlightFailure {
    pub problems: Vec<Problem>,
    /// [`end_reason`].
    pub ending: String,
    /// `None`: there is no flight record to say where the flight got to.
    pub reached: Option<Reached>,
    /// [`losses_text`] of the summary, when any counter is not zero.
    pub losses: Option<String>,
    pub out: PathBuf,
}

impl std::fmt::Display for FlightFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (ending, problems) = (&self.ending, crate::error::join(&self.problems));
        match &self.reached {
            None => write!(f, "zulu: flight failed ({ending}): {problems}")?,
            Some(r) => {
                let records_end = r
                    .records_end_t_s
                    .map_or(String::new(), |t| format!("records end at t = {t:.2} s, "));
                let at = if r.at_least { "at or after" } else { "at" };
                write!(
                    f,
                    "zulu: flight failed {at} t = {:.2} s ({records_end}alt {:.0} ft, phase {}; ended: {ending}): {problems}",
                    r.t_s, r.alt_ft, r.phase
                )?;
                if let Some(l) = &self.losses {
                    write!(f, " [{l}]")?;
                }
            }
        }
        // The outcome named, as every run's final line does (summary.json `outcome`).
        write!(f, "; outcome aborted. Outputs in {}", self.out.display())
    }
}

impl std::error::Error for FlightFailure {}

/// What a `zulu fly` that flew to a mission outcome produced (any but `aborted`: that one is
/// a [`FlyError::Failed`]).
#[derive(Debug, Clone)]
pub struct FlyReport {
    pub out: PathBuf,
    pub wall_time_s: f64,
    /// The exit code is `outcome.exit_code()`.
    pub outcome: Outcome,
    /// What the outcome was decided from.
    pub outcome_facts: OutcomeFacts,
    pub summary: serde_json::Value,
}

impl FlyReport {
    /// Whether the flight reached orbit (summary.json's `completed`).
    pub fn completed(&self) -> bool {
        self.outcome == Outcome::Orbit
    }
}

/// Sets summary.json's `outcome`, `exit_code` and `completed` (`completed` is kept for
/// readers of older summaries: true exactly when the outcome is `orbit`).
pub fn set_outcome(summary: &mut serde_json::Value, outcome: Outcome) {
    summary["outcome"] = serde_json::json!(outcome);
    summary["exit_code"] = serde_json::json!(outcome.exit_code());
    summary["completed"] = serde_json::json!(outcome == Outcome::Orbit);
}

/// `summary.json` `faults`: each scripted fault with its window and whether the flight
/// reached it (`applied`: the flight lasted past its start; `active_until_s`: where it stopped
/// acting, the flight's end at the latest), and what the FSW detected: the sensor frames it
/// rejected (by cause in `rejections`), its safe-mode cycles and entries.
pub fn faults_json(
    injected: &[crate::config::InjectedFault],
    facts: &crate::flight::merge::FlightFacts,
    peer_loss_entries: u64,
) -> serde_json::Value {
    let end = facts.final_t_s;
    let list: Vec<serde_json::Value> = injected
        .iter()
        .map(|f| {
            let applied = f.start_s <= end;
            serde_json::json!({
                "kind": f.kind,
                "target": f.target,
                "start_s": f.start_s,
                "end_s": f.end_s,
                "applied": applied,
                "active_until_s": applied.then(|| f.end_s.map_or(end, |e| e.min(end))),
            })
        })
        .collect();
    serde_json::json!({
        "injected": list,
        "fsw_detected": {
            "rejected_frames": facts.fsw_rejected_frames,
            "safe_mode_cycles": facts.safe_mode_cycles,
            "safe_mode_entries": facts.safe_mode_entries,
            "peer_loss_safe_mode_entries": peer_loss_entries,
        },
    })
}

/// Where the `plant` and `fsw` executables are: next to the running `zulu`.
pub fn sibling_binary(name: &str) -> Result<PathBuf, BinaryError> {
    let exe = std::env::current_exe().map_err(BinaryError::CurrentExe)?;
    let dir = exe.parent().ok_or(BinaryError::NoParent)?;
    let path = dir.join(name);
    if path.is_file() {
        Ok(path)
    } else {
        Err(BinaryError::NotBuilt {
            name: name.to_string(),
            path,
        })
    }
}

/// The commit this `zulu` was built from: [`crate::GIT_COMMIT`] (summary.json's `git_commit`).
pub fn git_commit() -> String {
    crate::GIT_COMMIT.to_string()
}

/// How a child ended, in words: its exit status, or the signal that killed it, named.
pub fn describe(name: &str, s: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (s.code(), s.signal()) {
        (Some(c), _) => format!("{name} exited with status {c}"),
        (None, Some(sig)) => format!(
            "{name} was killed by {} (signal {sig})",
            zulu_runtime::signal_name(sig)
        ),
        _ => format!("{name} ended ({s})"),
    }
}

/// Why the flight ended, the first cause that applies: the launcher interrupted (which
/// signal), a process that failed or was killed (its status or signal), else what the plant
/// says ended it (duration reached, cutoff commanded, below ground, ...) and the FSW's own
/// reason when it is not the plant's end; `unknown` only without any stats.
pub fn end_reason(
    interrupted_by: Option<libc::c_int>,
    plant: (ExitStatus, Option<&PlantStats>),
    fsw: (ExitStatus, Option<&FswStats>),
) -> String {
    if let Some(sig) = interrupted_by {
        return format!("zulu interrupted by {}", zulu_runtime::signal_name(sig));
    }
    let mut why = Vec::new();
    if !plant.0.success() {
        why.push(describe("plant", plant.0));
    }
    if !fsw.0.success() {
        why.push(describe("fsw", fsw.0));
    }
    if let Some(p) = plant.1 {
        why.push(format!("plant: {}", p.end_reason));
    }
    if let Some(f) = fsw.1 {
        if f.safe_mode_entries > 0 {
            why.push(format!(
                "fsw: plant lost ({} peer-loss safe-mode entries)",
                f.safe_mode_entries
            ));
        }
        if f.end_reason != FSW_PLANT_FINISHED {
            why.push(format!("fsw: {}", f.end_reason));
        }
    }
    if why.is_empty() {
        "unknown (no process stats)".into()
    } else {
        why.join("; ")
    }
}

/// The FSW's end reason when the plant ended the flight (fsw/app/src/run.rs).
const FSW_PLANT_FINISHED: &str = "plant finished the flight";

/// A warning when either process dropped samples of a foreign publisher (one other than its
/// pinned peer: "Peers" in the zulu_bus docs), with the count per process and topic. Not a
/// failure: such samples were never obeyed, so the flight is the flight; someone else did
/// publish on the run's bus.
pub fn foreign_note(plant: Option<&PlantStats>, fsw: Option<&FswStats>) -> Option<String> {
    let mut counts = Vec::new();
    if let Some(f) = fsw {
        counts.push(("fsw sensor_frame", f.foreign_samples.sensor_frame));
        counts.push(("fsw plant_health", f.foreign_samples.plant_health));
    }
    if let Some(p) = plant {
        counts.push(("plant actuator_command", p.foreign_samples.actuator_command));
        counts.push(("plant fsw_health", p.foreign_samples.fsw_health));
    }
    let parts: Vec<String> = counts
        .into_iter()
        .filter(|(_, n)| *n > 0)
        .map(|(what, n)| format!("{what} {n}"))
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "zulu: warning: samples from publishers other than the pinned peers were dropped, never obeyed ({}): something else published on the run's bus (docs/security.md)",
            parts.join(", ")
        )
    })
}

/// Every counter of the stats files and records that is a loss (a sample, record or
/// command that did not get where it was going) or a rejection (a message refused by a
/// check), by `process.counter`: all of them, zero or not, so a reader never has to guess
/// whether one was looked at.
pub fn loss_counters(
    plant: Option<&PlantStats>,
    fsw: Option<&FswStats>,
    facts: &crate::flight::merge::FlightFacts,
) -> (serde_json::Value, serde_json::Value) {
    use serde_json::{json, Map, Value};
    let mut losses = Map::new();
    let mut rejections = Map::new();
    if let Some(p) = plant {
        for (k, v) in [
            ("held_frames", p.held_frames),
            ("late_commands", p.late_commands),
            ("deadline_misses", p.deadline_misses),
            ("truth_records_dropped", p.truth_records_dropped),
            ("sensor_records_dropped", p.sensor_records_dropped),
            ("health_records_dropped", p.health_records_dropped),
            ("monitor_dropped", p.monitor_dropped),
            ("side_outlet_refused", p.side.outlet_refused),
            ("side_inbound_dropped", p.side.inbound_dropped),
            ("side_inbound_errors", p.side.inbound_errors),
        ] {
            losses.insert(format!("plant.{k}"), json!(v));
        }
        let r = &p.rejected;
        for (k, v) in [
            ("non_finite", r.non_finite),
            ("out_of_range", r.out_of_range),
            ("duplicate", r.duplicate),
            ("out_of_order", r.out_of_order),
            ("stale", r.stale),
        ] {
            rejections.insert(format!("plant.commands_{k}"), json!(v));
        }
        rejections.insert("plant.step_refusals".into(), json!(p.step_refusals));
        // Samples of a publisher other than the pinned FSW: dropped, never obeyed.
        let f = &p.foreign_samples;
        rejections.insert(
            "plant.foreign_actuator_command".into(),
            json!(f.actuator_command),
        );
        rejections.insert("plant.foreign_fsw_health".into(), json!(f.fsw_health));
    }
    if let Some(f) = fsw {
        for (k, v) in [
            ("frames_skipped", f.frames_skipped),
            ("missed_releases", f.missed_releases),
            ("deadline_misses", f.deadline_misses),
            ("publish_failures", f.publish_failures),
            ("records_dropped", f.records_dropped),
            ("health_records_dropped", f.health_records_dropped),
            ("ground_records_dropped", f.ground_records_dropped),
            ("monitor_dropped", f.monitor_dropped),
            ("side_outlet_refused", f.side.outlet_refused),
            ("side_inbound_dropped", f.side.inbound_dropped),
            ("side_inbound_errors", f.side.inbound_errors),
        ] {
            losses.insert(format!("fsw.{k}"), json!(v));
        }
        // Samples of a publisher other than the pinned plant, and real-time frames numbered
        // beyond what the clock says the plant has sent: dropped before any use.
        for (k, v) in [
            ("foreign_sensor_frame", f.foreign_samples.sensor_frame),
            ("foreign_plant_health", f.foreign_samples.plant_health),
            ("frames_ahead_of_clock", f.frames_ahead_of_clock),
        ] {
            rejections.insert(format!("fsw.{k}"), json!(v));
        }
    }
    for (k, v) in &facts.fsw_rejections {
        rejections.insert(format!("fsw.{k}"), json!(v));
    }
    rejections.insert(
        "fsw.foreign_frames_answered".into(),
        json!(facts.mismatches.foreign_frames_answered),
    );
    (Value::Object(losses), Value::Object(rejections))
}

/// The non-zero counters of a summary's `losses` and `rejections`, for the final line
/// (`None` when all are zero).
pub fn losses_text(summary: &serde_json::Value) -> Option<String> {
    let mut parts = Vec::new();
    for key in ["losses", "rejections"] {
        let Some(m) = summary[key].as_object() else {
            continue;
        };
        let nonzero: Vec<String> = m
            .iter()
            .filter_map(|(k, v)| v.as_u64().filter(|&n| n > 0).map(|n| format!("{k} {n}")))
            .collect();
        if !nonzero.is_empty() {
            parts.push(format!("{key}: {}", nonzero.join(", ")));
        }
    }
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// Writes `summary.json` in `out` whole or not at all: into a temporary file renamed over it,
/// so a full disk leaves no empty or truncated summary (the temporary is removed).
fn write_summary(out: &Path, summary: &serde_json::Value) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let tmp = out.join(".summary.json.tmp");
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(text.as_bytes())?;
        f.sync_all()
    });
    match written.and_then(|()| std::fs::rename(&tmp, out.join("summary.json"))) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn signal(child: &Child, sig: libc::c_int) {
    // SAFETY: plain kill(2) on our own child's pid.
    unsafe { libc::kill(child.id() as libc::pid_t, sig) };
}

/// Flies `config` with `sets` overrides; outputs go to `out` (default `runs/<config stem>`).
/// Which of the derived outputs `zulu fly` writes (`--outputs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Outputs {
    /// Everything: flight.csv, summary.json, the CSV records, flight.mcap, plots, envelope.
    #[default]
    Full,
    /// No flight.mcap and no plots (a campaign's flights: the records stay, the envelope is
    /// evaluated). The flight is the same bit for bit.
    Lean,
}

/// Flies `config` with every output ([`fly_with`], [`Outputs::Full`]).
pub fn fly<F: FswSection, P: Section>(
    config: &Path,
    out: Option<&Path>,
    sets: &[String],
) -> Result<FlyReport, FlyError> {
    fly_with::<F, P>(config, out, sets, Outputs::Full)
}

/// Flies `config` (with the `--set` overrides `sets`) into `out`, writing `outputs`.
pub fn fly_with<F: FswSection, P: Section>(
    config: &Path,
    out: Option<&Path>,
    sets: &[String],
    outputs: Outputs,
) -> Result<FlyReport, FlyError> {
    let cfg = LaunchConfig::<F, P>::load(config, sets)?;
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or("run".into());
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("runs").join(stem));
    if out.exists() && !out.is_dir() {
        return Err(FlyError::OutNotDirectory { path: out });
    }
    // The DDS domain, when anything of the run joins ROS 2: a bad `ROS_DOMAIN_ID` refused
    // here, before the processes start (they would each fail on it).
    let joins_ros2 =
        cfg.run.transport == Transport::Ros2 || cfg.ros2.monitor || cfg.ros2.ground_commands;
    if joins_ros2 && cfg.ros2.domain_id < 0 {
        zulu_bus::ros2::Ros2Config::new("zulu")
            .resolve_domain_id()
            .map_err(FlyError::DomainId)?;
    }
    std::fs::create_dir_all(&out).map_err(|source| FlyError::CreateOut {
        path: out.clone(),
        source,
    })?;
    // Before anything in `out` is touched: a run flying into it now keeps its files.
    let _out_lock = RunLock::acquire(
        &out.join(OUT_LOCK_FILE),
        &format!("output directory {}", out.display()),
    )?;
    for stale in [
        "flight.csv",
        "summary.json",
        "timing.json",
        "flight.mcap",
        PLANT_STATS_FILE,
        FSW_STATS_FILE,
        FSW_CONFIG_FILE,
        PLANT_CONFIG_FILE,
    ] {
        let _ = std::fs::remove_file(out.join(stale));
    }
    // Every record of an earlier run in `out`, binary and CSV (a ground-command record left
    // by a run with ground commands would otherwise outlive a run without them).
    crate::record_csv::remove_run_records(&out);
    let resolved = out.join("config.toml");
    std::fs::write(&resolved, cfg.to_toml()).map_err(|source| FlyError::Write {
        path: resolved.clone(),
        source,
    })?;
    // Each process gets its own resolved file: the process tables and its library's table.
    let write_process_config = |name: &'static str, text: Result<String, toml::ser::Error>| {
        let path = out.join(name);
        let text = text.map_err(|source| FlyError::ProcessConfig { name, source })?;
        std::fs::write(&path, text).map_err(|source| FlyError::Write {
            path: path.clone(),
            source,
        })?;
        Ok::<PathBuf, FlyError>(path)
    };
    let fsw_config = write_process_config(FSW_CONFIG_FILE, cfg.fsw_process().to_toml())?;
    let plant_config = write_process_config(PLANT_CONFIG_FILE, cfg.plant_process().to_toml())?;
    let (plant_bin, fsw_bin) = (sibling_binary("plant")?, sibling_binary("fsw")?);
    let prefix = if cfg.run.prefix.is_empty() {
        RunPrefix::unique()
    } else {
        RunPrefix::new(&cfg.run.prefix)?
    };
    // The shared memory of runs that died without removing it (a SIGKILLed launcher), then
    // this run's own prefix lock: a fixed `run.prefix` another live run uses is refused.
    let cleaned = RunPrefix::remove_stale_runs();
    if !cleaned.is_empty() {
        eprintln!(
            "zulu: removed the iceoryx2 files of {} dead run(s): {}",
            cleaned.len(),
            cleaned.join(", ")
        );
    }
    let prefix_lock = prefix.lock()?;
    // The children hold both locks too (inherited descriptors), so a lock outlives a
    // SIGKILLed launcher until its children are gone as well.
    let inherited = [_out_lock.raw_fd(), prefix_lock.raw_fd()];
    for note in crate::config::pacing_notes(&cfg.run, &cfg.ros2) {
        eprintln!("{note}");
    }
    install_stop_handler();
    // Real time: frame 0 after the processes' start-up, and after the ROS 2 monitoring wait.
    let epoch_ns =
        monotonic_ns() + 500_000_000 + zulu_runtime::monitor_start_delay_ns(&cfg.run, &cfg.ros2);
    let spawn = |bin: &Path, config: &Path| {
        let mut cmd = Command::new(bin);
        // SAFETY: between fork and exec only fcntl(2), async-signal-safe, on descriptors
        // this process owns (the two locks, open for the whole run).
        unsafe {
            cmd.pre_exec(move || {
                for fd in inherited {
                    let flags = libc::fcntl(fd, libc::F_GETFD);
                    if flags < 0 || libc::fcntl(fd, libc::F_SETFD, flags & !libc::FD_CLOEXEC) < 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                }
                Ok(())
            })
        };
        // `--key=value`, one argument each: a value that starts with `-` (a prefix `-x`, an
        // output directory `-o`) is never read as an option.
        let opt = |key: &str, value: &std::ffi::OsStr| {
            let mut arg = std::ffi::OsString::from(format!("--{key}="));
            arg.push(value);
            arg
        };
        cmd.arg(opt("config", config.as_os_str()))
            .arg(opt("out", out.as_os_str()))
            .arg(opt("prefix", prefix.as_str().as_ref()))
            .arg(format!("--epoch-ns={epoch_ns}"))
            .stdin(Stdio::null())
            // The children die with the launcher (`zulu_runtime::start_process`).
            .env(
                zulu_runtime::LAUNCHER_PID_ENV,
                std::process::id().to_string(),
            )
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|source| FlyError::Spawn {
                bin: bin.to_path_buf(),
                source,
            })
    };
    let t0 = Instant::now();
    let mut fsw = spawn(&fsw_bin, &fsw_config)?;
    let fsw_stderr = fsw
        .stderr
        .take()
        .and_then(|p| forward_stderr("fsw", p).ok());
    let mut plant = match spawn(&plant_bin, &plant_config) {
        Ok(p) => p,
        Err(e) => {
            signal(&fsw, libc::SIGTERM);
            let _ = fsw.wait();
            return Err(e);
        }
    };
    let plant_stderr = plant
        .stderr
        .take()
        .and_then(|p| forward_stderr("plant", p).ok());
    std::fs::write(
        out.join("pids.json"),
        format!("{{\"plant\": {}, \"fsw\": {}}}\n", plant.id(), fsw.id()),
    )
    .map_err(FlyError::Pids)?;

    // Supervise: a failed process gives its peer time to detect and report the loss, then
    // the peer is stopped too; Ctrl-C stops both.
    let grace = Duration::from_secs_f64(
        cfg.run.peer_timeout_frames as f64
            * match cfg.run.mode {
                Mode::Lockstep => cfg.run.lockstep_frame_timeout_ms * 1e-3,
                Mode::Realtime => cfg.frame_dt_s(),
            }
            + 1.0,
    );
    let (mut plant_st, mut fsw_st) = (None::<ExitStatus>, None::<ExitStatus>);
    let mut first_end: Option<Instant> = None;
    let mut terminated = false;
    let mut interrupted = false;
    let mut killed = false;
    // Which child zulu itself stopped: a child stopped by a signal from anyone else fails
    // the run (`Problem::StoppedFromOutside`), whatever it reports as its ending.
    let (mut stopped_plant, mut stopped_fsw) = (false, false);
    let exits = crate::exit_watch::ExitWatch::new(&[&plant, &fsw]);
    while plant_st.is_none() || fsw_st.is_none() {
        // Woken by an exit (or Ctrl-C); the grace timers below need no finer resolution.
        exits.wait(
            &[plant_st.is_none(), fsw_st.is_none()],
            Duration::from_millis(50),
        );
        if plant_st.is_none() {
            plant_st = plant.try_wait().map_err(|source| FlyError::Wait {
                child: "plant",
                source,
            })?;
        }
        if fsw_st.is_none() {
            fsw_st = fsw.try_wait().map_err(|source| FlyError::Wait {
                child: "fsw",
                source,
            })?;
        }
        if stop_requested() && !terminated {
            interrupted = true;
            terminated = true;
            eprintln!(
                "zulu: {} received, stopping plant and fsw",
                zulu_runtime::stop_signal().map_or("stop signal".into(), zulu_runtime::signal_name)
            );
            [&plant, &fsw].iter().for_each(|c| signal(c, libc::SIGTERM));
            (stopped_plant, stopped_fsw) = (true, true);
        }
        if (plant_st.is_some() || fsw_st.is_some()) && first_end.is_none() {
            first_end = Some(Instant::now());
        }
        if let Some(t) = first_end {
            let failed =
                plant_st.is_some_and(|s| !s.success()) || fsw_st.is_some_and(|s| !s.success());
            let wait = if failed {
                grace
            } else {
                Duration::from_secs(3)
            };
            if t.elapsed() > wait && !terminated {
                terminated = true;
                if plant_st.is_none() {
                    signal(&plant, libc::SIGTERM);
                    stopped_plant = true;
                }
                if fsw_st.is_none() {
                    signal(&fsw, libc::SIGTERM);
                    stopped_fsw = true;
                }
            }
            if t.elapsed() > wait + Duration::from_secs(3) && !killed {
                killed = true;
                let _ = plant.kill();
                let _ = fsw.kill();
            }
        }
    }
    let wall_time_s = t0.elapsed().as_secs_f64();
    prefix.remove_files();
    drop(prefix_lock);
    let (plant_st, fsw_st) = (plant_st.unwrap(), fsw_st.unwrap());
    let (plant_errors, fsw_errors) = (child_errors(plant_stderr), child_errors(fsw_stderr));
    let mut problems = Vec::new();
    if !plant_st.success() {
        problems.push(Problem::Process {
            name: "plant",
            status: plant_st,
            said: plant_errors,
        });
    }
    if !fsw_st.success() {
        problems.push(Problem::Process {
            name: "fsw",
            status: fsw_st,
            said: fsw_errors,
        });
    }
    // The signal that stopped zulu, named (SIGINT is Ctrl-C; SIGTERM, SIGHUP are not).
    let interrupted_by = interrupted.then(|| zulu_runtime::stop_signal().unwrap_or(libc::SIGINT));
    if let Some(sig) = interrupted_by {
        problems.push(Problem::Interrupted { signal: sig });
    }

    // Typed: a missing or malformed stats file fails the run, named (never a silent zero).
    let plant_stats = read_stats::<PlantStats>(&out, PLANT_STATS_FILE)
        .map_err(|source| {
            problems.push(Problem::Stats {
                process: "plant",
                source,
            })
        })
        .ok();
    let fsw_stats = read_stats::<FswStats>(&out, FSW_STATS_FILE)
        .map_err(|source| {
            problems.push(Problem::Stats {
                process: "fsw",
                source,
            })
        })
        .ok();
    let outside = [
        (
            "plant",
            plant_stats.as_ref().and_then(|s| s.stop_signal),
            stopped_plant,
        ),
        (
            "fsw",
            fsw_stats.as_ref().and_then(|s| s.stop_signal),
            stopped_fsw,
        ),
    ];
    for (name, sig, by_zulu) in outside {
        if let (Some(signal), false) = (sig, by_zulu) {
            problems.push(Problem::StoppedFromOutside { name, signal });
        }
    }
    if let Some(note) = foreign_note(plant_stats.as_ref(), fsw_stats.as_ref()) {
        eprintln!("{note}");
    }
    let ending = end_reason(
        interrupted_by,
        (plant_st, plant_stats.as_ref()),
        (fsw_st, fsw_stats.as_ref()),
    );
    let stats_json = |s: Option<serde_json::Value>| s.unwrap_or(serde_json::Value::Null);
    let plant_json = stats_json(
        plant_stats
            .as_ref()
            .and_then(|s| serde_json::to_value(s).ok()),
    );
    let fsw_json = stats_json(
        fsw_stats
            .as_ref()
            .and_then(|s| serde_json::to_value(s).ok()),
    );
    // flight.mcap needs only the binary record files (their messages are the ROS 2 bytes):
    // written on its own thread from here on, beside the CSV conversion, the merge, the
    // summary and the plots.
    let mcap = (outputs == Outputs::Full).then(|| crate::output::McapJob::start(&out));
    // The processes recorded binary CDR messages: their CSV record files are made here, one
    // thread per file, before anything reads them.
    let tables = match crate::record_csv::convert_run_records(&out) {
        Ok(done) => {
            for c in done.iter().filter(|c| c.dropped_partial) {
                eprintln!(
                    "zulu: {}: dropped a partial last message (its process stopped mid-write)",
                    c.file.display()
                );
            }
            Some(crate::record_csv::RunTables::from(done))
        }
        Err(e) => {
            problems.push(Problem::Conversion(e));
            None
        }
    };
    let converted = tables.is_some();
    // From the tables the conversion kept; after a failed conversion, from whatever CSV
    // files it did write (the merge then names what is missing).
    let fsw_table = tables.as_ref().and_then(|t| t.fsw.as_ref());
    let merged = match (tables.as_ref().and_then(|t| t.truth.as_ref()), fsw_table) {
        (Some(truth), Some(fsw)) => merge_flight_tables(&out, truth, fsw),
        _ => merge_flight(&out),
    };
    let facts = match merged {
        Ok(f) => f,
        Err(e) => {
            problems.push(Problem::NoFlightRecord(e));
            let summary = serde_json::json!({
                "outcome": Outcome::Aborted,
                "exit_code": Outcome::Aborted.exit_code(),
                "completed": false,
                "end_reason": ending,
                "error": crate::error::join(&problems),
                "run": {"plant": plant_json, "fsw": fsw_json, "wall_time_s": wall_time_s, "prefix": prefix.as_str()},
                "config": serde_json::to_value(&cfg).unwrap_or(serde_json::Value::Null),
                "git_commit": git_commit(),
            });
            if let Err(e) = write_summary(&out, &summary) {
                problems.push(Problem::Summary(e));
            }
            return Err(FlyError::Failed(Box::new(FlightFailure {
                problems,
                ending,
                reached: None,
                losses: None,
                out,
            })));
        }
    };
    // Records that do not pair up by seq fail the run, named (the merge never truncates).
    problems.extend(
        facts
            .mismatches
            .problems(cfg.run.mode == Mode::Lockstep)
            .into_iter()
            .map(Problem::Pairing),
    );
    // A vehicle below ground and an FSW in safe mode are mission outcomes (`classify`), not
    // failures of the run. A safe mode the ground commanded (and held) is an order carried
    // out: those cycles are not counted. Without the FSW's stats the run has failed already
    // (above); the cycles still count.
    let safe_entries = fsw_stats.as_ref().map_or(0, |s| s.safe_mode_entries);
    let unordered_safe_cycles = facts.safe_mode_cycles - facts.ground_safe_mode_cycles;
    let mut extra = serde_json::json!({
        "transport": cfg.run.transport,
        "mode": cfg.run.mode,
        "wall_time_s": wall_time_s,
        "real_time_factor": facts.final_t_s / wall_time_s,
        "plant_rejected_commands": plant_stats.as_ref().map(|s| s.rejected_total),
        "plant": plant_json,
        "fsw": fsw_json,
        "prefix": prefix.as_str(),
    });
    if cfg.run.mode == Mode::Realtime {
        match timing_samples(&out) {
            Ok(samples) => {
                let rep = TimingReport::from_samples(&samples);
                let ctx = serde_json::json!({
                    "sched_policy": fsw_stats.as_ref().map(|s| s.rt.sched_policy.as_str()),
                    "fsw_core": cfg.cores.fsw_core,
                    "plant_core": cfg.cores.plant_core,
                    "rate_hz": cfg.fsw.rate_hz(),
                    "transport": cfg.run.transport,
                    "frames_skipped": fsw_stats.as_ref().map(|s| s.frames_skipped),
                    "missed_releases": fsw_stats.as_ref().map(|s| s.missed_releases),
                    "late_commands": plant_stats.as_ref().map(|s| s.late_commands),
                });
                let tj = rep.to_json(ctx);
                let _ = std::fs::write(
                    out.join("timing.json"),
                    serde_json::to_string_pretty(&tj).unwrap_or_default(),
                );
                extra["timing"] = tj;
                // One histogram PNG per distribution, next to timing.json (docs/timing.md).
                if let Err(e) =
                    crate::timing_plots::write_timing_histograms(&out, &samples, &cfg.timing)
                {
                    problems.push(Problem::TimingHistograms(e));
                }
                for b in rep.broken_budgets(&cfg.timing) {
                    problems.push(Problem::TimingBudget(b));
                }
            }
            Err(e) => problems.push(Problem::NoTimingRecord(e)),
        }
    }
    let mut outcome_facts = OutcomeFacts {
        failed: !problems.is_empty(),
        final_alt_ft: facts.final_alt_ft,
        unordered_safe_mode_cycles: unordered_safe_cycles,
        peer_loss_entries: safe_entries,
        cutoff_perigee_km: facts.insertion.as_ref().map(|i| i.orbit.perigee_km),
        perigee_floor_km: cfg.run.orbit_perigee_floor_km,
    };
    let mut outcome = classify(&outcome_facts);
    let config_json = serde_json::to_value(&cfg).unwrap_or(serde_json::Value::Null);
    let mut summary = summary_json(&facts, outcome, config_json, &git_commit(), extra);
    summary["end_reason"] = serde_json::json!(ending);
    let (losses, rejections) = loss_counters(plant_stats.as_ref(), fsw_stats.as_ref(), &facts);
    summary["losses"] = losses;
    summary["rejections"] = rejections;
    summary["faults"] = faults_json(&cfg.plant.injected_faults(), &facts, safe_entries);
    if let Err(e) = write_summary(&out, &summary) {
        problems.push(Problem::Summary(e));
    }
    // flight.mcap, plots/*.png, envelope.md from the records just merged (harness/src/output).
    match crate::output::finish_run_outputs(&out, mcap, fsw_table) {
        // The CSVs hold every recorded value bit for bit and flight.mcap every bus message:
        // the binary records are redundant now (kept when anything made from them failed).
        Ok(_) if converted => crate::record_csv::remove_binary_records(&out),
        Ok(_) => {}
        Err(e) => problems.push(Problem::Outputs(e)),
    }
    // The outputs made after summary.json can still fail the run: its outcome says so.
    if !problems.is_empty() && outcome != Outcome::Aborted {
        outcome_facts.failed = true;
        outcome = classify(&outcome_facts);
        set_outcome(&mut summary, outcome);
        if let Err(e) = write_summary(&out, &summary) {
            problems.push(Problem::Summary(e));
        }
    }
    if !problems.is_empty() {
        // The time the flight reached: the records' last row, or later where a process says
        // so (the FSW's last frame: a SIGKILLed plant's records end up to a flush period
        // before its last frame; the plant's own end time when it wrote its stats).
        let reached_t_s = [
            plant_stats.as_ref().map(|s| s.end_time_s),
            fsw_stats.as_ref().map(|s| s.last_frame_t_s),
        ]
        .into_iter()
        .flatten()
        .fold(facts.final_t_s, f64::max);
        let records_end_t_s =
            (reached_t_s > facts.final_t_s + 0.5 * cfg.frame_dt_s()).then_some(facts.final_t_s);
        return Err(FlyError::Failed(Box::new(FlightFailure {
            problems,
            ending,
            reached: Some(Reached {
                t_s: reached_t_s,
                records_end_t_s,
                at_least: plant_stats.is_none() && fsw_stats.is_none(),
                alt_ft: facts.final_alt_ft,
                phase: facts.final_phase.clone(),
            }),
            losses: losses_text(&summary),
            out,
        })));
    }
    Ok(FlyReport {
        out,
        wall_time_s,
        outcome,
        outcome_facts,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::foreign_note;
    use zulu_runtime::stats::{ForeignFromFsw, ForeignFromPlant, FswStats, PlantStats};

    #[test]
    fn foreign_samples_are_noted_per_process_and_topic_and_none_is_silence() {
        let (fsw, plant) = (FswStats::default(), PlantStats::default());
        assert_eq!(foreign_note(Some(&plant), Some(&fsw)), None);
        assert_eq!(foreign_note(None, None), None);
        let fsw = FswStats {
            foreign_samples: ForeignFromPlant {
                sensor_frame: 3,
                plant_health: 0,
            },
            ..FswStats::default()
        };
        let plant = PlantStats {
            foreign_samples: ForeignFromFsw {
                actuator_command: 2,
                fsw_health: 1,
            },
            ..PlantStats::default()
        };
        let note = foreign_note(Some(&plant), Some(&fsw)).unwrap();
        assert!(
            note.contains("(fsw sensor_frame 3, plant actuator_command 2, plant fsw_health 1)"),
            "{note}"
        );
    }
}
