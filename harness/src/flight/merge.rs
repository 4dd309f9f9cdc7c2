//! After a run: the processes' records merged by `seq` into `flight.csv` (one row per FSW
//! cycle, the regression columns) and `summary.json`.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;
use zulu_msgs::FlightPhase;

use super::orbit::{elements, OrbitElements};
use crate::record_csv::{FSW_RECORD_STEM, PLANT_TRUTH_STEM};
use crate::table::{Table, TableError};

pub use crate::error::MergeError;

/// The columns of `flight.csv`, in order, named as the regression tests and plots read them.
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
    /// Entries into safe mode, whatever their cause (bad frames, a lost peer, the ground):
    /// recorded cycles in safe mode after one that was not (or as the first).
    pub safe_mode_entries: u64,
    /// Of those, cycles in a safe mode the ground commanded and held (`[ros2] ground_commands`).
    pub ground_safe_mode_cycles: u64,
    pub final_t_s: f64,
    pub final_alt_ft: f64,
    pub final_phase: String,
    /// The records that do not pair up, by side: a failed run when any (the merge still
    /// writes every row that does pair, in order, and never stops at the first mismatch).
    pub mismatches: Mismatches,
    /// The FSW's rejection counters of its last record row, by name (`frames_non_finite`,
    /// `ground_commands_stale`, ...): cumulative, so the last row holds the flight's.
    pub fsw_rejections: Vec<(String, u64)>,
}

/// How the FSW's and the plant's records failed to pair up by `seq` (exact, `u64`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Mismatches {
    /// FSW answers to a frame it accepted with no `plant_truth` row of that seq (the plant's
    /// record lost rows, or the frame was not the plant's): count and the first seq.
    pub answers_without_truth: u64,
    pub first_answer_without_truth: Option<u64>,
    /// FSW answers to frames it rejected with no truth row: frames not sent by this plant
    /// (foreign, or damaged in their seq). Rejected and counted by the FSW, so not a
    /// mismatch of the records: the summary lists them with the rejections.
    pub foreign_frames_answered: u64,
    /// `plant_truth` rows with a seq already seen (the first row of it is merged).
    pub duplicate_truth: u64,
    pub first_duplicate_truth: Option<u64>,
    /// Truth rows (frames the plant integrated) that no FSW answer pairs with, the last
    /// truth row excepted (a flight stopped while its last frame was out). Lockstep answers
    /// every frame it integrates, so there any is a mismatch; real time holds the last
    /// command for a missed frame, and counts it (`held_frames`).
    pub truth_without_answer: u64,
    pub first_truth_without_answer: Option<u64>,
}

impl Mismatches {
    /// The mismatches that fail any run (`lockstep`: unanswered truth rows too).
    pub fn problems(&self, lockstep: bool) -> Vec<PairingProblem> {
        let mut p = Vec::new();
        if let Some(first_seq) = self.first_answer_without_truth {
            p.push(PairingProblem::AnswersWithoutTruth {
                count: self.answers_without_truth,
                first_seq,
            });
        }
        if let Some(first_seq) = self.first_duplicate_truth {
            p.push(PairingProblem::DuplicateTruth {
                count: self.duplicate_truth,
                first_seq,
            });
        }
        if let (true, Some(first_seq)) = (lockstep, self.first_truth_without_answer) {
            p.push(PairingProblem::TruthWithoutAnswer {
                count: self.truth_without_answer,
                first_seq,
            });
        }
        p
    }
}

/// One way the records failed to pair up by `seq`, with its count and first seq.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PairingProblem {
    #[error("records do not pair up: {count} FSW answer(s) to accepted frames have no plant truth row (first: seq {first_seq}; plant side missing)")]
    AnswersWithoutTruth { count: u64, first_seq: u64 },
    #[error("records do not pair up: {count} plant truth row(s) repeat a seq (first: seq {first_seq}; plant side)")]
    DuplicateTruth { count: u64, first_seq: u64 },
    #[error("records do not pair up: {count} plant truth row(s) have no FSW answer (first: seq {first_seq}; FSW side missing)")]
    TruthWithoutAnswer { count: u64, first_seq: u64 },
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
pub fn merge_flight(dir: &Path) -> Result<FlightFacts, MergeError> {
    let truth = Table::read(&dir.join(format!("{PLANT_TRUTH_STEM}.csv")))?;
    let fsw = Table::read(&dir.join(format!("{FSW_RECORD_STEM}.csv")))?;
    merge_flight_tables(dir, &truth, &fsw)
}

/// As [`merge_flight`], from the `plant_truth` and `fsw_record` tables already in memory
/// (the conversion keeps them: `record_csv::RunTables`); writes `dir/flight.csv`.
pub fn merge_flight_tables(
    dir: &Path,
    truth: &Table,
    fsw: &Table,
) -> Result<FlightFacts, MergeError> {
    let mut mismatches = Mismatches::default();
    let tseqs = truth.seq_col("seq")?;
    let mut by_seq: std::collections::HashMap<u64, usize> =
        std::collections::HashMap::with_capacity(tseqs.len());
    // Rows to pair with an answer; a repeated seq's later rows are counted as repeats only.
    let mut answered = vec![false; truth.rows.len()];
    for (i, &seq) in tseqs.iter().enumerate() {
        match by_seq.entry(seq) {
            std::collections::hash_map::Entry::Occupied(_) => {
                // The first row of a seq is the one merged.
                answered[i] = true;
                mismatches.duplicate_truth += 1;
                mismatches.first_duplicate_truth.get_or_insert(seq);
            }
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(i);
            }
        }
    }
    let sources = |list: &[(&str, &str, bool)]| -> Result<Vec<(usize, bool)>, TableError> {
        list.iter()
            .map(|(_, col, deg)| truth.col(col).map(|c| (c, *deg)))
            .collect()
    };
    let (head, tail) = (sources(&TRUTH_HEAD)?, sources(&TRUTH_TAIL)?);
    let (cphase, csafe) = (fsw.col("telemetry.phase")?, fsw.col("telemetry.safe_mode")?);
    let (calpha, cbeta) = (
        fsw.col("telemetry.alpha_est_rad")?,
        fsw.col("telemetry.beta_est_rad")?,
    );
    let ccut = fsw.col("command.cutoff")?;
    let cseqs = fsw.seq_col("command.seq")?;
    let caccepted = fsw.col("telemetry.frames_accepted")?;
    let cground_hold = fsw.col("telemetry.ground_safe_hold")?;
    // Every FSW record has all five counters: a missing one fails the merge, named.
    let rejected_cols = [
        "non_finite",
        "out_of_range",
        "duplicate",
        "out_of_order",
        "stale",
    ]
    .iter()
    .map(|c| fsw.col(&format!("telemetry.rejected_{c}")))
    .collect::<Result<Vec<usize>, _>>()?;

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
        safe_mode_entries: 0,
        ground_safe_mode_cycles: 0,
        final_t_s: 0.0,
        final_alt_ft: 0.0,
        final_phase: String::new(),
        mismatches: Mismatches::default(),
        fsw_rejections: Vec::new(),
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
    let mut accepted_before = 0.0;
    let mut was_safe = false;
    for (frow, &seq) in fsw.rows.iter().zip(cseqs) {
        // The FSW answers every frame it takes, rejected or not; its accepted count rises
        // on the rows of frames it accepted.
        let accepted = frow[caccepted] > accepted_before;
        accepted_before = frow[caccepted];
        let Some(&ti) = by_seq.get(&seq) else {
            if accepted {
                mismatches.answers_without_truth += 1;
                mismatches.first_answer_without_truth.get_or_insert(seq);
            } else {
                mismatches.foreign_frames_answered += 1;
            }
            continue;
        };
        answered[ti] = true;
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
        let safe = frow[csafe] != 0.0;
        facts.safe_mode_entries += (safe && !was_safe) as u64;
        was_safe = safe;
        facts.safe_mode_cycles += safe as u64;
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
        facts.fsw_rejected_frames = rejected_cols.iter().map(|&c| frow[c] as u64).sum();
    }
    // The last truth row may be a frame the flight stopped on (sent, never answered).
    let n = answered.len().saturating_sub(1);
    for (i, _) in answered[..n].iter().enumerate().filter(|(_, a)| !**a) {
        mismatches.truth_without_answer += 1;
        mismatches
            .first_truth_without_answer
            .get_or_insert(tseqs[i]);
    }
    facts.mismatches = mismatches;
    if let Some(last) = fsw.rows.last() {
        for name in fsw.names.iter() {
            let short = if let Some(c) = name.strip_prefix("telemetry.rejected_") {
                format!("frames_{c}")
            } else if let Some(c) = name.strip_prefix("telemetry.ground_rejected_") {
                format!("ground_commands_{c}")
            } else {
                continue;
            };
            let c = fsw.col(name)?;
            facts.fsw_rejections.push((short, last[c] as u64));
        }
    }
    let path = dir.join("flight.csv");
    std::fs::write(&path, out).map_err(|source| MergeError::Write { path, source })?;
    Ok(facts)
}

/// `summary.json`: the regression keys plus the run's bookkeeping.
pub fn summary_json(
    facts: &FlightFacts,
    outcome: super::outcome::Outcome,
    config: serde_json::Value,
    git_commit: &str,
    extra: serde_json::Value,
) -> serde_json::Value {
    let ins = facts.insertion.as_ref();
    let m = &facts.mismatches;
    // Samples the bus refused before either loop used them (malformed bytes, by topic and
    // cause, from the processes' stats); null when a process left no stats to count from.
    let bus_total = |who: &str| extra[who]["bus_rejected_total"].as_u64();
    let bus_rejected_total = match (bus_total("fsw"), bus_total("plant")) {
        (Some(f), Some(p)) => json!(f + p),
        _ => serde_json::Value::Null,
    };
    json!({
        "outcome": outcome,
        "exit_code": outcome.exit_code(),
        // Kept for readers of older summaries: true exactly when the outcome is `orbit`.
        "completed": outcome == super::outcome::Outcome::Orbit,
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
        // Unknown (null) without the plant's stats, never a guess.
        "rejected_frames": extra["plant_rejected_commands"].as_u64().map(|p| p + facts.fsw_rejected_frames),
        "fsw_rejected_frames": facts.fsw_rejected_frames,
        "bus_rejected_total": bus_rejected_total,
        "bus_rejected": {
            "fsw": extra["fsw"]["bus_rejected"],
            "plant": extra["plant"]["bus_rejected"],
        },
        "fsw_safe_mode_cycles": facts.safe_mode_cycles,
        "fsw_safe_mode_entries": facts.safe_mode_entries,
        "fsw_ground_safe_mode_cycles": facts.ground_safe_mode_cycles,
        "flight_csv_rows": facts.rows,
        "record_mismatches": {
            "answers_without_truth": m.answers_without_truth,
            "first_answer_without_truth_seq": m.first_answer_without_truth,
            "duplicate_truth": m.duplicate_truth,
            "first_duplicate_truth_seq": m.first_duplicate_truth,
            "truth_without_answer": m.truth_without_answer,
            "first_truth_without_answer_seq": m.first_truth_without_answer,
        },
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

    /// A truth table of `seqs` and an FSW record answering `answers` (seq, accepted).
    fn tables(seqs: &[u64], answers: &[(u64, bool)]) -> (Table, Table) {
        let mut tnames: Vec<String> = ["seq", "stamp.sec", "stamp.nanosec"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for (_, c, _) in TRUTH_HEAD.iter().chain(&TRUTH_TAIL) {
            if !tnames.iter().any(|n| n == c) {
                tnames.push(c.to_string());
            }
        }
        for c in ["gamma_rad", "pos_eci_ft", "vel_eci_ft_s"] {
            for i in 0..3 {
                let n = if c == "gamma_rad" {
                    c.to_string()
                } else {
                    format!("{c}.{i}")
                };
                if !tnames.contains(&n) {
                    tnames.push(n);
                }
            }
        }
        let trows = seqs
            .iter()
            .map(|&s| {
                let mut r = vec![1.0; tnames.len()];
                r[0] = s as f64;
                r[1] = s as f64 * 0.01;
                r[2] = 0.0;
                r
            })
            .collect();
        let mut tseqs = std::collections::HashMap::new();
        tseqs.insert(0, seqs.to_vec());
        let truth = Table::with_seqs(tnames, trows, tseqs);
        let fnames: Vec<String> = [
            "command.seq",
            "telemetry.phase",
            "telemetry.safe_mode",
            "telemetry.alpha_est_rad",
            "telemetry.beta_est_rad",
            "command.cutoff",
            "telemetry.ground_safe_hold",
            "telemetry.frames_accepted",
            "telemetry.rejected_out_of_range",
            "telemetry.rejected_non_finite",
            "telemetry.rejected_duplicate",
            "telemetry.rejected_out_of_order",
            "telemetry.rejected_stale",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let (mut accepted, mut rejected) = (0.0, 0.0);
        let frows = answers
            .iter()
            .map(|&(s, ok)| {
                if ok {
                    accepted += 1.0;
                } else {
                    rejected += 1.0;
                }
                vec![
                    s as f64, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, accepted, rejected, 0.0, 0.0, 0.0, 0.0,
                ]
            })
            .collect();
        let mut fseqs = std::collections::HashMap::new();
        fseqs.insert(0, answers.iter().map(|a| a.0).collect());
        (truth, Table::with_seqs(fnames, frows, fseqs))
    }

    fn merge(seqs: &[u64], answers: &[(u64, bool)]) -> (FlightFacts, String) {
        let dir = std::env::temp_dir().join(format!(
            "zulu_merge_{}_{}",
            std::process::id(),
            seqs.len() * 1000 + answers.len()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let (t, f) = tables(seqs, answers);
        let facts = merge_flight_tables(&dir, &t, &f).unwrap();
        let csv = std::fs::read_to_string(dir.join("flight.csv")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        (facts, csv)
    }

    #[test]
    fn records_that_pair_up_merge_whole() {
        let all: Vec<u64> = (0..10).collect();
        let answers: Vec<(u64, bool)> = all.iter().map(|&s| (s, true)).collect();
        let (f, csv) = merge(&all, &answers);
        assert_eq!(f.rows, 10);
        assert_eq!(csv.lines().count(), 11);
        assert_eq!(f.mismatches, Mismatches::default());
        assert!(f.mismatches.problems(true).is_empty());
        let names: Vec<&str> = f.fsw_rejections.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "frames_out_of_range",
                "frames_non_finite",
                "frames_duplicate",
                "frames_out_of_order",
                "frames_stale"
            ]
        );
        assert!(f.fsw_rejections.iter().all(|(_, n)| *n == 0));
    }

    #[test]
    fn a_missing_fsw_counter_column_fails_the_merge_named() {
        let all: Vec<u64> = (0..3).collect();
        let answers: Vec<(u64, bool)> = all.iter().map(|&s| (s, true)).collect();
        let (truth, fsw) = tables(&all, &answers);
        let keep: Vec<usize> = (0..fsw.names.len())
            .filter(|&c| fsw.names[c] != "telemetry.rejected_stale")
            .collect();
        let names = keep.iter().map(|&c| fsw.names[c].clone()).collect();
        let rows = fsw
            .rows
            .iter()
            .map(|r| keep.iter().map(|&c| r[c]).collect())
            .collect();
        let fsw = Table::from_rows(names, rows);
        let dir = std::env::temp_dir().join(format!("zulu_merge_missing_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = merge_flight_tables(&dir, &truth, &fsw).unwrap_err();
        assert!(
            matches!(&e, MergeError::Table(TableError::NoColumn(c)) if c == "telemetry.rejected_stale"),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "record has no column `telemetry.rejected_stale`"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unmatched_answer_is_named_and_the_merge_goes_on() {
        // Truth lost seq 4: the answer to it pairs with nothing; 5..9 still merge.
        let seqs = [0, 1, 2, 3, 5, 6, 7, 8, 9];
        let answers: Vec<(u64, bool)> = (0..10).map(|s| (s, true)).collect();
        let (f, _) = merge(&seqs, &answers);
        assert_eq!(f.rows, 9, "every pair merged, none dropped after the gap");
        assert_eq!(f.mismatches.answers_without_truth, 1);
        assert_eq!(f.mismatches.first_answer_without_truth, Some(4));
        let p = crate::error::join(&f.mismatches.problems(false));
        assert!(p.contains("seq 4") && p.contains("plant side"), "{p}");
    }

    #[test]
    fn unanswered_and_repeated_truth_and_foreign_frames_are_told_apart() {
        // Frame 3 never answered, truth 6 twice, a foreign frame (rejected) answered.
        let seqs = [0, 1, 2, 3, 4, 5, 6, 6, 7];
        let answers = [
            (0, true),
            (1, true),
            (2, true),
            (1 << 60, false),
            (4, true),
            (5, true),
            (6, true),
            (7, true),
        ];
        let (f, _) = merge(&seqs, &answers);
        let m = &f.mismatches;
        assert_eq!(
            (m.truth_without_answer, m.first_truth_without_answer),
            (1, Some(3))
        );
        assert_eq!((m.duplicate_truth, m.first_duplicate_truth), (1, Some(6)));
        assert_eq!(m.foreign_frames_answered, 1);
        assert_eq!(m.answers_without_truth, 0);
        let lockstep = crate::error::join(&m.problems(true));
        assert!(
            lockstep.contains("seq 3") && lockstep.contains("FSW side"),
            "{lockstep}"
        );
        assert!(lockstep.contains("seq 6"), "{lockstep}");
        // Real time holds the last command for a frame it missed: not a mismatch there.
        assert!(!crate::error::join(&m.problems(false)).contains("seq 3"));
    }

    #[test]
    fn seqs_beyond_f64_integers_pair_exactly() {
        let big = 1u64 << 60;
        let seqs = [big, big + 1];
        // As f64 both are the same number: an f64 merge would pair them wrong.
        assert_eq!(big as f64, (big + 1) as f64);
        let (f, _) = merge(&seqs, &[(big + 1, true), (big + 2, true)]);
        assert_eq!(f.rows, 1);
        assert_eq!(f.mismatches.first_answer_without_truth, Some(big + 2));
    }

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
