//! The flight envelope of `docs/seed.md` ("The envelope a full flight must
//! meet"), evaluated on one run's outputs. Each table row becomes one or more [`EnvelopeRow`]s
//! with the measured value, so a test can assert each and print the value when it fails.
//!
//! The bounds are the table's nominal +/- tolerance, unchanged; the seed's figures they come
//! from are cited per row (seed section 3.2, Figs. 3.21-3.31, lines ~1300-1380).

use std::path::Path;

use super::flight_table::FlightTable;
use crate::record_csv::FSW_RECORD_STEM;
use crate::table::Table;

pub use crate::error::EnvelopeError;
use crate::error::FlightTableError;

/// One checked quantity of the envelope.
#[derive(Debug, Clone, serde::Serialize)]
pub struct EnvelopeRow {
    /// Short stable id (the test name uses it).
    pub id: &'static str,
    /// What is measured, with its unit.
    pub quantity: &'static str,
    /// The seed's value as the table states it.
    pub nominal: &'static str,
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

impl EnvelopeRow {
    pub fn passed(&self) -> bool {
        self.value >= self.lo && self.value <= self.hi
    }

    /// `quantity = value (allowed [lo, hi], seed: nominal)`.
    pub fn describe(&self) -> String {
        format!(
            "{} = {:.3} (allowed [{}, {}], seed: {}) {}",
            self.quantity,
            self.value,
            self.lo,
            self.hi,
            self.nominal,
            if self.passed() { "ok" } else { "OUTSIDE" }
        )
    }
}

/// Ignition of the stage-1 engines: 5 s of ballistic drift after release (seed section 1.1).
const IGNITION_S: f64 = 5.0;
/// Gimbal mount bias in pitch (seed section 3.1, Fig. 3.27 text): 0.7 deg.
const MOUNT_DEG: f64 = 0.7;

fn max_over(v: &[f64], r: std::ops::Range<usize>) -> (f64, usize) {
    r.fold((f64::NEG_INFINITY, 0), |(m, im), i| {
        if v[i] > m {
            (v[i], i)
        } else {
            (m, im)
        }
    })
}

fn min_over(v: &[f64], r: std::ops::Range<usize>) -> f64 {
    r.map(|i| v[i]).fold(f64::INFINITY, f64::min)
}

/// Evaluates every envelope row on the run in `dir` (`flight.csv`, `fsw_record.csv`,
/// `summary.json`).
pub fn evaluate(dir: &Path) -> Result<Vec<EnvelopeRow>, EnvelopeError> {
    evaluate_flight(dir, &FlightTable::read(&dir.join("flight.csv"))?, None)
}

/// [`evaluate`] with the run's `flight.csv` already read (`ft`), and its `fsw_record` too
/// when the caller has it (`fsw`: the table the conversion kept), else read from `dir`;
/// reads `summary.json` from `dir`.
pub fn evaluate_flight(
    dir: &Path,
    ft: &FlightTable,
    fsw: Option<&Table>,
) -> Result<Vec<EnvelopeRow>, EnvelopeError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|source| EnvelopeError::SummaryRead { path, source })?;
    let summary: serde_json::Value =
        serde_json::from_str(&text).map_err(EnvelopeError::SummaryJson)?;
    match fsw {
        Some(fsw) => evaluate_tables(ft, fsw, &summary),
        None => {
            let fsw = Table::read(&dir.join(format!("{FSW_RECORD_STEM}.csv")))?;
            evaluate_tables(ft, &fsw, &summary)
        }
    }
}

/// [`evaluate`] on tables already read.
pub fn evaluate_tables(
    ft: &FlightTable,
    fsw: &Table,
    summary: &serde_json::Value,
) -> Result<Vec<EnvelopeRow>, EnvelopeError> {
    let num = |k: &str| summary[k].as_f64().unwrap_or(f64::NAN);
    let t = ft.col("t_s")?;
    let end = *t.last().ok_or(FlightTableError::NoRows)?;
    let t_ins = summary["insertion_time_s"].as_f64().unwrap_or(end);
    let (qbar, qa) = (ft.col("qbar_psf")?, ft.col("qalpha_psf_deg")?);
    let (alpha, beta, gamma, theta, heading) = (
        ft.col("alpha_deg")?,
        ft.col("beta_deg")?,
        ft.col("gamma_deg")?,
        ft.col("theta_deg")?,
        ft.col("heading_deg")?,
    );
    let powered_pitch_up = ft.window(IGNITION_S + 1e-9, 30.0)?;
    let flight = ft.window(0.0, t_ins)?;
    let after_ignition = ft.window(IGNITION_S, t_ins)?;
    let (gamma_peak, i_gamma_peak) = max_over(gamma, after_ignition.clone());
    let (maxq, i_maxq) = max_over(qbar, flight.clone());
    let beta_abs: Vec<f64> = beta.iter().map(|b| b.abs()).collect();
    let (beta_max, _) = max_over(&beta_abs, flight.clone());

    // Gimbals of the engines that fire: stage-1 slots are meaningless once jettisoned
    // (seed Fig. 3.27 text), slot 2 only means something while engine 3 burns.
    let dt = if t.len() > 1 { t[1] - t[0] } else { 0.01 };
    let (mut excursion, mut rate) = (0.0f64, 0.0f64);
    for slot in 1..=3 {
        let thrust = ft.col(&format!("thrust{slot}_lbf"))?;
        let dy = ft.col(&format!("dy{slot}_deg"))?;
        let dz = ft.col(&format!("dz{slot}_deg"))?;
        for i in flight.clone() {
            if thrust[i] <= 0.0 {
                continue;
            }
            excursion = excursion.max((dy[i] - MOUNT_DEG).abs()).max(dz[i].abs());
            if i > 0 && thrust[i - 1] > 0.0 {
                rate = rate
                    .max(((dy[i] - dy[i - 1]) / dt).abs())
                    .max(((dz[i] - dz[i - 1]) / dt).abs());
            }
        }
    }

    // The heading command: when it first leaves its initial value (the 2 deg maneuver).
    let (cstamp_s, cstamp_ns, chead) = (
        fsw.col("telemetry.stamp.sec")?,
        fsw.col("telemetry.stamp.nanosec")?,
        fsw.col("telemetry.heading_cmd_rad")?,
    );
    let head0 = fsw.rows.first().map(|r| r[chead]).unwrap_or(f64::NAN);
    let heading_cmd_start = fsw
        .rows
        .iter()
        .find(|r| (r[chead] - head0).abs() > 1e-9)
        .map(|r| r[cstamp_s] + r[cstamp_ns] * 1e-9)
        .unwrap_or(f64::NAN);
    let i_ins = ft.row_at(t_ins)?;

    let row = |id, quantity, nominal, value, lo, hi| EnvelopeRow {
        id,
        quantity,
        nominal,
        value,
        lo,
        hi,
    };
    Ok(vec![
        // Seed section 1.1 / Fig. 3.28: release at qbar ~48 psf.
        row(
            "qbar_at_release",
            "qbar at release (psf)",
            "48",
            qbar[0],
            45.0,
            51.0,
        ),
        // Fig. 3.21: gamma drops from 45 to ~24 deg in the 5 s drift (its minimum, 24.8).
        row(
            "gamma_min_4_8s",
            "gamma minimum in 4-8 s (deg)",
            "24.8",
            min_over(gamma, ft.window(4.0, 8.0)?),
            23.3,
            26.3,
        ),
        row(
            "alpha_at_ignition",
            "alpha at ignition, 5 s (deg)",
            "24",
            ft.at("alpha_deg", IGNITION_S)?,
            21.0,
            27.0,
        ),
        // Fig. 3.22: pitch to "almost 90 deg" right after ignition; Fig. 3.21 alpha peak.
        row(
            "theta_peak",
            "theta peak after ignition, 5-30 s (deg)",
            "86 (+4 -3)",
            max_over(theta, powered_pitch_up.clone()).0,
            83.0,
            90.0,
        ),
        row(
            "alpha_peak",
            "alpha peak after ignition, 5-30 s (deg)",
            "58",
            max_over(alpha, powered_pitch_up.clone()).0,
            52.0,
            64.0,
        ),
        // Fig. 3.21: gamma peaks at 59 deg, then decreases monotonically.
        row(
            "gamma_peak",
            "peak gamma after ignition (deg)",
            "59",
            gamma_peak,
            57.0,
            61.0,
        ),
        row(
            "gamma_peak_time",
            "time of the gamma peak (s)",
            "20-30",
            t[i_gamma_peak],
            20.0,
            30.0,
        ),
        // The T30 flight condition (seed lines 758-789 and section 1.1).
        row(
            "h_at_30s",
            "altitude at 30 s (kft)",
            "58",
            ft.at("alt_ft", 30.0)? / 1000.0,
            56.0,
            60.0,
        ),
        row(
            "v_at_30s",
            "speed at 30 s (ft/s)",
            "1270",
            ft.at("vel_ft_s", 30.0)?,
            1210.0,
            1330.0,
        ),
        row(
            "qbar_at_30s",
            "qbar at 30 s (psf)",
            "212",
            ft.at("qbar_psf", 30.0)?,
            192.0,
            232.0,
        ),
        row(
            "gamma_at_30s",
            "gamma at 30 s (deg)",
            "57.9",
            ft.at("gamma_deg", 30.0)?,
            54.9,
            60.9,
        ),
        // Fig. 3.28: MaxQ 240 psf at 40 s (the table's reconciled 232 +/- 15, 35-41 s).
        row("maxq", "MaxQ (psf)", "232", maxq, 217.0, 247.0),
        row(
            "maxq_time",
            "time of MaxQ (s)",
            "35-41",
            t[i_maxq],
            35.0,
            41.0,
        ),
        row(
            "alpha_at_maxq",
            "|alpha| at MaxQ (deg)",
            "0",
            alpha[i_maxq].abs(),
            0.0,
            1.5,
        ),
        // Fig. 3.28: Q-alpha 2600 psf-deg during the pitch maneuver, < 3500 always.
        row(
            "qalpha_peak_pitch_up",
            "peak Q-alpha during the pitch-up, 5-35 s (psf deg)",
            "2600",
            max_over(qa, ft.window(IGNITION_S, 35.0)?).0,
            2200.0,
            3000.0,
        ),
        row(
            "qalpha_max_flight",
            "largest Q-alpha of the flight (psf deg)",
            "< 3500",
            max_over(qa, flight.clone()).0,
            0.0,
            3500.0 - 1e-9,
        ),
        // Stage-1 separation at 91.2 s (Fig. 3.23).
        row(
            "h_at_91s",
            "altitude at 91.2 s (kft)",
            "180",
            ft.at("alt_ft", 91.2)? / 1000.0,
            170.0,
            190.0,
        ),
        row(
            "h_at_170s",
            "altitude at the end of stage 2, 170 s (kft)",
            "450",
            ft.at("alt_ft", 170.0)? / 1000.0,
            425.0,
            475.0,
        ),
        row(
            "v_at_170s",
            "speed at the end of stage 2, 170 s (ft/s)",
            "13000",
            ft.at("vel_ft_s", 170.0)?,
            12500.0,
            13500.0,
        ),
        // Fig. 3.23: insertion at ~315 s, 840 kft, gamma -> 0 (Fig. 3.21).
        row(
            "insertion_time",
            "insertion (cutoff) time (s)",
            "315",
            num("insertion_time_s"),
            314.0,
            316.0,
        ),
        row(
            "insertion_alt",
            "altitude at insertion (kft)",
            "840",
            num("insertion_alt_ft") / 1000.0,
            815.0,
            865.0,
        ),
        row(
            "insertion_gamma",
            "|gamma| at insertion (deg)",
            "0",
            num("insertion_gamma_deg").abs(),
            0.0,
            0.3,
        ),
        row(
            "perigee",
            "perigee from the inertial state at insertion (km)",
            ">= 150",
            num("perigee_km"),
            150.0,
            f64::INFINITY,
        ),
        row(
            "apogee",
            "apogee from the inertial state at insertion (km)",
            "<= 350",
            num("apogee_km"),
            f64::NEG_INFINITY,
            350.0,
        ),
        // Fig. 3.21: sideslip "very close to zero".
        row(
            "beta_max",
            "max |beta|, release to insertion (deg)",
            "0",
            beta_max,
            0.0,
            1.0 - 1e-9,
        ),
        // Fig. 3.29: 2 deg change of flight direction commanded at 40 s.
        row(
            "heading_change",
            "heading at insertion minus heading at release (deg)",
            "2.0",
            heading[i_ins] - heading[0],
            1.8,
            2.2,
        ),
        row(
            "heading_cmd_start",
            "time the heading command starts to move (s)",
            "40",
            heading_cmd_start,
            39.995,
            40.05,
        ),
        // Fig. 3.27: pitch gimbals begin at their 0.7 deg mount.
        row(
            "gimbal_mount_at_release",
            "engine-1 pitch gimbal at release (deg)",
            "0.7",
            ft.col("dy1_deg")?[0],
            0.65,
            0.75,
        ),
        row(
            "gimbal_excursion",
            "largest gimbal deflection from the mount, firing engines (deg)",
            "within +/- 5",
            excursion,
            0.0,
            5.0,
        ),
        row(
            "gimbal_rate",
            "largest gimbal rate, firing engines (deg/s)",
            "<= 25",
            rate,
            0.0,
            // The servo's rate limit is exactly 25 deg/s; a 1e-9 relative margin absorbs the
            // rounding of the 100 Hz finite difference (25.000000000000043 when limited).
            25.0 * (1.0 + 1e-9),
        ),
    ])
}

/// `envelope.json`: every row with its bounds, value and verdict (what a campaign counts).
pub fn json(rows: &[EnvelopeRow]) -> String {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "id": r.id, "quantity": r.quantity, "nominal": r.nominal,
                "value": r.value, "lo": r.lo, "hi": r.hi, "passed": r.passed(),
            })
        })
        .collect();
    serde_json::to_string_pretty(&rows).unwrap_or_else(|_| "[]".into()) + "\n"
}

/// The rows as a Markdown table (for reports and `envelope.md`).
pub fn markdown(rows: &[EnvelopeRow]) -> String {
    let mut s = String::from(
        "| id | quantity | seed | measured | allowed | result |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | [{}, {}] | {} |\n",
            r.id,
            r.quantity.replace('|', "\\|"),
            r.nominal,
            r.value,
            r.lo,
            r.hi,
            if r.passed() { "pass" } else { "FAIL" }
        ));
    }
    s
}
