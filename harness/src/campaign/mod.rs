//! `zulu campaign`: Monte Carlo regressions of many dispersed flights (`docs/campaigns.md`).
//!
//! A spec ([`spec`]) names a base launch config and a distribution per dispersed key; the
//! plan ([`plan`]) draws every flight from (master seed, flight index, key) alone and checks
//! each flight's config before anything flies; [`exec`] flies them as `zulu fly` children
//! under tokio; [`report`] makes `campaign.json`, `campaign.md` and the figures from the
//! flights' `result.json` rows. A campaign directory holds:
//!
//! - `campaign_spec.toml`: the spec as read (a resumed or merged campaign must match it);
//! - `campaign_run.json`: the flight count and shard of the last run;
//! - `flights/NNNNNN/`: `flight.toml` (the flight's config, every key resolved: what the
//!   re-fly command flies), `result.json`, `summary.json`, `envelope.md`, `history.csv`, and
//!   for a flight that did not reach orbit its full records;
//! - `campaign.json`, `campaign.md`, `figures/*.png`: the report.

pub mod exec;
pub mod plan;
pub mod report;
pub mod result;
pub mod spec;

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::config::{FswSection, Section};
use crate::error::CampaignError;
use exec::{done_result, ExecOptions, RESULT_FILE};
use plan::{flight_dir_name, Plan, Shard};
use result::{FlightResult, Limits};
use spec::CampaignSpec;

pub const SPEC_FILE: &str = "campaign_spec.toml";
pub const RUN_FILE: &str = "campaign_run.json";

/// `campaign_run.json`: which flights the directory's report covers.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    /// Flights of the whole campaign (the spec's, or `--flights`).
    pub flights: u64,
    pub shard: Shard,
    /// The base config as the spec names it.
    pub base: String,
    pub master_seed: u64,
}

/// What `zulu campaign` ends with.
#[derive(Debug)]
pub struct CampaignEnd {
    pub report: report::Report,
    pub exec: Option<exec::ExecReport>,
    pub concurrency: usize,
    pub dir: PathBuf,
}

impl CampaignEnd {
    /// `zulu campaign`'s exit status: 0 every flight reported and every criterion met; 1
    /// interrupted or flights missing; 7 a criterion broken.
    pub fn exit_code(&self) -> u8 {
        if self.exec.as_ref().is_some_and(|e| e.interrupted) || !self.report.missing.is_empty() {
            1
        } else if !self.report.passed {
            7
        } else {
            0
        }
    }
}

use exec::io;

/// Options of one `zulu campaign` run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub flights: Option<u64>,
    pub shard: Shard,
    pub keep_records: bool,
    /// Overrides the spec's `concurrency` (0: the spec's).
    pub jobs: usize,
}

/// Runs (or resumes) the campaign of `spec_file` into `out`.
pub fn run<F: FswSection, P: Section>(
    spec_file: &Path,
    out: &Path,
    opts: &RunOptions,
) -> Result<CampaignEnd, CampaignError> {
    let (spec, spec_text) = CampaignSpec::load(spec_file, opts.flights)?;
    let plan = Plan::make::<F, P>(spec.clone(), spec_file, spec_text.clone(), opts.shard)?;
    let record = RunRecord {
        flights: spec.flights,
        shard: opts.shard,
        base: spec.base.display().to_string(),
        master_seed: spec.master_seed,
    };
    claim_dir(out, &spec_text, &record)?;
    let mut todo = Vec::new();
    let mut done = 0;
    for p in &plan.flights {
        match done_result(out, p)? {
            Some(_) => done += 1,
            None => todo.push(p.clone()),
        }
    }
    let concurrency = if opts.jobs > 0 && plan.concurrency_note.is_none() {
        opts.jobs
    } else {
        plan.concurrency
    };
    if let Some(note) = &plan.concurrency_note {
        eprintln!("zulu campaign: {note}");
    }
    if done > 0 {
        eprintln!(
            "zulu campaign: {done} of {} flights done already in {}: flying the other {}",
            plan.flights.len(),
            out.display(),
            todo.len()
        );
    }
    let limits = limits_of(&plan.base_text)?;
    let exe = std::env::current_exe().map_err(CampaignError::Exe)?;
    let exec_opts = ExecOptions {
        zulu_exe: exe,
        concurrency,
        flight_timeout: Duration::from_secs_f64(spec.flight_timeout_s),
        keep_records: opts.keep_records,
    };
    let batch = exec::Batch {
        todo,
        done,
        total: plan.flights.len(),
        limits,
    };
    let rep = exec::fly_all(out, batch, &exec_opts)?;
    let planned: Vec<u64> = plan.flights.iter().map(|p| p.index).collect();
    let results = read_results(out, &planned)?;
    let mut end = write_report(out, &record, &planned, &results, &spec.criteria)?;
    end.exec = Some(rep);
    end.concurrency = concurrency;
    Ok(end)
}

/// The report of `results` (rows read back from `result.json` files) of the flights
/// `planned`, written into `dir`.
fn write_report(
    dir: &Path,
    record: &RunRecord,
    planned: &[u64],
    results: &[FlightResult],
    criteria: &spec::Criteria,
) -> Result<CampaignEnd, CampaignError> {
    let report = report::build(&record.base, record.master_seed, planned, results, criteria);
    report::write(dir, &report, results)?;
    Ok(CampaignEnd {
        report,
        exec: None,
        concurrency: 0,
        dir: dir.to_path_buf(),
    })
}

/// Makes `out` this campaign's directory: a directory (refused when it is a file), holding
/// the spec text (refused when it holds another spec's) and `record`.
fn claim_dir(out: &Path, spec_text: &str, record: &RunRecord) -> Result<(), CampaignError> {
    if out.exists() && !out.is_dir() {
        return Err(CampaignError::OutNotDirectory {
            path: out.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let spec_copy = out.join(SPEC_FILE);
    match std::fs::read_to_string(&spec_copy) {
        Ok(t) if t != spec_text => {
            return Err(CampaignError::OtherCampaign {
                dir: out.to_path_buf(),
                what: SPEC_FILE,
            })
        }
        Ok(_) => {}
        Err(_) => exec::write_atomic(&spec_copy, spec_text)?,
    }
    let run_path = out.join(RUN_FILE);
    let text = serde_json::to_string_pretty(record).map_err(|source| CampaignError::Json {
        path: run_path.clone(),
        source,
    })?;
    exec::write_atomic(&run_path, &text)
}

/// The saturation limits of the vehicle the base config flies.
fn limits_of(base_text: &str) -> Result<Limits, CampaignError> {
    let table: toml::Table = toml::from_str(base_text).map_err(CampaignError::BaseReparse)?;
    let dir = table
        .get("plant")
        .and_then(|p| p.get("vehicle_dir"))
        .and_then(toml::Value::as_str)
        .unwrap_or("");
    let data = if dir.is_empty() {
        zulu_vehicle::VehicleData::embedded()
    } else {
        zulu_vehicle::VehicleData::load_dir(Path::new(dir))
    };
    data.map(|v| Limits::of(&v))
        .map_err(|e| CampaignError::Vehicle(Box::new(e)))
}

/// The `result.json` rows of `indices` that `dir` holds, sorted by index.
fn read_results(dir: &Path, indices: &[u64]) -> Result<Vec<FlightResult>, CampaignError> {
    let mut out = Vec::new();
    for &i in indices {
        let path = dir
            .join("flights")
            .join(flight_dir_name(i))
            .join(RESULT_FILE);
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let r: FlightResult =
            serde_json::from_str(&text).map_err(|source| CampaignError::Json { path, source })?;
        out.push(r);
    }
    Ok(out)
}

/// The files of a flight's directory a merged campaign keeps (the rest stay in the shards).
const MERGED_FILES: [&str; 5] = [
    exec::FLIGHT_CONFIG,
    RESULT_FILE,
    "summary.json",
    "envelope.md",
    "history.csv",
];

/// `zulu campaign merge DIR... --out OUT`: the shards' flights in one campaign directory and
/// one report. Every directory must hold the same spec and flight count; a flight in two
/// shards must have the same result there.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<CampaignEnd, CampaignError> {
    let mut spec_text: Option<String> = None;
    let mut record: Option<RunRecord> = None;
    let mut found: std::collections::BTreeMap<u64, (FlightResult, PathBuf)> = Default::default();
    for d in dirs {
        let text = std::fs::read_to_string(d.join(SPEC_FILE))
            .map_err(|_| CampaignError::NotCampaign { dir: d.clone() })?;
        match &spec_text {
            Some(t) if *t != text => {
                return Err(CampaignError::OtherCampaign {
                    dir: d.clone(),
                    what: SPEC_FILE,
                })
            }
            _ => spec_text = Some(text),
        }
        let path = d.join(RUN_FILE);
        let rtext = std::fs::read_to_string(&path).map_err(io(&path))?;
        let r: RunRecord = serde_json::from_str(&rtext).map_err(|source| CampaignError::Json {
            path: path.clone(),
            source,
        })?;
        match &record {
            Some(prev) if prev.flights != r.flights => {
                return Err(CampaignError::OtherCampaign {
                    dir: d.clone(),
                    what: "the flight count (campaign_run.json)",
                })
            }
            _ => record = Some(r.clone()),
        }
        let indices: Vec<u64> = (0..r.flights).filter(|i| r.shard.holds(*i)).collect();
        for res in read_results(d, &indices)? {
            let fdir = d.join("flights").join(flight_dir_name(res.index));
            if let Some((prev, prev_dir)) = found.get(&res.index) {
                let same = FlightResult {
                    wall_time_s: prev.wall_time_s,
                    ..res.clone()
                };
                if same != *prev {
                    return Err(CampaignError::MergeConflict {
                        flight: res.index,
                        a: prev_dir.clone(),
                        b: fdir,
                    });
                }
                continue;
            }
            found.insert(res.index, (res, fdir));
        }
    }
    let (Some(spec_text), Some(record)) = (spec_text, record) else {
        return Err(CampaignError::NotCampaign {
            dir: out.to_path_buf(),
        });
    };
    let spec: CampaignSpec = toml::from_str(&spec_text).map_err(|e| CampaignError::SpecParse {
        file: dirs[0].join(SPEC_FILE),
        message: e.to_string(),
    })?;
    let merged = RunRecord {
        shard: Shard::WHOLE,
        ..record
    };
    claim_dir(out, &spec_text, &merged)?;
    for (i, (_, src)) in &found {
        let dst = out.join("flights").join(flight_dir_name(*i));
        std::fs::create_dir_all(&dst).map_err(io(&dst))?;
        // A shard merged into itself (under any spelling of its path) keeps its files: a
        // copy of a file onto itself would empty it.
        let same_dir = match (src.canonicalize(), dst.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same_dir {
            continue;
        }
        for f in MERGED_FILES {
            let from = src.join(f);
            if from.exists() {
                std::fs::copy(&from, dst.join(f)).map_err(io(&from))?;
            }
        }
    }
    // The flights the shards hold, nothing else a reused --out may hold.
    let planned: Vec<u64> = (0..merged.flights).collect();
    let results: Vec<FlightResult> = found.into_values().map(|(r, _)| r).collect();
    write_report(out, &merged, &planned, &results, &spec.criteria)
}
