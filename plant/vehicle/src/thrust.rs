//! Engine thrust as a function of the time since that engine's ignition command.
//!
//! # File format (`thrust_*.csv`)
//! `#` comment lines, then the header `t_since_ignition_s,thrust_lbf,source` and the
//! breakpoints, time strictly increasing from 0. The curve is piecewise linear between them;
//! the last breakpoint is burnout (its thrust should be 0). Thrust is 0 before ignition
//! (negative time) and after burnout.

use std::path::Path;

use crate::error::VehicleDataError;
use crate::interp::{bracket, is_strictly_increasing};

/// A piecewise-linear thrust-vs-time curve of one engine.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustCurve {
    t_s: Vec<f64>,
    thrust_lbf: Vec<f64>,
    sources: Vec<String>,
}

impl ThrustCurve {
    /// Builds a curve from `(t_since_ignition_s, thrust_lbf, source)` breakpoints: times
    /// strictly increasing starting at 0, thrust finite and >= 0.
    pub fn new(points: Vec<(f64, f64, String)>, origin: &Path) -> Result<Self, VehicleDataError> {
        let t: Vec<f64> = points.iter().map(|p| p.0).collect();
        if !is_strictly_increasing(&t) || t[0] != 0.0 {
            return Err(VehicleDataError::invalid(
                origin,
                "t_since_ignition_s",
                "need >= 2 breakpoints, strictly increasing, the first at 0",
            ));
        }
        if let Some(p) = points.iter().find(|p| !(p.1.is_finite() && p.1 >= 0.0)) {
            return Err(VehicleDataError::invalid(
                origin,
                format!("t = {}", p.0),
                "thrust_lbf must be finite and >= 0",
            ));
        }
        Ok(Self {
            t_s: t,
            thrust_lbf: points.iter().map(|p| p.1).collect(),
            sources: points.into_iter().map(|p| p.2).collect(),
        })
    }

    /// Thrust (lbf) at `t_since_ignition_s`: 0 before ignition and after burnout, linear in
    /// between. Allocation-free.
    pub fn thrust_lbf(&self, t_since_ignition_s: f64) -> f64 {
        if !(t_since_ignition_s >= 0.0) || t_since_ignition_s > self.burn_time_s() {
            // NaN also lands here: no thrust rather than a NaN force
            return 0.0;
        }
        let (i, w) = bracket(&self.t_s, t_since_ignition_s);
        self.thrust_lbf[i] + w * (self.thrust_lbf[i + 1] - self.thrust_lbf[i])
    }

    /// Time from ignition to burnout (s): the last breakpoint.
    pub fn burn_time_s(&self) -> f64 {
        self.t_s[self.t_s.len() - 1]
    }

    /// Total impulse from ignition to `t_since_ignition_s` (lbf s), exact for the
    /// piecewise-linear curve.
    pub fn impulse_lbf_s(&self, t_since_ignition_s: f64) -> f64 {
        let t_end = t_since_ignition_s.min(self.burn_time_s());
        if !(t_end > 0.0) {
            return 0.0;
        }
        let mut sum = 0.0;
        for k in 0..self.t_s.len() - 1 {
            let (t0, t1) = (self.t_s[k], self.t_s[k + 1]);
            if t0 >= t_end {
                break;
            }
            let te = t1.min(t_end);
            let (f0, fe) = (self.thrust_lbf[k], self.thrust_lbf(te));
            sum += 0.5 * (f0 + fe) * (te - t0);
        }
        sum
    }

    /// The breakpoints `(t_since_ignition_s, thrust_lbf)`.
    pub fn breakpoints(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t_s
            .iter()
            .copied()
            .zip(self.thrust_lbf.iter().copied())
    }

    /// The provenance text of breakpoint `k`.
    pub fn source(&self, k: usize) -> &str {
        &self.sources[k]
    }

    /// Reads the CSV format of the module docs.
    pub fn load_csv(path: &Path) -> Result<Self, VehicleDataError> {
        Self::parse_csv(path, &crate::csv_io::read_text(path)?)
    }

    /// [`ThrustCurve::load_csv`] on the file's text; `path` only names it in errors.
    pub fn parse_csv(path: &Path, text: &str) -> Result<Self, VehicleDataError> {
        let rows = crate::csv_io::parse_rows(text, path, &["t_since_ignition_s", "thrust_lbf"])?;
        Self::new(
            rows.into_iter()
                .map(|r| (r.values[0], r.values[1], r.source))
                .collect(),
            path,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> ThrustCurve {
        let p = Path::new("test");
        ThrustCurve::new(
            vec![
                (0.0, 0.0, String::new()),
                (1.0, 100.0, String::new()),
                (3.0, 100.0, String::new()),
                (4.0, 0.0, String::new()),
            ],
            p,
        )
        .unwrap()
    }

    #[test]
    fn impulse_is_the_exact_area_under_the_curve() {
        let c = curve();
        assert_eq!(c.impulse_lbf_s(f64::INFINITY), 300.0);
        assert_eq!(c.impulse_lbf_s(0.5), 12.5);
        assert_eq!(c.impulse_lbf_s(2.0), 150.0);
        assert_eq!(c.impulse_lbf_s(-1.0), 0.0);
        // against a fine trapezoid sum
        let n = 40_000;
        let h = 4.0 / n as f64;
        let num: f64 = (0..n)
            .map(|k| 0.5 * h * (c.thrust_lbf(k as f64 * h) + c.thrust_lbf((k + 1) as f64 * h)))
            .sum();
        assert!((num - 300.0).abs() < 1e-6);
    }

    #[test]
    fn bad_curves_are_typed_errors() {
        let p = Path::new("bad.csv");
        assert!(ThrustCurve::new(
            vec![(0.5, 1.0, String::new()), (1.0, 0.0, String::new())],
            p
        )
        .is_err());
        assert!(ThrustCurve::new(
            vec![(0.0, 1.0, String::new()), (0.0, 0.0, String::new())],
            p
        )
        .is_err());
        assert!(ThrustCurve::new(
            vec![(0.0, -1.0, String::new()), (1.0, 0.0, String::new())],
            p
        )
        .is_err());
        let e = ThrustCurve::new(
            vec![(0.0, f64::NAN, String::new()), (1.0, 0.0, String::new())],
            p,
        )
        .unwrap_err();
        assert!(e.to_string().contains("bad.csv"));
    }
}
