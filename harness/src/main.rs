//! `zulu`: the launcher of Zulu flights.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use zulu_harness::campaign::{self, CampaignEnd};
use zulu_harness::error::CampaignError;
use zulu_harness::flight::outcome::{Outcome, OutcomeFacts};
use zulu_harness::launcher::{fly_with, Outputs};
use zulu_runtime::config::escape_controls;

/// Every exit status `zulu` gives (`main` below, `Outcome::exit_code` and `FlyError`; 2 also
/// for clap's usage errors). A flight's outcome is summary.json's `outcome`.
const EXIT_CODES: &str = "\
Exit codes (summary.json `outcome`; harness/README.md, \"Outcomes\"):
  0  orbit: the FSW commanded cutoff and the perigee at cutoff is at or above
     run.orbit_perigee_floor_km (default 150 km); also --help and --version
  1  aborted: the flight failed or could not start: plant or fsw failed, was killed or
     was stopped by a signal from outside zulu, Ctrl-C or another stop signal, a timing
     budget broken, a record, stats file or output missing, unwritable or not pairing up
     (stderr names it)
  2  the config was refused (unknown key, wrong type, out-of-range value, a params_dir or
     vehicle_dir that does not load), or the command line is wrong
  3  suborbital: cutoff commanded, the perigee at cutoff below run.orbit_perigee_floor_km
  4  burnout_before_target: no cutoff: the last stage burned out, or run.duration_s ended
     the flight first
  5  loss_of_control: the FSW was in safe mode the ground did not command (it gave up
     control: gimbals to the mount, RCS off)
  6  ground_impact: the plant ended the flight below ground
  7  zulu campaign: every flight reported, a criterion of the spec not met (zulu
     campaign gives 0 when every criterion is met, 1 when interrupted or flights are
     missing, 2 for refused input; docs/campaigns.md)";

#[derive(Parser)]
#[command(
    name = "zulu",
    version = zulu_harness::VERSION,
    about = "Fly the Zulu FSW against the plant over the avionics bus",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fly one launch config: starts `plant` and `fsw`, shows progress, writes the run's
    /// outputs (flight.csv, summary.json, ...) into --out.
    Fly {
        /// Launch config (TOML), e.g. launch_configs/nominal_iox2.toml.
        config: PathBuf,
        /// Output directory (default: runs/<config name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override one key, e.g. --set run.duration_s=20 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Which outputs to write: full, or lean (no flight.mcap, no plots; the flight is the
        /// same bit for bit).
        #[arg(long, value_enum, default_value_t = Outputs::Full)]
        outputs: Outputs,
    },
    /// Fly a Monte Carlo campaign (docs/campaigns.md): a base launch config and per key a
    /// distribution, N flights, a report (campaign.json, campaign.md, figures/). Resumes an
    /// interrupted campaign in the same --out. Exit: 0 every flight reported and every
    /// criterion met, 1 interrupted or failed, 2 input refused (spec, shard, another
    /// campaign's directory), 7 a criterion not met.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Campaign {
        #[command(subcommand)]
        merge: Option<CampaignCmd>,
        /// Campaign spec (TOML), e.g. launch_configs/campaigns/dispersed.toml.
        #[arg(required = true)]
        spec: Option<PathBuf>,
        /// Campaign directory (default: runs/campaign_<spec name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Flights of the campaign (overrides the spec's `flights`; flight i is the same
        /// flight whatever the count).
        #[arg(long)]
        flights: Option<u64>,
        /// Fly only the flights whose index modulo N is I (0 <= I < N), for a cluster's job
        /// array; `zulu campaign merge` joins the shards' directories.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Flights at once (default: the spec's `concurrency`, else one per CPU).
        #[arg(long, short = 'j', default_value_t = 0)]
        jobs: usize,
        /// Keep every flight's full records (default: only flights that failed to run keep
        /// them; the re-fly command in a flight's result.json makes them again).
        #[arg(long)]
        keep_records: bool,
    },
}

#[derive(Subcommand)]
enum CampaignCmd {
    /// Merge shard directories of one campaign into one directory and one report.
    Merge {
        /// The shards' campaign directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged campaign directory.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Campaign {
            merge: Some(CampaignCmd::Merge { dirs, out }),
            ..
        } => campaign_end(campaign::merge(&dirs, &out)),
        Cmd::Campaign {
            merge: None,
            spec,
            out,
            flights,
            shard,
            jobs,
            keep_records,
        } => {
            let Some(spec) = spec else {
                eprintln!("zulu campaign: a spec file is required");
                return ExitCode::from(2);
            };
            let shard = match shard.as_deref().map(campaign::plan::Shard::parse) {
                None => campaign::plan::Shard::WHOLE,
                Some(Ok(s)) => s,
                Some(Err(e)) => {
                    eprintln!("zulu campaign: {e}");
                    return ExitCode::from(2);
                }
            };
            let out = out.unwrap_or_else(|| {
                let stem = spec
                    .file_stem()
                    .map_or("campaign".into(), |s| s.to_string_lossy());
                PathBuf::from("runs").join(format!("campaign_{stem}"))
            });
            let opts = campaign::RunOptions {
                flights,
                shard,
                keep_records,
                jobs,
            };
            campaign_end(
                campaign::run::<zulu_fsw::FswConfig, zulu_plant::PlantConfig>(&spec, &out, &opts),
            )
        }
        Cmd::Fly {
            config,
            out,
            sets,
            outputs,
        } => {
            match fly_with::<zulu_fsw::FswConfig, zulu_plant::PlantConfig>(
                &config,
                out.as_deref(),
                &sets,
                outputs,
            ) {
                Ok(r) => {
                    let s = &r.summary;
                    if let Some(l) = zulu_harness::launcher::losses_text(s) {
                        eprintln!("zulu: {l}");
                    }
                    if let Some(n) = s["bus_rejected_total"].as_u64().filter(|n| *n > 0) {
                        eprintln!(
                            "zulu: the bus refused {n} malformed sample(s) or receive(s), counted by topic and cause: summary.json bus_rejected"
                        );
                    }
                    eprintln!(
                        "zulu: wall time {:.3} s ({}x real time); outputs in {}",
                        r.wall_time_s,
                        speed_text(s["run"]["real_time_factor"].as_f64().unwrap_or(0.0)),
                        r.out.display()
                    );
                    // The final line: the outcome and its figures.
                    eprintln!("zulu: {}", outcome_line(r.outcome, &r.outcome_facts, s));
                    ExitCode::from(r.outcome.exit_code())
                }
                // Errors quote input (file names, keys, a child's error line): their control
                // characters are shown escaped, never sent raw to the terminal.
                Err(e) if e.is_refusal() => {
                    eprintln!(
                        "zulu: config refused: {}",
                        escape_controls(&e.to_string(), false)
                    );
                    ExitCode::from(e.exit_code())
                }
                Err(e) => {
                    eprintln!("{}", escape_controls(&e.to_string(), false));
                    ExitCode::from(e.exit_code())
                }
            }
        }
    }
}

/// Prints how a campaign ended and gives its exit status.
fn campaign_end(r: Result<CampaignEnd, CampaignError>) -> ExitCode {
    match r {
        Ok(end) => {
            let rep = &end.report;
            let orbit = rep.outcomes.get("orbit").map_or(0, |c| c.count);
            let (lo, hi) = rep.outcomes.get("orbit").map_or((0.0, 1.0), |c| c.wilson95);
            if let Some(e) = &end.exec {
                let core_s = e.wall_time_s
                    * std::thread::available_parallelism().map_or(1, usize::from) as f64;
                eprintln!(
                    "zulu campaign: flew {} flight(s) ({} done before) in {:.1} s wall, {} at once: {:.3} flights per core-second, mean flight wall time {:.2} s",
                    e.flown,
                    e.skipped,
                    e.wall_time_s,
                    end.concurrency,
                    e.flown as f64 / core_s.max(1e-9),
                    e.flight_wall_s / (e.flown.max(1)) as f64
                );
                if e.interrupted {
                    eprintln!(
                        "zulu campaign: interrupted: run the same command again to fly the {} flight(s) left",
                        rep.missing.len()
                    );
                }
            }
            eprintln!(
                "zulu campaign: {orbit} of {} flight(s) reached orbit ({:.1} %, Wilson 95 % [{:.1}, {:.1}] %); {} missing; report {}",
                rep.flights_reported,
                100.0 * orbit as f64 / rep.flights_reported.max(1) as f64,
                100.0 * lo,
                100.0 * hi,
                rep.missing.len(),
                end.dir.join("campaign.md").display()
            );
            for c in rep.criteria.iter().filter(|c| !c.met) {
                eprintln!(
                    "zulu campaign: criterion {} not met: required {}, measured {}",
                    c.name, c.required, c.measured
                );
            }
            ExitCode::from(end.exit_code())
        }
        Err(e) => {
            eprintln!("zulu campaign: {}", escape_controls(&e.to_string(), false));
            ExitCode::from(e.exit_code())
        }
    }
}

/// The final line of a flight that reached an outcome, after `zulu: `: the outcome's name,
/// then its figures from `f` and `summary` (absent ones as NaN: never a made-up number).
fn outcome_line(outcome: Outcome, f: &OutcomeFacts, s: &serde_json::Value) -> String {
    let num = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    let floor_km = f.perigee_floor_km;
    let ending = s["end_reason"]
        .as_str()
        .unwrap_or("end reason not recorded");
    // An escape trajectory has no apogee (null): said so rather than NaN.
    let apogee = s["apogee_km"]
        .as_f64()
        .map_or("none (escape)".to_string(), |a| format!("{a:.1} km"));
    match outcome {
        Outcome::Orbit => format!(
            "orbit: cutoff at t = {:.2} s: perigee {:.1} km (floor {floor_km:.1} km), apogee {apogee}, inclination {:.2} deg",
            num("insertion_time_s"),
            num("perigee_km"),
            num("inclination_deg"),
        ),
        Outcome::Suborbital => format!(
            "suborbital: cutoff at t = {:.2} s: perigee {:.1} km below the floor {floor_km:.1} km (run.orbit_perigee_floor_km), apogee {apogee}, inclination {:.2} deg",
            num("insertion_time_s"),
            num("perigee_km"),
            num("inclination_deg"),
        ),
        Outcome::BurnoutBeforeTarget => format!(
            "burnout_before_target: flight ended at t = {:.2} s (alt {:.0} ft, phase {}) without orbit insertion ({ending})",
            num("final_t_s"),
            num("final_alt_ft"),
            s["final_phase"].as_str().unwrap_or("unknown"),
        ),
        Outcome::LossOfControl => format!(
            "loss_of_control: the FSW was in safe mode not commanded by the ground for {} cycle(s) ({} peer-loss entries); flight ended at t = {:.2} s, alt {:.0} ft ({ending})",
            f.unordered_safe_mode_cycles,
            f.peer_loss_entries,
            num("final_t_s"),
            num("final_alt_ft"),
        ),
        Outcome::GroundImpact => format!(
            "ground_impact: the vehicle ended below ground at t = {:.2} s (alt {:.0} ft, phase {}; {ending})",
            num("final_t_s"),
            num("final_alt_ft"),
            s["final_phase"].as_str().unwrap_or("unknown"),
        ),
        // A failed run ends in FlyError::Failed, whose own line says why.
        Outcome::Aborted => format!("aborted ({ending})"),
    }
}

/// A real-time factor as the progress line shows it: whole for fast flights (1484x), two
/// decimals below 10x, where a paced or real-time flight's 1.00x or slow-motion 0.50x would
/// otherwise read as 1x or 0x.
fn speed_text(factor: f64) -> String {
    if factor >= 10.0 {
        format!("{factor:.0}")
    } else {
        format!("{factor:.2}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_outcome_line_starts_with_its_name_and_gives_its_figures() {
        use zulu_harness::flight::outcome::{Outcome, OutcomeFacts};
        let s = serde_json::json!({
            "insertion_time_s": 314.57, "perigee_km": 253.86, "apogee_km": 276.1,
            "inclination_deg": 84.62, "final_t_s": 19.99, "final_alt_ft": -5.0,
            "final_phase": "stage1", "end_reason": "plant: duration 20.00 s reached",
        });
        let f = OutcomeFacts {
            failed: false,
            final_alt_ft: -5.0,
            unordered_safe_mode_cycles: 12,
            peer_loss_entries: 1,
            cutoff_perigee_km: Some(253.86),
            perigee_floor_km: 400.0,
        };
        for o in Outcome::ALL {
            let line = super::outcome_line(o, &f, &s);
            assert!(line.starts_with(o.name()), "{line}");
        }
        let line = super::outcome_line(Outcome::Suborbital, &f, &s);
        assert!(
            line.contains("perigee 253.9 km below the floor 400.0 km"),
            "{line}"
        );
        assert!(line.contains("apogee 276.1 km"), "{line}");
        let line = super::outcome_line(Outcome::LossOfControl, &f, &s);
        assert!(line.contains("12 cycle(s) (1 peer-loss entries)"), "{line}");
        // An escape trajectory has no apogee: said so, never a number.
        let mut escape = s.clone();
        escape["apogee_km"] = serde_json::Value::Null;
        let line = super::outcome_line(Outcome::Orbit, &f, &escape);
        assert!(line.contains("apogee none (escape)"), "{line}");
    }

    #[test]
    fn speed_text_keeps_the_digits_that_matter() {
        assert_eq!(super::speed_text(1484.4), "1484");
        assert_eq!(super::speed_text(19.6), "20");
        assert_eq!(super::speed_text(0.4987), "0.50");
        assert_eq!(super::speed_text(0.998), "1.00");
    }
}
