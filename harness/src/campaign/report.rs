//! The campaign report (`campaign.json`, `campaign.md`, `figures/*.png`), made from the
//! flights' `result.json` rows only, so a campaign flown in shards and merged gives the same
//! report as one flown whole. Wall times are execution data: they are not in it.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use serde::Serialize;

use super::result::{FlightResult, METRICS};
use super::spec::Criteria;
use crate::error::{CampaignError, PlotError};
use crate::output::chart_style::draw_axes;

/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` successes in `n` trials (95 %): [0, 1] when n = 0.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Statistics of one metric over the flights that have it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n - 1); 0 for one flight.
    pub sd: f64,
    pub min: f64,
    pub p1: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    /// mean - 3 sd and mean + 3 sd.
    pub minus_3sigma: f64,
    pub plus_3sigma: f64,
}

/// Nearest-rank percentile `q` of sorted `v`.
fn rank(v: &[f64], q: f64) -> f64 {
    v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
}

pub fn stats(values: &[f64]) -> Option<Stats> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    Some(Stats {
        n,
        mean,
        sd,
        min: v[0],
        p1: rank(&v, 0.01),
        p5: rank(&v, 0.05),
        p50: rank(&v, 0.5),
        p95: rank(&v, 0.95),
        p99: rank(&v, 0.99),
        max: v[n - 1],
        minus_3sigma: mean - 3.0 * sd,
        plus_3sigma: mean + 3.0 * sd,
    })
}

/// Correlation and least-squares line of one outcome figure on one dispersed input.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Sensitivity {
    pub input: String,
    pub metric: String,
    pub n: usize,
    /// Pearson correlation coefficient.
    pub r: f64,
    /// d(metric)/d(input), metric units per input unit.
    pub slope: f64,
    pub intercept: f64,
}

/// The fit of `y` on `x`; `None` with fewer than 3 pairs or an input that did not vary.
pub fn fit(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let n = x.len();
    if n < 3 || n != y.len() {
        return None;
    }
    let (mx, my) = (
        x.iter().sum::<f64>() / n as f64,
        y.iter().sum::<f64>() / n as f64,
    );
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
        sxy += (a - mx) * (b - my);
    }
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let r = if syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        0.0
    };
    Some((r, slope, my - slope * mx))
}

/// One criterion checked.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CriterionResult {
    pub name: &'static str,
    pub required: String,
    pub measured: String,
    pub met: bool,
}

/// The report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Report {
    pub base: String,
    pub master_seed: u64,
    /// Flights the campaign (or shard) plans.
    pub flights_planned: u64,
    pub flights_reported: u64,
    /// Planned flights without a result (an interrupted campaign, a missing shard).
    pub missing: Vec<u64>,
    /// Count, rate and Wilson 95 % interval per outcome; `orbit` first.
    pub outcomes: BTreeMap<String, OutcomeCount>,
    pub criteria: Vec<CriterionResult>,
    /// Every flight planned is reported and every criterion met.
    pub passed: bool,
    pub metrics: BTreeMap<String, Stats>,
    /// Flights failing each envelope row (seed envelope, docs/seed.md).
    pub envelope_failures: BTreeMap<String, u64>,
    pub sensitivity: Vec<Sensitivity>,
    /// Flights whose outcome is not `orbit`, with their re-fly commands.
    pub failing_flights: Vec<FailingFlight>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct OutcomeCount {
    pub count: u64,
    pub rate: f64,
    pub wilson95: (f64, f64),
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FailingFlight {
    pub index: u64,
    pub outcome: String,
    pub error: Option<String>,
    pub inputs: BTreeMap<String, toml::Value>,
    pub refly: String,
}

/// The outcomes every report lists (zero counts included), in `zulu fly`'s order.
const OUTCOMES: [&str; 8] = [
    "orbit",
    "suborbital",
    "burnout_before_target",
    "loss_of_control",
    "ground_impact",
    "aborted",
    super::result::TIMEOUT,
    "other",
];

/// The report of `results` (sorted by index, at most one per index) of the flights
/// `planned` of the campaign.
pub fn build(
    base: &str,
    master_seed: u64,
    planned: &[u64],
    results: &[FlightResult],
    criteria: &Criteria,
) -> Report {
    let n = results.len() as u64;
    let have: std::collections::BTreeSet<u64> = results.iter().map(|r| r.index).collect();
    let missing: Vec<u64> = planned
        .iter()
        .copied()
        .filter(|i| !have.contains(i))
        .collect();
    let mut counts: BTreeMap<&str, u64> = OUTCOMES.iter().map(|o| (*o, 0)).collect();
    for r in results {
        let key = OUTCOMES
            .iter()
            .find(|o| **o == r.outcome)
            .copied()
            .unwrap_or("other");
        *counts.entry(key).or_default() += 1;
    }
    let outcomes = counts
        .iter()
        .map(|(o, &k)| {
            (
                o.to_string(),
                OutcomeCount {
                    count: k,
                    rate: if n > 0 { k as f64 / n as f64 } else { 0.0 },
                    wilson95: wilson(k, n),
                },
            )
        })
        .collect::<BTreeMap<_, _>>();
    let orbit = counts["orbit"];
    let loc = counts["loss_of_control"];
    let failed_runs = counts["aborted"] + counts[super::result::TIMEOUT] + counts["other"];
    let mut crit = vec![CriterionResult {
        name: "failed_runs_max",
        required: format!("<= {}", criteria.failed_runs_max),
        measured: failed_runs.to_string(),
        met: failed_runs <= criteria.failed_runs_max,
    }];
    if let Some(min) = criteria.orbit_rate_min {
        let (lo, hi) = wilson(orbit, n);
        let rate = if n > 0 { orbit as f64 / n as f64 } else { 0.0 };
        crit.push(CriterionResult {
            name: "orbit_rate_min",
            required: format!(">= {min}"),
            measured: format!("{rate:.4} ({orbit} of {n}; Wilson 95 % [{lo:.4}, {hi:.4}])"),
            met: n > 0 && rate >= min,
        });
    }
    if let Some(max) = criteria.loss_of_control_max {
        crit.push(CriterionResult {
            name: "loss_of_control_max",
            required: format!("<= {max}"),
            measured: loc.to_string(),
            met: loc <= max,
        });
    }
    let passed = missing.is_empty() && crit.iter().all(|c| c.met);
    let metrics = METRICS
        .iter()
        .filter_map(|(name, _, get)| {
            let v: Vec<f64> = results
                .iter()
                .filter_map(|r| get(&r.metrics))
                .filter(|x| x.is_finite())
                .collect();
            stats(&v).map(|s| (name.to_string(), s))
        })
        .collect();
    let mut envelope_failures = BTreeMap::new();
    for r in results {
        for id in &r.envelope_failed {
            *envelope_failures.entry(id.clone()).or_insert(0u64) += 1;
        }
    }
    // Inputs in the order the spec draws them (the first result's order).
    let keys: Vec<String> = results
        .first()
        .map(|r| r.inputs.iter().map(|i| i.key.clone()).collect())
        .unwrap_or_default();
    let mut sensitivity = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        for (name, _, get) in METRICS.iter() {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for r in results {
                if let (Some(a), Some(b)) =
                    (r.inputs.get(k).and_then(|i| i.number()), get(&r.metrics))
                {
                    if a.is_finite() && b.is_finite() {
                        x.push(a);
                        y.push(b);
                    }
                }
            }
            if let Some((r, slope, intercept)) = fit(&x, &y) {
                sensitivity.push(Sensitivity {
                    input: key.clone(),
                    metric: name.to_string(),
                    n: x.len(),
                    r,
                    slope,
                    intercept,
                });
            }
        }
    }
    let failing_flights = results
        .iter()
        .filter(|r| r.outcome != "orbit")
        .map(|r| FailingFlight {
            index: r.index,
            outcome: r.outcome.clone(),
            error: r.error.clone(),
            inputs: r
                .inputs
                .iter()
                .map(|i| (i.key.clone(), i.value.clone()))
                .collect(),
            refly: r.refly.clone(),
        })
        .collect();
    Report {
        base: base.to_string(),
        master_seed,
        flights_planned: planned.len() as u64,
        flights_reported: n,
        missing,
        outcomes,
        criteria: crit,
        passed,
        metrics,
        envelope_failures,
        sensitivity,
        failing_flights,
    }
}

/// How many failing flights `campaign.md` lists (campaign.json lists them all).
const MD_FAILING_MAX: usize = 50;

/// `campaign.md`.
pub fn markdown(rep: &Report) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "# Campaign report\n");
    let _ = writeln!(
        s,
        "Base config `{}`, master seed {}: {} of {} planned flights reported{}.\n",
        rep.base,
        rep.master_seed,
        rep.flights_reported,
        rep.flights_planned,
        if rep.missing.is_empty() {
            String::new()
        } else {
            format!(
                " ({} missing: {:?})",
                rep.missing.len(),
                first(&rep.missing, 20)
            )
        }
    );
    let _ = writeln!(
        s,
        "**{}**\n",
        if rep.passed { "PASSED" } else { "NOT PASSED" }
    );
    let _ = writeln!(
        s,
        "## Outcomes\n\n| outcome | flights | rate | Wilson 95 % |\n|---|---|---|---|"
    );
    for o in OUTCOMES {
        if let Some(c) = rep.outcomes.get(o) {
            let _ = writeln!(
                s,
                "| {o} | {} | {:.4} | [{:.4}, {:.4}] |",
                c.count, c.rate, c.wilson95.0, c.wilson95.1
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Criteria\n\n| criterion | required | measured | met |\n|---|---|---|---|"
    );
    for c in &rep.criteria {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            c.name,
            c.required,
            c.measured,
            if c.met { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(
        s,
        "\n## Figures\n\n| figure | n | mean | sd | min | p1 | p5 | p50 | p95 | p99 | max | mean - 3 sd | mean + 3 sd |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (name, unit, _) in METRICS.iter() {
        if let Some(m) = rep.metrics.get(*name) {
            let _ = writeln!(
                s,
                "| {name} ({unit}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                m.n,
                g(m.mean),
                g(m.sd),
                g(m.min),
                g(m.p1),
                g(m.p5),
                g(m.p50),
                g(m.p95),
                g(m.p99),
                g(m.max),
                g(m.minus_3sigma),
                g(m.plus_3sigma)
            );
        }
    }
    let _ = writeln!(s, "\n## Envelope rows failed (docs/seed.md)\n");
    if rep.envelope_failures.is_empty() {
        let _ = writeln!(s, "None: every reported flight met every envelope row.");
    } else {
        let _ = writeln!(s, "| row | flights |\n|---|---|");
        for (id, k) in &rep.envelope_failures {
            let _ = writeln!(s, "| {id} | {k} |");
        }
    }
    let _ = writeln!(
        s,
        "\n## Sensitivity (correlation and linear fit of each figure on each dispersed input; |r| >= 0.3)\n"
    );
    let strong: Vec<&Sensitivity> = rep
        .sensitivity
        .iter()
        .filter(|x| x.r.abs() >= 0.3)
        .collect();
    if strong.is_empty() {
        let _ = writeln!(
            s,
            "No figure correlates with any input at |r| >= 0.3 (campaign.json lists every pair)."
        );
    } else {
        let _ = writeln!(
            s,
            "| input | figure | n | r | slope | intercept |\n|---|---|---|---|---|---|"
        );
        for x in strong {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {:.3} | {} | {} |",
                x.input,
                x.metric,
                x.n,
                x.r,
                g(x.slope),
                g(x.intercept)
            );
        }
    }
    let _ = writeln!(s, "\n## Flights not reaching orbit\n");
    if rep.failing_flights.is_empty() {
        let _ = writeln!(s, "None.");
    } else {
        let _ = writeln!(
            s,
            "Re-fly one from the campaign directory with its command.\n\n| flight | outcome | re-fly | why |\n|---|---|---|---|"
        );
        for f in rep.failing_flights.iter().take(MD_FAILING_MAX) {
            let _ = writeln!(
                s,
                "| {} | {} | `{}` | {} |",
                f.index,
                f.outcome,
                f.refly,
                f.error.as_deref().unwrap_or("").replace('|', "/")
            );
        }
        if rep.failing_flights.len() > MD_FAILING_MAX {
            let _ = writeln!(
                s,
                "\n{} more in campaign.json.",
                rep.failing_flights.len() - MD_FAILING_MAX
            );
        }
    }
    s
}

fn first(v: &[u64], n: usize) -> &[u64] {
    &v[..v.len().min(n)]
}

/// A figure with 5 significant digits.
fn g(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let digits = (4 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// Writes campaign.json, campaign.md and the figures into `dir`.
pub fn write(dir: &Path, rep: &Report, results: &[FlightResult]) -> Result<(), CampaignError> {
    let json_path = dir.join("campaign.json");
    let text = serde_json::to_string_pretty(rep).map_err(|source| CampaignError::Json {
        path: json_path.clone(),
        source,
    })?;
    super::exec::write_atomic(&json_path, &(text + "\n"))?;
    super::exec::write_atomic(&dir.join("campaign.md"), &markdown(rep))?;
    let fig = dir.join("figures");
    std::fs::create_dir_all(&fig).map_err(|source| PlotError::Dir {
        path: fig.clone(),
        source,
    })?;
    scatter(results, &fig.join("perigee_apogee.png"))?;
    for (name, unit, get) in [METRICS[0], METRICS[2], METRICS[3], METRICS[8]] {
        let v: Vec<f64> = results
            .iter()
            .filter_map(|r| get(&r.metrics))
            .filter(|x| x.is_finite())
            .collect();
        histogram(&v, name, unit, &fig.join(format!("hist_{name}.png")))?;
    }
    Ok(())
}

fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6 * lo.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn scatter(results: &[FlightResult], path: &Path) -> Result<(), PlotError> {
    let err = |source| PlotError::Draw {
        path: path.to_path_buf(),
        source,
    };
    let pts: Vec<(f64, f64)> = results
        .iter()
        .filter_map(|r| Some((r.metrics.perigee_km?, r.metrics.apogee_km?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let root = BitMapBackend::new(path, (1000, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1) = span(pts.iter().map(|p| p.0));
    let (y0, y1) = span(pts.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .caption(
            format!("Perigee vs apogee at cutoff, {} flights", pts.len()),
            ("sans-serif", 24),
        )
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    draw_axes(&mut chart, "perigee (km)", "apogee (km)", 16).map_err(err)?;
    chart
        .draw_series(
            pts.iter()
                .map(|p| Circle::new(*p, 3, RGBColor(40, 90, 170).filled())),
        )
        .map_err(err)?;
    root.present().map_err(err)
}

fn histogram(v: &[f64], name: &str, unit: &str, path: &Path) -> Result<(), PlotError> {
    let err = |source| PlotError::Draw {
        path: path.to_path_buf(),
        source,
    };
    const BINS: usize = 40;
    let (lo, hi) = span(v.iter().copied());
    let w = (hi - lo) / BINS as f64;
    let mut counts = [0u64; BINS];
    for x in v {
        counts[(((x - lo) / w) as usize).min(BINS - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let caption = match stats(v) {
        Some(s) => format!(
            "{name}: {} flights, mean {} sd {} [{}, {}]",
            s.n,
            g(s.mean),
            g(s.sd),
            g(s.min),
            g(s.max)
        ),
        None => format!("{name}: no flight has it"),
    };
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .caption(caption, ("sans-serif", 22))
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(lo..hi, 0.0..top * 1.1)
        .map_err(err)?;
    draw_axes(&mut chart, &format!("{name} ({unit})"), "flights", 16).map_err(err)?;
    chart
        .draw_series(
            counts
                .iter()
                .enumerate()
                .filter(|(_, c)| **c > 0)
                .map(|(i, &c)| {
                    let x = lo + i as f64 * w;
                    Rectangle::new(
                        [(x, 0.0), (x + w, c as f64)],
                        RGBColor(40, 90, 170).filled(),
                    )
                }),
        )
        .map_err(err)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_published_interval() {
        // Wilson (1927) / Newcombe (1998) table: 81 of 263 -> [0.2553, 0.3662].
        let (lo, hi) = wilson(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        // All successes: the upper bound is 1 and the lower one below it.
        let (lo, hi) = wilson(50, 50);
        assert_eq!(hi, 1.0);
        assert!((lo - 0.9287).abs() < 5e-4, "{lo}");
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }

    #[test]
    fn stats_and_fit_are_the_textbook_figures() {
        let s = stats(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!((s.n, s.mean, s.min, s.p50, s.max), (5, 3.0, 1.0, 3.0, 5.0));
        assert!((s.sd - 2.5f64.sqrt()).abs() < 1e-12);
        assert!((s.plus_3sigma - (3.0 + 3.0 * 2.5f64.sqrt())).abs() < 1e-12);
        let (r, slope, icpt) = fit(&[1.0, 2.0, 3.0, 4.0], &[3.0, 5.0, 7.0, 9.0]).unwrap();
        assert!(
            (r - 1.0).abs() < 1e-12 && (slope - 2.0).abs() < 1e-12 && (icpt - 1.0).abs() < 1e-12
        );
        let (r, ..) = fit(&[1.0, 2.0, 3.0], &[3.0, 1.0, 2.0]).unwrap();
        assert!((r + 0.5).abs() < 1e-12, "{r}");
        assert!(fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_none());
        assert!(fit(&[1.0, 2.0], &[1.0, 2.0]).is_none());
    }

    fn result(index: u64, outcome: &str, perigee: Option<f64>, x: f64) -> FlightResult {
        FlightResult {
            index,
            inputs: vec![super::super::result::Input {
                key: "plant.dispersions.thrust_scale[2]".into(),
                value: toml::Value::Float(x),
            }],
            outcome: outcome.into(),
            exit_code: Some(0),
            metrics: super::super::result::Metrics {
                perigee_km: perigee,
                ..Default::default()
            },
            envelope_failed: if outcome == "orbit" {
                vec![]
            } else {
                vec!["beta".into()]
            },
            error: None,
            refly: super::super::exec::refly_command(index),
            wall_time_s: 1.0,
        }
    }

    #[test]
    fn the_report_counts_outcomes_checks_criteria_and_lists_what_failed() {
        let results = vec![
            result(0, "orbit", Some(250.0), 1.0),
            result(1, "orbit", Some(260.0), 1.01),
            result(2, "suborbital", Some(20.0), 0.99),
            result(4, "orbit", Some(255.0), 1.005),
        ];
        let criteria = Criteria {
            orbit_rate_min: Some(0.7),
            loss_of_control_max: Some(0),
            failed_runs_max: 0,
        };
        let rep = build("b.toml", 7, &[0, 1, 2, 3, 4], &results, &criteria);
        assert_eq!(rep.missing, vec![3]);
        assert!(!rep.passed, "a missing flight never passes");
        assert_eq!(rep.outcomes["orbit"].count, 3);
        assert_eq!(rep.outcomes["suborbital"].count, 1);
        assert_eq!(rep.outcomes["loss_of_control"].count, 0);
        assert!(rep.criteria.iter().all(|c| c.met), "{:?}", rep.criteria);
        assert_eq!(rep.metrics["perigee_km"].n, 4);
        assert_eq!(rep.envelope_failures["beta"], 1);
        assert_eq!(rep.failing_flights.len(), 1);
        assert_eq!(
            rep.failing_flights[0].refly,
            "zulu fly flights/000002/flight.toml --out refly/000002"
        );
        let s = &rep.sensitivity[0];
        assert_eq!(
            (s.input.as_str(), s.metric.as_str(), s.n),
            ("plant.dispersions.thrust_scale[2]", "perigee_km", 4)
        );
        assert!(s.r > 0.8, "{s:?}");
        let strict = Criteria {
            orbit_rate_min: Some(0.9),
            ..criteria
        };
        let rep = build("b.toml", 7, &[0, 1, 2, 4], &results, &strict);
        assert!(!rep.passed);
        let md = markdown(&rep);
        assert!(
            md.contains("| orbit_rate_min | >= 0.9 | 0.7500 (3 of 4"),
            "{md}"
        );
        assert!(
            md.contains("`zulu fly flights/000002/flight.toml --out refly/000002`"),
            "{md}"
        );
    }
}
