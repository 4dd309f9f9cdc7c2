//! `timing.json` of a real-time run (docs/timing.md) from the processes' timing records, and the
//! `[timing]` budgets it is held to.

use std::path::Path;

use serde_json::json;

use super::percentiles::{percentiles, Percentiles};
use crate::config::TimingConfig;
use crate::table::{Table, TableError};

/// The measured distributions and counts of one real-time run.
#[derive(Debug, Clone)]
pub struct TimingReport {
    pub frames: usize,
    pub deadline_misses: u64,
    pub overruns: u64,
    pub release_jitter_us: Percentiles,
    pub fsw_compute_us: Percentiles,
    pub sensor_to_command_us: Percentiles,
}

/// A `[timing]` budget a real-time run broke, with the measured figure and the budget.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BrokenBudget {
    #[error("FSW compute time: max {max_us:.1} us > budget {budget_us:.1} us (over by {:.1} us)", max_us - budget_us)]
    Compute { max_us: f64, budget_us: f64 },
    #[error("release jitter: p99.9 {p999_us:.1} us > budget {budget_us:.1} us (over by {:.1} us)", p999_us - budget_us)]
    Jitter { p999_us: f64, budget_us: f64 },
    #[error("deadline misses: {count} > allowed {allowed} (over by {})", count - allowed)]
    DeadlineMisses { count: u64, allowed: u64 },
    #[error("overruns: {count} > allowed {allowed} (over by {})", count - allowed)]
    Overruns { count: u64, allowed: u64 },
}

/// The per-cycle samples of one real-time run (us), selected once for both `timing.json` and
/// the histograms (`crate::timing_plots`): every FSW cycle for the release jitter, cycles
/// that had a sensor frame for the compute time, frames whose command came back in time for
/// the sensor-to-command latency.
#[derive(Debug, Clone)]
pub struct TimingSamples {
    pub frames: usize,
    pub deadline_misses: u64,
    pub overruns: u64,
    pub release_jitter_us: Vec<f64>,
    pub fsw_compute_us: Vec<f64>,
    pub sensor_to_command_us: Vec<f64>,
}

fn column_us(t: &Table, col: &str, keep: impl Fn(&[f64]) -> bool) -> Result<Vec<f64>, TableError> {
    let c = t.col(col)?;
    Ok(t.rows
        .iter()
        .filter(|r| keep(r))
        .map(|r| r[c] * 1e-3)
        .collect())
}

/// Reads `fsw_timing.csv` and `plant_timing.csv` in `dir`.
pub fn timing_samples(dir: &Path) -> Result<TimingSamples, TableError> {
    let fsw = Table::read(&dir.join("fsw_timing.csv"))?;
    let plant = Table::read(&dir.join("plant_timing.csv"))?;
    let had = fsw.col("had_frame")?;
    let over = fsw.col("overrun")?;
    let miss = plant.col("deadline_miss")?;
    let lat = plant.col("sensor_to_command_ns")?;
    Ok(TimingSamples {
        frames: plant.rows.len(),
        deadline_misses: plant.rows.iter().filter(|r| r[miss] != 0.0).count() as u64,
        overruns: fsw.rows.iter().filter(|r| r[over] != 0.0).count() as u64,
        release_jitter_us: column_us(&fsw, "release_jitter_ns", |_| true)?,
        fsw_compute_us: column_us(&fsw, "compute_ns", |r| r[had] != 0.0)?,
        sensor_to_command_us: column_us(&plant, "sensor_to_command_ns", |r| r[lat] >= 0.0)?,
    })
}

impl TimingReport {
    /// The counts and percentiles of `s`.
    pub fn from_samples(s: &TimingSamples) -> Self {
        Self {
            frames: s.frames,
            deadline_misses: s.deadline_misses,
            overruns: s.overruns,
            release_jitter_us: percentiles(s.release_jitter_us.clone()),
            fsw_compute_us: percentiles(s.fsw_compute_us.clone()),
            sensor_to_command_us: percentiles(s.sensor_to_command_us.clone()),
        }
    }

    /// The budgets that broke, each with by how much.
    pub fn broken_budgets(&self, b: &TimingConfig) -> Vec<BrokenBudget> {
        let mut out = Vec::new();
        if self.fsw_compute_us.max > b.compute_budget_us {
            out.push(BrokenBudget::Compute {
                max_us: self.fsw_compute_us.max,
                budget_us: b.compute_budget_us,
            });
        }
        if self.release_jitter_us.p999 > b.jitter_budget_us {
            out.push(BrokenBudget::Jitter {
                p999_us: self.release_jitter_us.p999,
                budget_us: b.jitter_budget_us,
            });
        }
        if self.deadline_misses > b.allowed_deadline_misses {
            out.push(BrokenBudget::DeadlineMisses {
                count: self.deadline_misses,
                allowed: b.allowed_deadline_misses,
            });
        }
        if self.overruns > b.allowed_overruns {
            out.push(BrokenBudget::Overruns {
                count: self.overruns,
                allowed: b.allowed_overruns,
            });
        }
        out
    }

    pub fn to_json(&self, ctx: serde_json::Value) -> serde_json::Value {
        json!({
            "frames": self.frames,
            "deadline_misses": self.deadline_misses,
            "overruns": self.overruns,
            "release_jitter_us": self.release_jitter_us,
            "fsw_compute_us": self.fsw_compute_us,
            "sensor_to_command_us": self.sensor_to_command_us,
            "sched_policy": ctx["sched_policy"],
            "fsw_core": ctx["fsw_core"],
            "plant_core": ctx["plant_core"],
            "rate_hz": ctx["rate_hz"],
            "transport": ctx["transport"],
            // Every skipped or late frame, counted: frames the FSW dropped for a
            // newer one, releases that passed during an overrun, commands after their frame.
            "frames_skipped": ctx["frames_skipped"],
            "missed_releases": ctx["missed_releases"],
            "late_commands": ctx["late_commands"],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::BrokenBudget;

    #[test]
    fn a_broken_budget_says_by_how_much() {
        let c = BrokenBudget::Compute {
            max_us: 250.0,
            budget_us: 200.0,
        };
        assert_eq!(
            c.to_string(),
            "FSW compute time: max 250.0 us > budget 200.0 us (over by 50.0 us)"
        );
        let d = BrokenBudget::DeadlineMisses {
            count: 1,
            allowed: 0,
        };
        assert_eq!(d.to_string(), "deadline misses: 1 > allowed 0 (over by 1)");
    }
}
