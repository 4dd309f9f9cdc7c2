//! `zulu`: the launcher of Zulu flights.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use zulu_harness::launcher::fly;

/// Every exit status `zulu` gives (`main` below and `FlyError`; 2 also for clap's usage errors).
const EXIT_CODES: &str = "\
Exit codes:
  0  the flight ran to its end: orbit insertion, or run.duration_s reached without it
     (summary.json `completed` says which); also --help and --version
  1  the flight failed or could not start: plant or fsw failed or was killed, Ctrl-C, the FSW
     in safe mode not ordered by the ground, a timing budget broken, a record, stats file or
     output missing or unwritable (summary.json `error` and stderr name it)
  2  the config was refused (unknown key, wrong type, out-of-range value, a params_dir or
     vehicle_dir that does not load), or the command line is wrong";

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
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Fly { config, out, sets } => {
            match fly::<zulu_fsw::FswConfig, zulu_plant::PlantConfig>(
                &config,
                out.as_deref(),
                &sets,
            ) {
                Ok(r) => {
                    let s = &r.summary;
                    if r.completed {
                        eprintln!(
                            "zulu: orbit insertion at t = {:.2} s: perigee {:.1} km, apogee {:.1} km, inclination {:.2} deg",
                            s["insertion_time_s"].as_f64().unwrap_or(f64::NAN),
                            s["perigee_km"].as_f64().unwrap_or(f64::NAN),
                            s["apogee_km"].as_f64().unwrap_or(f64::NAN),
                            s["inclination_deg"].as_f64().unwrap_or(f64::NAN),
                        );
                    } else {
                        eprintln!(
                            "zulu: flight ended at t = {:.2} s without orbit insertion ({})",
                            s["final_t_s"].as_f64().unwrap_or(f64::NAN),
                            s["end_reason"]
                                .as_str()
                                .unwrap_or("end reason not recorded")
                        );
                    }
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
                    ExitCode::SUCCESS
                }
                Err(e) if e.is_refusal() => {
                    eprintln!("zulu: config refused: {e}");
                    ExitCode::from(e.exit_code())
                }
                Err(e) => {
                    eprintln!("{e}");
                    ExitCode::from(e.exit_code())
                }
            }
        }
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
    fn speed_text_keeps_the_digits_that_matter() {
        assert_eq!(super::speed_text(1484.4), "1484");
        assert_eq!(super::speed_text(19.6), "20");
        assert_eq!(super::speed_text(0.4987), "0.50");
        assert_eq!(super::speed_text(0.998), "1.00");
    }
}
