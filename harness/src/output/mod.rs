//! The run's derived outputs, written by `zulu fly` after the merge (`flight.csv`,
//! `summary.json`): `flight.mcap`, `plots/*.png`, and `envelope.md` (the seed envelope of
//! `docs/seed.md` evaluated on the run). Also the golden-run tier used by
//! the regression tests. See `docs/flight_records.md`.

pub mod chart_style;
pub mod envelope;
pub mod flight_table;
pub mod golden;
pub mod mcap_record;
pub mod plots;

use std::path::Path;

pub use crate::error::{McapError, OutputError};

/// What [`write_run_outputs`] produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct OutputReport {
    /// `None`: lean outputs (no flight.mcap, no plots).
    pub mcap: Option<mcap_record::McapReport>,
    pub plots: Vec<String>,
    pub envelope_failures: Vec<String>,
}

/// `flight.mcap` being written on a thread of its own: it needs only the processes' binary
/// record files, so it runs beside the CSV conversion, the merge, the summary and the plots (the launcher starts it as
/// soon as the processes have exited; on two cores the outputs take about half the time).
/// Dropping it waits for the file.
pub struct McapJob(Option<McapState>);

type McapResult = Result<mcap_record::McapReport, McapError>;

enum McapState {
    Running(std::thread::JoinHandle<McapResult>),
    /// No thread could be had: written on the caller's.
    Done(McapResult),
}

impl McapJob {
    /// Starts writing `dir/flight.mcap` from the binary record files (`*.rec`) in `dir`.
    pub fn start(dir: &Path) -> Self {
        let _ = std::fs::remove_file(dir.join("flight.mcap"));
        let owned = dir.to_path_buf();
        let spawned = std::thread::Builder::new()
            .name("mcap".into())
            .spawn(move || mcap_record::write_mcap(&owned));
        Self(Some(match spawned {
            Ok(t) => McapState::Running(t),
            Err(_) => McapState::Done(mcap_record::write_mcap(dir)),
        }))
    }

    /// Waits for the file; what was written.
    pub fn finish(mut self) -> McapResult {
        match self.0.take() {
            Some(McapState::Running(t)) => t.join().map_err(|_| McapError::Panicked)?,
            Some(McapState::Done(r)) => r,
            None => Err(McapError::FinishedTwice),
        }
    }
}

impl Drop for McapJob {
    fn drop(&mut self) {
        if let Some(McapState::Running(t)) = self.0.take() {
            let _ = t.join();
        }
    }
}

/// Writes `flight.mcap`, `plots/*.png` and `envelope.md` into the run directory `dir`, from
/// the binary record files (`*.rec`; `zulu fly` deletes them once its outputs are written),
/// the CSV record files, `flight.csv` and `summary.json` already there. The envelope is reported,
/// not enforced (dispersed or short runs are not expected to meet it).
pub fn write_run_outputs(dir: &Path) -> Result<OutputReport, OutputError> {
    finish_run_outputs(dir, Some(McapJob::start(dir)), None)
}

/// As [`write_run_outputs`], with `flight.mcap` already under way in `mcap`: the plots and
/// the envelope are drawn while it is written. `fsw`: the run's `fsw_record` table when the
/// caller already has it (the envelope then does not read `fsw_record.csv` again).
/// `mcap` `None`: lean outputs, the envelope only (`envelope.md`, `envelope.json`), no
/// flight.mcap and no plots (a campaign's flights).
pub fn finish_run_outputs(
    dir: &Path,
    mcap: Option<McapJob>,
    fsw: Option<&crate::table::Table>,
) -> Result<OutputReport, OutputError> {
    let _ = std::fs::remove_file(dir.join("envelope.md"));
    let _ = std::fs::remove_file(dir.join("envelope.json"));
    let _ = std::fs::remove_dir_all(dir.join("plots"));
    let table = flight_table::FlightTable::read(&dir.join("flight.csv"))?;
    // The envelope (which also reads fsw_record.csv) beside the plots: both only read.
    let (plots, envelope) = std::thread::scope(|scope| {
        let envelope = std::thread::Builder::new()
            .name("envelope".into())
            .spawn_scoped(scope, || envelope::evaluate_flight(dir, &table, fsw));
        let plots = match mcap {
            Some(_) => plots::write_plots(&table, &dir.join("plots")),
            None => Ok(Vec::new()),
        };
        let envelope = match envelope {
            Ok(handle) => handle
                .join()
                .unwrap_or(Err(envelope::EnvelopeError::Panicked)),
            Err(_) => envelope::evaluate_flight(dir, &table, fsw),
        };
        (plots, envelope)
    });
    let plots = plots?;
    let envelope_failures = match envelope {
        Ok(rows) => {
            let _ = std::fs::write(dir.join("envelope.md"), envelope::markdown(&rows));
            let _ = std::fs::write(dir.join("envelope.json"), envelope::json(&rows));
            rows.iter()
                .filter(|r| !r.passed())
                .map(envelope::EnvelopeRow::describe)
                .collect()
        }
        Err(e) => vec![format!("envelope not evaluated: {e}")],
    };
    let mcap = mcap.map(McapJob::finish).transpose()?;
    Ok(OutputReport {
        mcap,
        plots,
        envelope_failures,
    })
}
