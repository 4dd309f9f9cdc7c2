//! Flying a campaign's flights: `zulu fly` children under tokio, as many at once as the plan
//! allows (a semaphore), each under a wall-clock timeout; Ctrl-C (SIGINT) or SIGTERM stops
//! them (each child stops its `plant` and `fsw` and removes their shared memory) and the
//! campaign ends without writing results for the flights it stopped, so the same command
//! later flies exactly those.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::process::Command;
use tokio::sync::{watch, Semaphore};

use super::plan::{flight_dir_name, FlightPlan};
use super::result::{
    envelope_failures, summary_metrics, table_metrics, FlightResult, Input, Limits, TIMEOUT,
};
use crate::error::CampaignError;
use crate::output::flight_table::FlightTable;
use crate::output::golden::decimate;

/// The input file of a flight in its directory (`zulu fly` writes its resolved `config.toml`
/// beside it).
pub const FLIGHT_CONFIG: &str = "flight.toml";
/// A flight's row, written last: a flight with one is done.
pub const RESULT_FILE: &str = "result.json";
/// Period of `history.csv`, the decimated record a lean flight keeps (s of sim time).
pub const HISTORY_PERIOD_S: f64 = 1.0;
/// A stopped child has this long to stop its processes before it is killed.
const STOP_GRACE: Duration = Duration::from_secs(15);

/// How the flights are flown.
#[derive(Debug, Clone)]
pub struct ExecOptions {
    pub zulu_exe: PathBuf,
    pub concurrency: usize,
    pub flight_timeout: Duration,
    /// Keep every flight's full records (flight.csv, record CSVs); otherwise only flights
    /// that failed to run (`aborted`, `timeout`) keep them.
    pub keep_records: bool,
}

/// What the flights came to.
#[derive(Debug, Default)]
pub struct ExecReport {
    /// Flights done before this run (resumed).
    pub skipped: usize,
    pub flown: usize,
    /// A stop signal ended the campaign before every flight was flown.
    pub interrupted: bool,
    pub wall_time_s: f64,
    /// Sum of the flights' wall times (s).
    pub flight_wall_s: f64,
}

/// The command that re-flies flight `index` bit for bit, from the campaign directory.
pub fn refly_command(index: u64) -> String {
    let d = flight_dir_name(index);
    format!("zulu fly flights/{d}/{FLIGHT_CONFIG} --out refly/{d}")
}

/// Whether flight `p` is done already in `dir`: its `result.json` is there and reads back,
/// and its `flight.toml` is the plan's (else an earlier campaign's flight: refused). A flight
/// without a result is flown again, whatever its directory holds.
pub fn done_result(dir: &Path, p: &FlightPlan) -> Result<Option<FlightResult>, CampaignError> {
    let fdir = dir.join("flights").join(flight_dir_name(p.index));
    let Ok(text) = std::fs::read_to_string(fdir.join(RESULT_FILE)) else {
        return Ok(None);
    };
    // A result that does not read back (a torn write) is flown again.
    let Ok(result) = serde_json::from_str::<FlightResult>(&text) else {
        return Ok(None);
    };
    if std::fs::read_to_string(fdir.join(FLIGHT_CONFIG))
        .ok()
        .as_deref()
        != Some(p.config_text.as_str())
    {
        return Err(CampaignError::OtherCampaign {
            dir: fdir,
            what: "flight.toml",
        });
    }
    Ok(Some(result))
}

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CampaignError + '_ {
    move |source| CampaignError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path` through a temporary file and a rename: a reader (or a resumed
/// campaign) sees the whole file or none.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), CampaignError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// The flights one run flies.
pub struct Batch {
    pub todo: Vec<FlightPlan>,
    /// Flights of the run done already (resumed), for the progress line.
    pub done: usize,
    /// Flights of the run, done or to do.
    pub total: usize,
    /// What the saturation figures are measured against.
    pub limits: Limits,
}

/// Flies every flight of `batch` into `dir/flights/`.
pub fn fly_all(dir: &Path, batch: Batch, opts: &ExecOptions) -> Result<ExecReport, CampaignError> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(CampaignError::Runtime)?;
    // One thread: the flights are child processes; the tasks only wait for them. (The
    // children's parent-death signal is tied to this thread.)
    tokio::task::LocalSet::new().block_on(&rt, fly_all_async(dir, batch, opts))
}

/// One finished flight, sent back to the progress loop.
enum Finished {
    Done(Box<FlightResult>),
    /// Stopped by the campaign's stop: no result written.
    Stopped,
    Failed(CampaignError),
}

async fn fly_all_async(
    dir: &Path,
    batch: Batch,
    opts: &ExecOptions,
) -> Result<ExecReport, CampaignError> {
    let Batch {
        todo,
        done,
        total,
        limits,
    } = batch;
    let t0 = Instant::now();
    let (stop_tx, stop_rx) = watch::channel(false);
    let mut sigint = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())
        .map_err(CampaignError::Runtime)?;
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        .map_err(CampaignError::Runtime)?;
    let sem = Arc::new(Semaphore::new(opts.concurrency.max(1)));
    let limits = Arc::new(limits);
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Finished>();
    let n_todo = todo.len();
    for p in todo {
        let (sem, tx, mut stop, limits) =
            (sem.clone(), tx.clone(), stop_rx.clone(), limits.clone());
        let (dir, opts) = (dir.to_path_buf(), opts.clone());
        tokio::task::spawn_local(async move {
            let permit = tokio::select! {
                p = sem.acquire_owned() => p,
                _ = stop.wait_for(|s| *s) => { let _ = tx.send(Finished::Stopped); return; }
            };
            let r = fly_one(&dir, &p, &limits, &opts, stop).await;
            drop(permit);
            let _ = tx.send(match r {
                Ok(Some(r)) => Finished::Done(Box::new(r)),
                Ok(None) => Finished::Stopped,
                Err(e) => Finished::Failed(e),
            });
        });
    }
    drop(tx);
    let mut rep = ExecReport {
        skipped: done,
        ..ExecReport::default()
    };
    let mut progress = Progress::new(total, done);
    let mut first_error = None;
    let mut received = 0;
    while received < n_todo {
        tokio::select! {
            f = rx.recv() => {
                let Some(f) = f else { break };
                received += 1;
                match f {
                    Finished::Done(r) => {
                        rep.flown += 1;
                        rep.flight_wall_s += r.wall_time_s;
                        progress.flight(&r);
                    }
                    Finished::Stopped => {}
                    Finished::Failed(e) => {
                        // The campaign's own files failed (disk full, permissions): stop.
                        if first_error.is_none() {
                            first_error = Some(e);
                            let _ = stop_tx.send(true);
                        }
                    }
                }
            }
            _ = sigint.recv(), if !*stop_tx.borrow() => {
                eprintln!("\nzulu campaign: SIGINT received, stopping the flights in flight");
                rep.interrupted = true;
                let _ = stop_tx.send(true);
            }
            _ = sigterm.recv(), if !*stop_tx.borrow() => {
                eprintln!("\nzulu campaign: SIGTERM received, stopping the flights in flight");
                rep.interrupted = true;
                let _ = stop_tx.send(true);
            }
        }
    }
    progress.finish();
    rep.wall_time_s = t0.elapsed().as_secs_f64();
    match first_error {
        Some(e) => Err(e),
        None => Ok(rep),
    }
}

/// Flies one flight; `None` when the campaign's stop ended it (nothing recorded).
async fn fly_one(
    dir: &Path,
    p: &FlightPlan,
    limits: &Limits,
    opts: &ExecOptions,
    mut stop: watch::Receiver<bool>,
) -> Result<Option<FlightResult>, CampaignError> {
    if *stop.borrow() {
        return Ok(None);
    }
    let fdir = dir.join("flights").join(flight_dir_name(p.index));
    std::fs::create_dir_all(&fdir).map_err(io(&fdir))?;
    let _ = std::fs::remove_file(fdir.join(RESULT_FILE));
    let cfg = fdir.join(FLIGHT_CONFIG);
    write_atomic(&cfg, &p.config_text)?;
    let log_path = fdir.join("zulu.log");
    let log = std::fs::File::create(&log_path).map_err(io(&log_path))?;
    let log2 = log.try_clone().map_err(io(&log_path))?;
    let mut cmd = Command::new(&opts.zulu_exe);
    cmd.arg("fly")
        .arg(&cfg)
        .arg("--out")
        .arg(&fdir)
        .arg("--outputs")
        .arg("lean")
        .stdin(std::process::Stdio::null())
        .stdout(log)
        .stderr(log2)
        // A process group of its own: a Ctrl-C at the terminal reaches the campaign only,
        // which then stops the flights itself (a flight the signal ended on its own would
        // look like a failed flight, not a stopped one).
        .process_group(0)
        .kill_on_drop(true);
    // SAFETY: prctl(2) is async-signal-safe. The child `zulu fly` gets SIGTERM when this
    // thread ends (a killed campaign), and then stops its own processes in turn.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let t0 = Instant::now();
    let mut child = cmd.spawn().map_err(io(&opts.zulu_exe))?;
    let mut timed_out = false;
    let status = tokio::select! {
        s = child.wait() => s.ok(),
        _ = tokio::time::sleep(opts.flight_timeout) => {
            // A child that ended as the timer fired has finished, not timed out.
            match child.try_wait() {
                Ok(Some(s)) => Some(s),
                _ => {
                    timed_out = true;
                    stop_child(&mut child).await
                }
            }
        }
        _ = stop.wait_for(|s| *s) => {
            stop_child(&mut child).await;
            return Ok(None);
        }
    };
    let wall_time_s = t0.elapsed().as_secs_f64();
    // A flight that ended while the campaign stops (its stop signal raced the child's exit)
    // is not a result: it is flown again on resume.
    if *stop.borrow() {
        return Ok(None);
    }
    let exit_code = status.and_then(|s| s.code());
    let summary = std::fs::read_to_string(fdir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let mut metrics = summary.as_ref().map(summary_metrics).unwrap_or_default();
    let outcome = if timed_out {
        TIMEOUT.to_string()
    } else {
        summary
            .as_ref()
            .and_then(|s| s["outcome"].as_str())
            .unwrap_or("aborted")
            .to_string()
    };
    let flight_csv = fdir.join("flight.csv");
    let table = FlightTable::read(&flight_csv).ok();
    if let Some(t) = &table {
        table_metrics(t, limits, &mut metrics);
        if let Ok(h) = decimate(t, HISTORY_PERIOD_S) {
            let path = fdir.join("history.csv");
            std::fs::write(&path, h).map_err(io(&path))?;
        }
    }
    let error = (outcome == "aborted" || timed_out).then(|| {
        if timed_out {
            format!(
                "stopped after the flight timeout of {:.0} s (flight_timeout_s)",
                opts.flight_timeout.as_secs_f64()
            )
        } else {
            // Relative to the campaign directory: a report never names where it was flown.
            last_lines(&log_path, 3).replace(
                &fdir.display().to_string(),
                &format!("flights/{}", flight_dir_name(p.index)),
            )
        }
    });
    let r = FlightResult {
        index: p.index,
        inputs: p
            .inputs
            .iter()
            .map(|(key, value)| Input {
                key: key.clone(),
                value: value.clone(),
            })
            .collect(),
        exit_code,
        envelope_failed: if table.is_some() {
            envelope_failures(&fdir)
        } else {
            Vec::new()
        },
        outcome,
        metrics,
        error,
        refly: refly_command(p.index),
        wall_time_s,
    };
    // Lean: a flight that ran to a mission outcome keeps its summary, envelope and history
    // (~0.15 MB; its full records, ~85 MB, come back bit for bit with its re-fly command); a
    // flight that failed to run keeps everything, since it may not fail the same way again.
    if !opts.keep_records && r.ran() {
        let _ = std::fs::remove_file(&flight_csv);
        crate::record_csv::remove_run_records(&fdir);
    }
    let text = serde_json::to_string_pretty(&r).map_err(|source| CampaignError::Json {
        path: fdir.join(RESULT_FILE),
        source,
    })?;
    write_atomic(&fdir.join(RESULT_FILE), &text)?;
    Ok(Some(r))
}

/// SIGTERM, then SIGKILL after [`STOP_GRACE`]; the exit status when it came.
async fn stop_child(child: &mut tokio::process::Child) -> Option<std::process::ExitStatus> {
    if let Some(pid) = child.id() {
        // SAFETY: kill(2) on our own child's pid, not yet reaped (id() is Some).
        unsafe { libc::kill(pid as libc::pid_t, libc::SIGTERM) };
    }
    match tokio::time::timeout(STOP_GRACE, child.wait()).await {
        Ok(s) => s.ok(),
        Err(_) => {
            let _ = child.kill().await;
            child.wait().await.ok()
        }
    }
}

/// The last `n` non-empty lines of `path`, joined with " | ".
fn last_lines(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let tail = &lines[lines.len().saturating_sub(n)..];
    if tail.is_empty() {
        "zulu fly said nothing".into()
    } else {
        zulu_runtime::config::escape_controls(&tail.join(" | "), false)
    }
}

/// The progress line on stderr: done/total, outcomes, rate, ETA. Redrawn in place on a
/// terminal; elsewhere (CI logs) one line every 10 s and at the end.
struct Progress {
    total: usize,
    done: usize,
    orbit: usize,
    other: usize,
    failed: usize,
    t0: Instant,
    flown: usize,
    tty: bool,
    last_print: Instant,
}

impl Progress {
    fn new(total: usize, done: usize) -> Self {
        Self {
            total,
            done,
            orbit: 0,
            other: 0,
            failed: 0,
            t0: Instant::now(),
            flown: 0,
            tty: std::io::stderr().is_terminal(),
            last_print: Instant::now(),
        }
    }

    fn flight(&mut self, r: &FlightResult) {
        self.done += 1;
        self.flown += 1;
        match r.outcome.as_str() {
            "orbit" => self.orbit += 1,
            _ if r.ran() => self.other += 1,
            _ => self.failed += 1,
        }
        if self.tty || self.last_print.elapsed() > Duration::from_secs(10) {
            self.print();
        }
    }

    fn line(&self) -> String {
        let el = self.t0.elapsed().as_secs_f64();
        let rate = self.flown as f64 / el.max(1e-9);
        let left = self.total.saturating_sub(self.done);
        let eta = if self.flown > 0 {
            format!("ETA {}", hms(left as f64 / rate))
        } else {
            "ETA unknown".into()
        };
        format!(
            "zulu campaign: {}/{} flights ({:.1} %): {} orbit, {} other outcome, {} failed to run; {:.2} flights/s; {eta}",
            self.done,
            self.total,
            100.0 * self.done as f64 / self.total.max(1) as f64,
            self.orbit,
            self.other,
            self.failed,
            rate
        )
    }

    fn print(&mut self) {
        self.last_print = Instant::now();
        if self.tty {
            eprint!("\r{}\x1b[K", self.line());
        } else {
            eprintln!("{}", self.line());
        }
    }

    fn finish(&mut self) {
        if self.tty {
            eprintln!("\r{}\x1b[K", self.line());
        } else if self.flown > 0 {
            eprintln!("{}", self.line());
        }
    }
}

/// Seconds as `1h 02m 03s`, `2m 03s` or `3s`.
fn hms(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match (s / 3600, (s / 60) % 60, s % 60) {
        (0, 0, sec) => format!("{sec}s"),
        (0, m, sec) => format!("{m}m {sec:02}s"),
        (h, m, sec) => format!("{h}h {m:02}m {sec:02}s"),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn durations_read_as_hours_minutes_seconds() {
        assert_eq!(super::hms(3.2), "3s");
        assert_eq!(super::hms(123.0), "2m 03s");
        assert_eq!(super::hms(3723.0), "1h 02m 03s");
    }
}
