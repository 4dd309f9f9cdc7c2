//! One flight of a campaign as the report reads it (`flights/NNNNNN/result.json`): what was
//! drawn, the outcome and the figures, taken from the flight's `summary.json`,
//! `envelope.json` and `flight.csv` after `zulu fly` ends.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::output::flight_table::FlightTable;

/// A dispersed key and the value flight i flew with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Input {
    pub key: String,
    pub value: toml::Value,
}

impl Input {
    /// The value as a number (an integer or float draw; a boolean as 0/1), for statistics.
    pub fn number(&self) -> Option<f64> {
        match &self.value {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Boolean(b) => Some(f64::from(u8::from(*b))),
            _ => None,
        }
    }
}

/// The figures of one flight; absent (null) when the flight did not produce them (no cutoff,
/// no records): never a made-up number.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub insertion_time_s: Option<f64>,
    pub perigee_km: Option<f64>,
    pub apogee_km: Option<f64>,
    /// Geodetic altitude at cutoff (km).
    pub insertion_alt_km: Option<f64>,
    pub insertion_gamma_deg: Option<f64>,
    pub insertion_inertial_speed_ft_s: Option<f64>,
    pub inclination_deg: Option<f64>,
    pub maxq_psf: Option<f64>,
    pub max_qalpha_psf_deg: Option<f64>,
    /// Largest |sideslip| while the dynamic pressure is at least 10 psf (deg).
    pub max_abs_beta_deg: Option<f64>,
    /// Time any TVC gimbal sat within 0.01 deg of its deflection limit about the mount (s).
    pub gimbal_saturated_s: Option<f64>,
    /// Time any RCS jet fired at its full thrust (s).
    pub rcs_saturated_s: Option<f64>,
    pub final_t_s: Option<f64>,
    pub final_alt_ft: Option<f64>,
}

/// The metrics the report tabulates: (name, unit, getter).
pub type MetricGetter = fn(&Metrics) -> Option<f64>;
pub const METRICS: [(&str, &str, MetricGetter); 12] = [
    ("perigee_km", "km", |m| m.perigee_km),
    ("apogee_km", "km", |m| m.apogee_km),
    ("insertion_alt_km", "km", |m| m.insertion_alt_km),
    ("insertion_gamma_deg", "deg", |m| m.insertion_gamma_deg),
    ("insertion_inertial_speed_ft_s", "ft/s", |m| {
        m.insertion_inertial_speed_ft_s
    }),
    ("inclination_deg", "deg", |m| m.inclination_deg),
    ("insertion_time_s", "s", |m| m.insertion_time_s),
    ("maxq_psf", "psf", |m| m.maxq_psf),
    ("max_qalpha_psf_deg", "psf deg", |m| m.max_qalpha_psf_deg),
    ("max_abs_beta_deg", "deg", |m| m.max_abs_beta_deg),
    ("gimbal_saturated_s", "s", |m| m.gimbal_saturated_s),
    ("rcs_saturated_s", "s", |m| m.rcs_saturated_s),
];

/// The outcome a flight that did not finish within `flight_timeout_s` is given.
pub const TIMEOUT: &str = "timeout";

/// One flight's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightResult {
    pub index: u64,
    pub inputs: Vec<Input>,
    /// An outcome of `zulu fly` (`orbit`, `suborbital`, ..., `aborted`), or `timeout`.
    pub outcome: String,
    /// `zulu fly`'s exit status (absent: stopped by a signal or timed out).
    pub exit_code: Option<i32>,
    pub metrics: Metrics,
    /// Envelope rows (`envelope.md` ids) outside their bounds.
    pub envelope_failed: Vec<String>,
    /// Why a flight that did not run to an outcome failed: the last lines `zulu fly` said.
    pub error: Option<String>,
    /// The command that re-flies it bit for bit, run from the campaign directory.
    pub refly: String,
    /// Wall time of the flight (s): execution data, not part of the report.
    pub wall_time_s: f64,
}

impl FlightResult {
    /// Whether the flight ran to a mission outcome (anything but `aborted` and `timeout`).
    pub fn ran(&self) -> bool {
        self.outcome != "aborted" && self.outcome != TIMEOUT
    }
}

/// Dynamic pressure above which sideslip counts (psf): the atmospheric flight (the release
/// is at ~48 psf, stage 2 leaves the atmosphere below 1 psf).
const BETA_MIN_QBAR_PSF: f64 = 10.0;

/// Fraction of a deflection limit treated as "at the limit": 0.01 deg of 5.
const AT_LIMIT_DEG: f64 = 0.01;

/// Limits of the flown vehicle the saturation figures are measured against.
#[derive(Debug, Clone)]
pub struct Limits {
    /// (slot, stage number 1..=3, mount pitch deg, mount yaw deg, max deflection deg).
    pub engines: Vec<(usize, u8, f64, f64, f64)>,
    /// Full thrust of each RCS jet (lbf).
    pub rcs_max_lbf: [f64; 2],
}

impl Limits {
    pub fn of(v: &zulu_vehicle::VehicleData) -> Self {
        let mut engines = Vec::new();
        for (s, stage) in v.stages.iter().enumerate() {
            for e in &stage.engines {
                engines.push((
                    e.slot,
                    s as u8 + 1,
                    e.mount_pitch_rad.to_degrees(),
                    e.mount_yaw_rad.to_degrees(),
                    e.max_deflection_rad.to_degrees(),
                ));
            }
        }
        Self {
            engines,
            rcs_max_lbf: [v.rcs[0].max_thrust_lbf, v.rcs[1].max_thrust_lbf],
        }
    }
}

/// The stage number a `flight.csv` phase names (`stage1` ..= `stage3`); 0 for the others
/// (`drift`, `coast`, `safe`).
fn stage_of(phase: &str) -> u8 {
    phase
        .chars()
        .find(|c| c.is_ascii_digit())
        .and_then(|c| c.to_digit(10))
        .map_or(0, |d| d as u8)
}

/// Sideslip and saturation figures of `flight.csv`.
pub fn table_metrics(t: &FlightTable, lim: &Limits, m: &mut Metrics) {
    let Ok(time) = t.col("t_s") else { return };
    if time.len() < 2 {
        return;
    }
    // Sideslip is a load only in the air: above the atmosphere it is just the angle between
    // the body axis and the velocity (any value in coast or drift at near-zero qbar).
    if let (Ok(beta), Ok(qbar)) = (t.col("beta_deg"), t.col("qbar_psf")) {
        m.max_abs_beta_deg = Some(
            beta.iter()
                .zip(qbar)
                .filter(|(_, q)| **q >= BETA_MIN_QBAR_PSF)
                .fold(0.0, |a, (b, _)| a.max(b.abs())),
        );
    }
    let dt = |i: usize| {
        if i + 1 < time.len() {
            time[i + 1] - time[i]
        } else {
            0.0
        }
    };
    let gimbals: Vec<Option<(&[f64], &[f64])>> = (1..=3)
        .map(|k| {
            Some((
                t.col(&format!("dy{k}_deg")).ok()?,
                t.col(&format!("dz{k}_deg")).ok()?,
            ))
        })
        .collect();
    let thrust: Vec<Option<&[f64]>> = (1..=3)
        .map(|k| t.col(&format!("thrust{k}_lbf")).ok())
        .collect();
    let mut sat_s = 0.0;
    for i in 0..time.len() {
        let stage = stage_of(&t.phase[i]);
        // Each slot's engine: the one of the stage the phase names, else (safe mode, coast)
        // the first stage that flies the slot; a slot without thrust is not saturated.
        let saturated = (0..3).any(|slot| {
            let mut of_slot = lim.engines.iter().filter(|e| e.0 == slot);
            let Some(&(_, _, mp, my, max)) = of_slot
                .clone()
                .find(|e| e.1 == stage)
                .or_else(|| of_slot.next())
            else {
                return false;
            };
            let (Some((dy, dz)), Some(th)) = (gimbals[slot], thrust[slot]) else {
                return false;
            };
            th[i] > 0.0
                && ((dy[i] - mp).abs() >= max - AT_LIMIT_DEG
                    || (dz[i] - my).abs() >= max - AT_LIMIT_DEG)
        });
        if saturated {
            sat_s += dt(i);
        }
    }
    m.gimbal_saturated_s = Some(sat_s);
    if let (Ok(r1), Ok(r2)) = (t.col("rcs1_lbf"), t.col("rcs2_lbf")) {
        let s: f64 = (0..time.len())
            .filter(|&i| {
                r1[i].abs() >= lim.rcs_max_lbf[0] * 0.999
                    || r2[i].abs() >= lim.rcs_max_lbf[1] * 0.999
            })
            .map(dt)
            .sum();
        m.rcs_saturated_s = Some(s);
    }
}

/// The figures of `summary.json`.
pub fn summary_metrics(s: &serde_json::Value) -> Metrics {
    let num = |k: &str| s[k].as_f64();
    Metrics {
        insertion_time_s: num("insertion_time_s"),
        perigee_km: num("perigee_km"),
        apogee_km: num("apogee_km"),
        insertion_alt_km: num("insertion_alt_ft").map(|ft| ft * 0.3048e-3),
        insertion_gamma_deg: num("insertion_gamma_deg"),
        insertion_inertial_speed_ft_s: num("insertion_inertial_speed_ft_s"),
        inclination_deg: num("inclination_deg"),
        maxq_psf: num("maxq_psf"),
        max_qalpha_psf_deg: num("max_qalpha_psf_deg"),
        final_t_s: num("final_t_s"),
        final_alt_ft: num("final_alt_ft"),
        ..Metrics::default()
    }
}

/// The envelope rows of `envelope.json` outside their bounds, by id.
pub fn envelope_failures(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join("envelope.json")) else {
        return vec!["envelope not evaluated".into()];
    };
    let Ok(rows) = serde_json::from_str::<Vec<serde_json::Value>>(&text) else {
        return vec!["envelope.json unreadable".into()];
    };
    rows.iter()
        .filter(|r| r["passed"].as_bool() != Some(true))
        .filter_map(|r| r["id"].as_str().map(str::to_string))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_counts_the_time_at_the_limit_about_the_mount_of_the_flying_stage() {
        let text = "t_s,phase,dy1_deg,dz1_deg,dy2_deg,dz2_deg,dy3_deg,dz3_deg,thrust1_lbf,thrust2_lbf,thrust3_lbf,rcs1_lbf,rcs2_lbf,beta_deg,qbar_psf\n\
            0.0,drift,0,0,0,0,0,0,0,0,0,800,0,0.1,50\n\
            0.5,stage1,5.7,0,0,0,0,0,1,1,0,0,0,-0.3,60\n\
            1.0,stage1,5.0,0,0,0,0,0,1,1,0,0,0,0.2,70\n\
            1.5,stage2,0,0,0,0,0,-5.0,0,0,1,0,-800,0,20\n\
            2.0,stage3,0,0,0,0,0,4.0,0,0,1,0,0,40,0.5\n";
        let t = FlightTable::parse(text).unwrap();
        let lim = Limits {
            engines: vec![
                (0, 1, 0.7, 0.0, 5.0),
                (1, 1, 0.7, 0.0, 5.0),
                (2, 2, 0.0, 0.0, 5.0),
                (2, 3, 0.0, 0.0, 5.0),
            ],
            rcs_max_lbf: [800.0, 800.0],
        };
        let mut m = Metrics::default();
        table_metrics(&t, &lim, &mut m);
        // Row 0.5 s (5.7 - 0.7 = 5: at the limit) and row 1.5 s (stage 2, yaw -5).
        assert_eq!(m.gimbal_saturated_s, Some(1.0));
        // Rows 0.0 s and 1.5 s.
        assert_eq!(m.rcs_saturated_s, Some(1.0));
        // The 40 deg of the last row is at 0.5 psf: not a load.
        assert_eq!(m.max_abs_beta_deg, Some(0.3));
    }

    #[test]
    fn figures_missing_from_the_summary_stay_absent() {
        let m = summary_metrics(&serde_json::json!({"perigee_km": 200.0, "apogee_km": null}));
        assert_eq!(m.perigee_km, Some(200.0));
        assert_eq!(m.apogee_km, None);
        assert_eq!(m.insertion_alt_km, None);
    }
}
