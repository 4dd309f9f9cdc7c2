//! A breakpoint table of `N` columns versus time: linear interpolation between rows, held
//! constant before the first and after the last row (seed Figs. 3.15/3.17: the 6-DOF's
//! look-up tables "held after the last row"). Lookups allocate nothing.

use std::path::{Path, PathBuf};

use crate::FswError;

/// Rows of `N` values at strictly increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeTable<const N: usize> {
    t_s: Vec<f64>,
    rows: Vec<[f64; N]>,
}

/// The whole text of `path`; the error names it.
pub(crate) fn read_text(path: &Path) -> Result<String, FswError> {
    zulu_msgs::input_file::read_text(path).map_err(|source| FswError::Io {
        path: path.to_path_buf(),
        source,
    })
}

impl<const N: usize> TimeTable<N> {
    /// A table from its rows; `origin` names the data in the error message.
    ///
    /// ```
    /// use zulu_fsw::TimeTable;
    /// let tab = TimeTable::<1>::new("doc", vec![0.0, 10.0], vec![[0.0], [5.0]]).unwrap();
    /// assert_eq!(tab.at(4.0), [2.0]);   // between rows: linear
    /// assert_eq!(tab.at(99.0), [5.0]);  // after the last row: held
    /// assert_eq!(tab.at(-1.0), [0.0]);  // before the first row: held
    /// ```
    pub fn new(
        origin: impl Into<PathBuf>,
        t_s: Vec<f64>,
        rows: Vec<[f64; N]>,
    ) -> Result<Self, FswError> {
        let path = origin.into();
        let bad = |reason: String| FswError::Table {
            path: path.clone(),
            reason,
        };
        if t_s.is_empty() {
            return Err(bad("no rows".into()));
        }
        if t_s.len() != rows.len() {
            return Err(bad(format!("{} times but {} rows", t_s.len(), rows.len())));
        }
        for (i, (t, row)) in t_s.iter().zip(&rows).enumerate() {
            if !t.is_finite() || row.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "row {} (t = {t}) holds a non-finite value",
                    i + 1
                )));
            }
            if i > 0 && *t <= t_s[i - 1] {
                return Err(bad(format!(
                    "times must increase strictly: row {} has t = {t} after t = {}",
                    i + 1,
                    t_s[i - 1]
                )));
            }
        }
        Ok(Self { t_s, rows })
    }

    /// Reads a CSV file: `#` comment lines, a header whose column names must equal `columns`
    /// (time first, then the `N` value columns), then numeric rows.
    pub fn load_csv(path: &Path, columns: &[&str]) -> Result<Self, FswError> {
        Self::parse_csv(path, &read_text(path)?, columns)
    }

    /// [`TimeTable::load_csv`] on text already in memory (`origin` names it in errors).
    pub fn parse_csv(origin: &Path, text: &str, columns: &[&str]) -> Result<Self, FswError> {
        assert_eq!(
            columns.len(),
            N + 1,
            "column list must name time plus N columns"
        );
        let csv_err = |line: u64, reason: String| FswError::Csv {
            path: origin.to_path_buf(),
            line,
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .has_headers(true)
            .from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| csv_err(0, e.to_string()))?
            .clone();
        let names: Vec<&str> = header.iter().collect();
        if names != columns {
            return Err(csv_err(
                header.position().map_or(0, |p| p.line()),
                format!("header is {names:?}, expected {columns:?}"),
            ));
        }
        let mut t_s = Vec::new();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record =
                record.map_err(|e| csv_err(e.position().map_or(0, |p| p.line()), e.to_string()))?;
            let line = record.position().map_or(0, |p| p.line());
            let mut values = [0.0; N];
            for (i, field) in record.iter().enumerate() {
                let v: f64 = field.parse().map_err(|_| {
                    csv_err(
                        line,
                        format!("column `{}`: `{field}` is not a number", columns[i]),
                    )
                })?;
                if i == 0 {
                    t_s.push(v);
                } else {
                    values[i - 1] = v;
                }
            }
            rows.push(values);
        }
        Self::new(origin, t_s, rows)
    }

    /// The row at `t_s`: linear between breakpoints, held outside them. A NaN time gives the
    /// first row (the caller validates its inputs; this never panics).
    pub fn at(&self, t_s: f64) -> [f64; N] {
        let n = self.t_s.len();
        if !(t_s > self.t_s[0]) {
            return self.rows[0];
        }
        if t_s >= self.t_s[n - 1] {
            return self.rows[n - 1];
        }
        // First index with t > t_s; 1 <= hi <= n-1 here.
        let hi = self.t_s.partition_point(|&t| t <= t_s);
        let lo = hi - 1;
        let f = (t_s - self.t_s[lo]) / (self.t_s[hi] - self.t_s[lo]);
        let (a, b) = (&self.rows[lo], &self.rows[hi]);
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = a[i] + f * (b[i] - a[i]);
        }
        out
    }

    /// Breakpoint times.
    pub fn times(&self) -> &[f64] {
        &self.t_s
    }

    /// Rows, one per breakpoint.
    pub fn rows(&self) -> &[[f64; N]] {
        &self.rows
    }

    /// The first time at or after `from_s` where column `col` rises above `threshold`
    /// (interpolated inside the crossing segment), if any.
    pub fn first_rise_above(&self, col: usize, threshold: f64, from_s: f64) -> Option<f64> {
        if self.at(from_s)[col] > threshold {
            return Some(from_s);
        }
        for i in 1..self.t_s.len() {
            let (t0, t1) = (self.t_s[i - 1], self.t_s[i]);
            let (v0, v1) = (self.rows[i - 1][col], self.rows[i][col]);
            if t1 <= from_s || v1 <= threshold {
                continue;
            }
            // v1 above the threshold; v0 at or below it (else the earlier check or segment hit).
            let tc = if v1 == v0 {
                t0
            } else {
                t0 + (threshold - v0) / (v1 - v0) * (t1 - t0)
            };
            return Some(tc.max(from_s).max(t0));
        }
        None
    }

    /// The last time at or after `from_s` where column `col` is still above `threshold`
    /// (interpolated inside the falling segment), if it ever falls to it; `None` when the
    /// column stays above the threshold to the end of the table.
    pub fn last_fall_below(&self, col: usize, threshold: f64, from_s: f64) -> Option<f64> {
        let n = self.t_s.len();
        if self.rows[n - 1][col] > threshold {
            return None;
        }
        // Walk back from the end to the last segment that starts above the threshold.
        for i in (1..n).rev() {
            let (t0, t1) = (self.t_s[i - 1], self.t_s[i]);
            let (v0, v1) = (self.rows[i - 1][col], self.rows[i][col]);
            if t1 < from_s {
                return None;
            }
            if v0 > threshold && v1 <= threshold {
                let tc = t0 + (v0 - threshold) / (v0 - v1) * (t1 - t0);
                return Some(tc.max(from_s));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tab() -> TimeTable<2> {
        TimeTable::new(
            "t",
            vec![0.0, 4.9, 5.0, 7.0],
            vec![[0.0, 0.0], [0.0, 0.0], [17.95, 4.0], [18.8, 4.0]],
        )
        .unwrap()
    }

    #[test]
    fn at_rows_and_between_rows() {
        let t = tab();
        assert_eq!(t.at(5.0), [17.95, 4.0]);
        assert_eq!(t.at(7.0), [18.8, 4.0]);
        // 6 s is half way from 5 to 7: 17.95 + 0.5*0.85 = 18.375.
        let v = t.at(6.0);
        assert!((v[0] - 18.375).abs() < 1e-12 && (v[1] - 4.0).abs() < 1e-12);
        // 4.95 s is half way up the 4.9-5.0 ramp.
        assert!((t.at(4.95)[0] - 8.975).abs() < 1e-9);
        assert_eq!(t.at(1e6), [18.8, 4.0]);
        assert_eq!(t.at(-3.0), [0.0, 0.0]);
        assert_eq!(t.at(f64::NAN), [0.0, 0.0]);
    }

    #[test]
    fn rejects_unsorted_and_non_finite() {
        assert!(TimeTable::<1>::new("x", vec![0.0, 0.0], vec![[1.0], [2.0]]).is_err());
        assert!(TimeTable::<1>::new("x", vec![0.0, 1.0], vec![[1.0], [f64::NAN]]).is_err());
        assert!(TimeTable::<1>::new("x", vec![], vec![]).is_err());
    }

    #[test]
    fn parses_csv_with_comments_and_checks_header() {
        let text = "# provenance line\nt_s,a,b\n0,1,2\n# mid comment\n1,3,4\n";
        let t = TimeTable::<2>::parse_csv(Path::new("mem"), text, &["t_s", "a", "b"]).unwrap();
        assert_eq!(t.at(0.5), [2.0, 3.0]);
        let e = TimeTable::<2>::parse_csv(Path::new("mem"), text, &["t_s", "a", "c"]).unwrap_err();
        assert!(e.to_string().contains("expected"), "{e}");
        let e = TimeTable::<2>::parse_csv(Path::new("mem"), "t_s,a,b\n0,1,x\n", &["t_s", "a", "b"])
            .unwrap_err();
        assert!(e.to_string().contains("`x` is not a number"), "{e}");
    }

    #[test]
    fn rise_and_fall_times() {
        // thrust3-like column: 0 until 90, 380k from 91 to 300, 0 at 301.
        let t = TimeTable::<1>::new(
            "x",
            vec![0.0, 90.0, 91.0, 300.0, 301.0],
            vec![[0.0], [0.0], [380e3], [380e3], [0.0]],
        )
        .unwrap();
        let rise = t.first_rise_above(0, 1000.0, 0.0).unwrap();
        assert!((rise - (90.0 + 1000.0 / 380e3)).abs() < 1e-9);
        assert_eq!(t.first_rise_above(0, 1000.0, 170.0), Some(170.0));
        let fall = t.last_fall_below(0, 1000.0, 170.0).unwrap();
        assert!((fall - (300.0 + (380e3 - 1000.0) / 380e3)).abs() < 1e-9);
    }
}
