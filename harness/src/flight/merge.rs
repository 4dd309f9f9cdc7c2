//! After a run: the processes' records merged by `seq` into `flight.csv` (one row per FSW
//! cycle, issue 5's columns) and `summary.json`.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;
use zulu_msgs::FlightPhase;

use super::orbit::{elements, OrbitElements};
use crate::record_csv::{FSW_RECORD_STEM, PLANT_TRUTH_STEM};
use crate::table::Table;

/// The columns of `flight.csv`, in order, named exactly as issue 5 lists them.
pub const FLIGHT_COLUMNS: [&str; 44] = [
    "t_s",
    "phase",
    "alt_ft",
    "vel_ft_s",
    "vel_inertial_ft_s",
    "mach",
    "qbar_psf",
    "qalpha_psf_deg",
    "alpha_deg",
    "beta_deg",
    "gamma_deg",
    "heading_deg",
    "phi_deg",
    "theta_deg",
    "psi_deg",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "lat_deg",
    "lon_deg",
    "downrange_nmi",
    "crossrange_nmi",
    "mass_slug",
    "xcg_ft",
    "ixx_slug_ft2",
    "iyy_slug_ft2",
    "izz_slug_ft2",
    "thrust1_lbf",
    "thrust2_lbf",
    "thrust3_lbf",
    "dy1_deg",
    "dz1_deg",
    "dy2_deg",
    "dz2_deg",
    "dy3_deg",
    "dz3_deg",
    "rcs1_lbf",
    "rcs2_lbf",
    "alpha_est_deg",
    "beta_est_deg",
    "accel_x_ft_s2",
    "accel_y_ft_s2",
    "accel_z_ft_s2",
    "safe_mode",
];

/// (flight.csv column, source column in plant_truth.csv, is in rad and shown in deg), for
/// the columns between `phase` and `alpha_est_deg`.
const TRUTH_HEAD: [(&str, &str, bool); 36] = [
    ("alt_ft", "alt_ft", false),
    ("vel_ft_s", "vel_ft_s", false),
    ("vel_inertial_ft_s", "vel_inertial_ft_s", false),
    ("mach", "mach", false),
    ("qbar_psf", "qbar_psf", false),
    ("qalpha_psf_deg", "qalpha_psf_deg", false),
    ("alpha_deg", "alpha_rad", true),
    ("beta_deg", "beta_rad", true),
    ("gamma_deg", "gamma_rad", true),
    ("heading_deg", "heading_rad", true),
    ("phi_deg", "euler_rad.0", true),
    ("theta_deg", "euler_rad.1", true),
    ("psi_deg", "euler_rad.2", true),
    ("p_deg_s", "omega_body_rad_s.0", true),
    ("q_deg_s", "omega_body_rad_s.1", true),
    ("r_deg_s", "omega_body_rad_s.2", true),
    ("lat_deg", "lat_rad", true),
    ("lon_deg", "lon_rad", true),
    ("downrange_nmi", "downrange_nmi", false),
    ("crossrange_nmi", "crossrange_nmi", false),
    ("mass_slug", "mass_slug", false),
    ("xcg_ft", "cg_ft.0", false),
    ("ixx_slug_ft2", "inertia_slug_ft2.0", false),
    ("iyy_slug_ft2", "inertia_slug_ft2.1", false),
    ("izz_slug_ft2", "inertia_slug_ft2.2", false),
    ("thrust1_lbf", "thrust_lbf.0", false),
    ("thrust2_lbf", "thrust_lbf.1", false),
    ("thrust3_lbf", "thrust_lbf.2", false),
    ("dy1_deg", "gimbal_pitch_rad.0", true),
    ("dz1_deg", "gimbal_yaw_rad.0", true),
    ("dy2_deg", "gimbal_pitch_rad.1", true),
    ("dz2_deg", "gimbal_yaw_rad.1", true),
    ("dy3_deg", "gimbal_pitch_rad.2", true),
    ("dz3_deg", "gimbal_yaw_rad.2", true),
    ("rcs1_lbf", "rcs_lbf.0", false),
    ("rcs2_lbf", "rcs_lbf.1", false),
];

/// The columns after `beta_est_deg`.
const TRUTH_TAIL: [(&str, &str, bool); 3] = [
    ("accel_x_ft_s2", "accel_ft_s2.0", false),
    ("accel_y_ft_s2", "accel_ft_s2.1", false),
    ("accel_z_ft_s2", "accel_ft_s2.2", false),
];

/// What the merge found, for the summary and the launcher's verdict.
#[derive(Debug, Clone)]
pub struct FlightFacts {
    pub rows: usize,
    pub insertion: Option<Insertion>,
    pub maxq_psf: f64,
    pub maxq_time_s: f64,
    pub max_qalpha_psf_deg: f64,
    pub fsw_rejected_frames: u64,
    pub safe_mode_cycles: u64,
    /// Of those, cycles in a safe mode the ground commanded and held (`[ros2] ground_commands`).
    pub ground_safe_mode_cycles: u64,
    pub final_t_s: f64,
    pub final_alt_ft: f64,
    pub final_phase: String,
    /// The first FSW answer without a truth row (the plant's record ended early).
    pub truncated_at_seq: Option<u64>,
}

#[derive(Debug, Clone)]
pub struct Insertion {
    pub time_s: f64,
    pub alt_ft: f64,
    pub gamma_deg: f64,
    pub inertial_speed_ft_s: f64,
    pub orbit: OrbitElements,
}

/// `v` in shortest round-trip form (zmij, as the record rows; several times faster than
/// `{:?}`, and `flight.csv` has 43 floats a row).
fn push_f64(out: &mut String, v: f64) {
    out.push_str(zmij::Buffer::new().format(v));
}

/// Writes `flight.csv` into `dir` from `plant_truth.csv` and `fsw_record.csv`.
pub fn merge_flight(dir: &Path) -> Result<FlightFacts, String> {
    let truth = Table::read(&dir.join(format!("{PLANT_TRUTH_STEM}.csv")))?;
    let fsw = Table::read(&dir.join(format!("{FSW_RECORD_STEM}.csv")))?;
    merge_flight_tables(dir, &truth, &fsw)
}

/// As [`merge_flight`], from the `plant_truth` and `fsw_record` tables already in memory
/// (the conversion keeps them: `record_csv::RunTables`); writes `dir/flight.csv`.
pub fn merge_flight_tables(dir: &Path, truth: &Table, fsw: &Table) -> Result<FlightFacts, String> {
    let tseq = truth.col("seq")?;
    let by_seq: std::collections::HashMap<u64, usize> = truth
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| (r[tseq] as u64, i))
        .collect();
    let sources = |list: &[(&str, &str, bool)]| -> Result<Vec<(usize, bool)>, String> {
        list.iter()
            .map(|(_, col, deg)| truth.col(col).map(|c| (c, *deg)))
            .collect()
    };
    let (head, tail) = (sources(&TRUTH_HEAD)?, sources(&TRUTH_TAIL)?);
    let (cseq, cphase, csafe) = (
        fsw.col("command.seq")?,
        fsw.col("telemetry.phase")?,
        fsw.col("telemetry.safe_mode")?,
    );
    let (calpha, cbeta) = (
        fsw.col("telemetry.alpha_est_rad")?,
        fsw.col("telemetry.beta_est_rad")?,
    );
    let ccut = fsw.col("command.cutoff")?;
    let cground_hold = fsw.col("telemetry.ground_safe_hold")?;
    let rejected_cols = [
        "non_finite",
        "out_of_range",
        "duplicate",
        "out_of_order",
        "stale",
    ]
    .map(|c| fsw.col(&format!("telemetry.rejected_{c}")));

    let mut out = String::with_capacity(fsw.rows.len() * 500);
    out.push_str(&FLIGHT_COLUMNS.join(","));
    out.push('\n');
    let mut facts = FlightFacts {
        rows: 0,
        insertion: None,
        maxq_psf: 0.0,
        maxq_time_s: 0.0,
        max_qalpha_psf_deg: 0.0,
        fsw_rejected_frames: 0,
        safe_mode_cycles: 0,
        ground_safe_mode_cycles: 0,
        final_t_s: 0.0,
        final_alt_ft: 0.0,
        final_phase: String::new(),
        truncated_at_seq: None,
    };
    let (csec, cnsec) = (truth.col("stamp.sec")?, truth.col("stamp.nanosec")?);
    let (cq, cqa) = (truth.col("qbar_psf")?, truth.col("qalpha_psf_deg")?);
    let (calt, cgam, cvi) = (
        truth.col("alt_ft")?,
        truth.col("gamma_rad")?,
        truth.col("vel_inertial_ft_s")?,
    );
    let pos: Vec<usize> = (0..3)
        .map(|i| truth.col(&format!("pos_eci_ft.{i}")))
        .collect::<Result<_, _>>()?;
    let vel: Vec<usize> = (0..3)
        .map(|i| truth.col(&format!("vel_eci_ft_s.{i}")))
        .collect::<Result<_, _>>()?;
    for frow in &fsw.rows {
        let seq = frow[cseq] as u64;
        let Some(&ti) = by_seq.get(&seq) else {
            // Only a plant that died before its recorder flushed leaves answers to frames it
            // has no truth for: the merged record ends there.
            facts.truncated_at_seq = Some(seq);
            break;
        };
        let trow = &truth.rows[ti];
        let t = trow[csec] + trow[cnsec] * 1e-9;
        let phase = FlightPhase::from_u8(frow[cphase] as u8)
            .map(|p| p.name())
            .unwrap_or("unknown");
        push_f64(&mut out, t);
        out.push(',');
        out.push_str(phase);
        let cell = |out: &mut String, (c, deg): &(usize, bool)| {
            let v = if *deg {
                trow[*c].to_degrees()
            } else {
                trow[*c]
            };
            out.push(',');
            push_f64(out, v);
        };
        head.iter().for_each(|s| cell(&mut out, s));
        for v in [frow[calpha].to_degrees(), frow[cbeta].to_degrees()] {
            out.push(',');
            push_f64(&mut out, v);
        }
        tail.iter().for_each(|s| cell(&mut out, s));
        let _ = writeln!(out, ",{}", frow[csafe] as u8);
        facts.rows += 1;
        if trow[cq] > facts.maxq_psf {
            facts.maxq_psf = trow[cq];
            facts.maxq_time_s = t;
        }
        facts.max_qalpha_psf_deg = facts.max_qalpha_psf_deg.max(trow[cqa]);
        facts.safe_mode_cycles += (frow[csafe] != 0.0) as u64;
        facts.ground_safe_mode_cycles += (frow[csafe] != 0.0 && frow[cground_hold] != 0.0) as u64;
        if facts.insertion.is_none() && frow[ccut] != 0.0 {
            let p = [trow[pos[0]], trow[pos[1]], trow[pos[2]]];
            let v = [trow[vel[0]], trow[vel[1]], trow[vel[2]]];
            facts.insertion = Some(Insertion {
                time_s: t,
                alt_ft: trow[calt],
                gamma_deg: trow[cgam].to_degrees(),
                inertial_speed_ft_s: trow[cvi],
                orbit: elements(p, v),
            });
        }
        facts.final_t_s = t;
        facts.final_alt_ft = trow[calt];
        facts.final_phase = phase.to_string();
        facts.fsw_rejected_frames = rejected_cols
            .iter()
            .map(|c| c.as_ref().map(|&c| frow[c] as u64).unwrap_or(0))
            .sum();
    }
    std::fs::write(dir.join("flight.csv"), out)
        .map_err(|e| format!("cannot write flight.csv: {e}"))?;
    Ok(facts)
}

/// `summary.json`: issue 5's keys plus the run's bookkeeping.
pub fn summary_json(
    facts: &FlightFacts,
    completed: bool,
    config: serde_json::Value,
    git_commit: &str,
    extra: serde_json::Value,
) -> serde_json::Value {
    let ins = facts.insertion.as_ref();
    json!({
        "completed": completed,
        "insertion_time_s": ins.map(|i| i.time_s),
        "insertion_alt_ft": ins.map(|i| i.alt_ft),
        "insertion_gamma_deg": ins.map(|i| i.gamma_deg),
        "insertion_inertial_speed_ft_s": ins.map(|i| i.inertial_speed_ft_s),
        "perigee_km": ins.map(|i| i.orbit.perigee_km),
        "apogee_km": ins.and_then(|i| i.orbit.apogee_km),
        "inclination_deg": ins.map(|i| i.orbit.inclination_deg),
        "eccentricity": ins.map(|i| i.orbit.eccentricity),
        "maxq_psf": facts.maxq_psf,
        "maxq_time_s": facts.maxq_time_s,
        "max_qalpha_psf_deg": facts.max_qalpha_psf_deg,
        "rejected_frames": extra["plant_rejected_commands"].as_u64().unwrap_or(0) + facts.fsw_rejected_frames,
        "fsw_rejected_frames": facts.fsw_rejected_frames,
        "fsw_safe_mode_cycles": facts.safe_mode_cycles,
        "fsw_ground_safe_mode_cycles": facts.ground_safe_mode_cycles,
        "flight_csv_rows": facts.rows,
        "record_truncated_at_seq": facts.truncated_at_seq,
        "final_t_s": facts.final_t_s,
        "final_alt_ft": facts.final_alt_ft,
        "final_phase": facts.final_phase,
        "run": extra,
        "config": config,
        "git_commit": git_commit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_layout_follows_the_header() {
        let mut names = vec!["t_s", "phase"];
        names.extend(TRUTH_HEAD.iter().map(|c| c.0));
        names.extend(["alpha_est_deg", "beta_est_deg"]);
        names.extend(TRUTH_TAIL.iter().map(|c| c.0));
        names.push("safe_mode");
        assert_eq!(names, FLIGHT_COLUMNS.to_vec());
    }
}
