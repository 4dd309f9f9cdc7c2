//! The golden tier: the nominal run's summary and a time history decimated to 1 s, committed
//! under `tests/golden/`, and the comparison that fails when a change moves the flight by more
//! than the regression tolerances anywhere in flight. Updating the golden is an explicit step
//! (`ZULU_UPDATE_GOLDEN=1`, see `docs/flight_records.md`).

use std::fmt::Write as _;

use super::flight_table::FlightTable;
use crate::error::FlightTableError;
pub use crate::error::GoldenError;

/// The regression tolerances: how far a flight may stray from the golden.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Tolerances {
    /// Altitude, relative to the golden value at the same time.
    pub alt_rel: f64,
    /// Earth-relative and inertial speed, relative.
    pub speed_rel: f64,
    /// Flight-path angle, absolute (deg).
    pub gamma_deg: f64,
    /// Dynamic pressure: the summary's MaxQ, and qbar at every sample, relative to the golden
    /// MaxQ.
    pub maxq_rel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            alt_rel: 0.005,
            speed_rel: 0.002,
            gamma_deg: 0.2,
            maxq_rel: 0.01,
        }
    }
}

/// The columns kept in the golden history (the compared ones first, then context for review).
pub const HISTORY_COLUMNS: [&str; 12] = [
    "t_s",
    "alt_ft",
    "vel_ft_s",
    "vel_inertial_ft_s",
    "gamma_deg",
    "qbar_psf",
    "alpha_deg",
    "beta_deg",
    "theta_deg",
    "heading_deg",
    "mass_slug",
    "downrange_nmi",
];

/// The summary keys kept in the golden summary (physics only: no wall times, no commit).
pub const SUMMARY_KEYS: [&str; 12] = [
    "completed",
    "insertion_time_s",
    "insertion_alt_ft",
    "insertion_gamma_deg",
    "insertion_inertial_speed_ft_s",
    "perigee_km",
    "apogee_km",
    "inclination_deg",
    "maxq_psf",
    "maxq_time_s",
    "max_qalpha_psf_deg",
    "flight_csv_rows",
];

/// `summary.json` reduced to [`SUMMARY_KEYS`].
pub fn golden_summary(summary: &serde_json::Value) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for k in SUMMARY_KEYS {
        m.insert(k.to_string(), summary[k].clone());
    }
    serde_json::Value::Object(m)
}

/// The run's history at whole multiples of `every_s`, as CSV.
pub fn decimate(table: &FlightTable, every_s: f64) -> Result<String, FlightTableError> {
    let cols: Vec<&[f64]> = HISTORY_COLUMNS
        .iter()
        .map(|c| table.col(c))
        .collect::<Result<_, _>>()?;
    let end = table.end_t_s()?;
    let mut out = HISTORY_COLUMNS.join(",");
    out.push('\n');
    let mut k = 0u64;
    while k as f64 * every_s <= end + 1e-9 {
        let i = table.row_at(k as f64 * every_s)?;
        let cells: Vec<String> = cols.iter().map(|c| format!("{:?}", c[i])).collect();
        let _ = writeln!(out, "{}", cells.join(","));
        k += 1;
    }
    Ok(out)
}

/// The largest deviation of one quantity.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Deviation {
    pub quantity: &'static str,
    /// Worst deviation, in the tolerance's unit (fraction, or deg).
    pub worst: f64,
    pub at_t_s: f64,
    pub golden: f64,
    pub run: f64,
    pub tolerance: f64,
}

impl Deviation {
    pub fn passed(&self) -> bool {
        self.worst <= self.tolerance
    }
}

impl std::fmt::Display for Deviation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: worst deviation {:.5} (tolerance {}) at t = {:.1} s: golden {:.4}, this run {:.4}",
            self.quantity, self.worst, self.tolerance, self.at_t_s, self.golden, self.run
        )
    }
}

/// Compares a run (`table`, `summary`) with the golden history and summary; one
/// [`Deviation`] per compared quantity (pass or fail).
pub fn compare(
    golden_history: &str,
    golden_summary: &serde_json::Value,
    table: &FlightTable,
    summary: &serde_json::Value,
    tol: &Tolerances,
) -> Result<Vec<Deviation>, GoldenError> {
    let g = FlightTable::parse(golden_history).map_err(GoldenError::History)?;
    let gmaxq = golden_summary["maxq_psf"]
        .as_f64()
        .ok_or(GoldenError::NoGoldenMaxq)?;
    let run_end = table.end_t_s()?;
    let gt = g.col("t_s").map_err(GoldenError::History)?;
    let golden_end = g.end_t_s().map_err(GoldenError::History)?;
    if run_end + 0.5 < golden_end {
        return Err(GoldenError::RunTooShort {
            run_end_s: run_end,
            golden_end_s: golden_end,
        });
    }
    // (quantity, column, relative?, tolerance, reference for relative: the value or MaxQ)
    let specs: [(&str, &str, Option<f64>, f64); 5] = [
        ("altitude (relative)", "alt_ft", None, tol.alt_rel),
        (
            "earth-relative speed (relative)",
            "vel_ft_s",
            None,
            tol.speed_rel,
        ),
        (
            "inertial speed (relative)",
            "vel_inertial_ft_s",
            None,
            tol.speed_rel,
        ),
        ("gamma (deg)", "gamma_deg", Some(1.0), tol.gamma_deg),
        (
            "qbar (relative to the golden MaxQ)",
            "qbar_psf",
            Some(gmaxq),
            tol.maxq_rel,
        ),
    ];
    let mut out = Vec::new();
    for (quantity, col, reference, tolerance) in specs {
        let (gc, rc) = (g.col(col).map_err(GoldenError::History)?, table.col(col)?);
        let mut worst = Deviation {
            quantity,
            worst: 0.0,
            at_t_s: 0.0,
            // Both have rows (their ends above): the first of each.
            golden: gc[0],
            run: rc[0],
            tolerance,
        };
        for (i, &t) in gt.iter().enumerate() {
            let r = rc[table.row_at(t)?];
            let scale = reference.unwrap_or(gc[i].abs().max(1e-9));
            let d = (r - gc[i]).abs() / scale;
            if d > worst.worst || !d.is_finite() {
                worst = Deviation {
                    quantity,
                    worst: if d.is_finite() { d } else { f64::INFINITY },
                    at_t_s: t,
                    golden: gc[i],
                    run: r,
                    tolerance,
                };
            }
        }
        out.push(worst);
    }
    let rmaxq = summary["maxq_psf"].as_f64().unwrap_or(f64::NAN);
    let d = ((rmaxq - gmaxq) / gmaxq).abs();
    out.push(Deviation {
        quantity: "MaxQ of the summary (relative)",
        worst: if d.is_finite() { d } else { f64::INFINITY },
        at_t_s: summary["maxq_time_s"].as_f64().unwrap_or(f64::NAN),
        golden: gmaxq,
        run: rmaxq,
        tolerance: tol.maxq_rel,
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(alt_scale: f64, gamma_add: f64) -> FlightTable {
        let mut s = String::from(
            "t_s,phase,alt_ft,vel_ft_s,vel_inertial_ft_s,gamma_deg,qbar_psf,alpha_deg,beta_deg,theta_deg,heading_deg,mass_slug,downrange_nmi\n",
        );
        for k in 0..=300 {
            let t = k as f64 * 0.01;
            let _ = writeln!(
                s,
                "{t:?},stage1,{:?},1000.0,1500.0,{:?},{:?},0.0,0.0,0.0,0.0,1.0,0.0",
                (40000.0 + 100.0 * t) * alt_scale,
                45.0 + gamma_add,
                200.0 + t
            );
        }
        FlightTable::parse(&s).unwrap()
    }

    #[test]
    fn detects_each_tolerance() {
        let base = table(1.0, 0.0);
        let hist = decimate(&base, 1.0).unwrap();
        assert_eq!(hist.lines().count(), 1 + 4, "0, 1, 2, 3 s");
        let sum = serde_json::json!({"maxq_psf": 203.0, "maxq_time_s": 3.0});
        let tol = Tolerances::default();
        let same = compare(&hist, &sum, &base, &sum, &tol).unwrap();
        assert!(same.iter().all(Deviation::passed), "{same:?}");
        let higher = compare(&hist, &sum, &table(1.006, 0.0), &sum, &tol).unwrap();
        assert!(!higher[0].passed() && higher[1..].iter().all(Deviation::passed));
        let steeper = compare(&hist, &sum, &table(1.0, 0.25), &sum, &tol).unwrap();
        assert!(!steeper[3].passed(), "{}", steeper[3]);
        let q = serde_json::json!({"maxq_psf": 206.0, "maxq_time_s": 3.0});
        assert!(!compare(&hist, &sum, &base, &q, &tol).unwrap()[5].passed());
    }
}
