//! `flight.csv` read back by column name: every column as `f64` except `phase`, kept as text.
//! The envelope checks, the plots and the golden comparison all read the run through this.

use std::collections::HashMap;
use std::path::Path;

pub use crate::error::FlightTableError;

/// One run's `flight.csv`, column-major.
#[derive(Debug, Clone, Default)]
pub struct FlightTable {
    /// Numeric columns by name (the `phase` column is in [`Self::phase`]).
    columns: HashMap<String, Vec<f64>>,
    /// Column names in file order.
    pub names: Vec<String>,
    /// The `phase` column (`stage1`, `coast`, ...).
    pub phase: Vec<String>,
}

impl FlightTable {
    /// Reads `path` (a `flight.csv` written by `flight::merge`).
    pub fn read(path: &Path) -> Result<Self, FlightTableError> {
        let text = std::fs::read_to_string(path).map_err(|source| FlightTableError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text).map_err(|e| FlightTableError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Parses the text of a `flight.csv`.
    pub fn parse(text: &str) -> Result<Self, FlightTableError> {
        let mut lines = text.lines();
        let header = lines.next().ok_or(FlightTableError::Empty)?;
        let names: Vec<String> = header.split(',').map(str::to_string).collect();
        let phase_col = names.iter().position(|n| n == "phase");
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        let mut phase = Vec::new();
        for (i, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(FlightTableError::Width {
                    line: i + 2,
                    cells: cells.len(),
                    header: names.len(),
                });
            }
            for (c, cell) in cells.iter().enumerate() {
                if Some(c) == phase_col {
                    phase.push(cell.to_string());
                } else {
                    let v = cell
                        .parse::<f64>()
                        .map_err(|source| FlightTableError::Number {
                            line: i + 2,
                            column: names[c].clone(),
                            source,
                        })?;
                    cols[c].push(v);
                }
            }
        }
        let columns = names
            .iter()
            .zip(cols)
            .filter(|(n, _)| n.as_str() != "phase")
            .map(|(n, c)| (n.clone(), c))
            .collect();
        Ok(Self {
            columns,
            names,
            phase,
        })
    }

    /// Rows in the run.
    pub fn len(&self) -> usize {
        self.phase.len()
    }

    pub fn is_empty(&self) -> bool {
        self.phase.is_empty()
    }

    /// Column `name`, or an error naming it.
    pub fn col(&self, name: &str) -> Result<&[f64], FlightTableError> {
        self.columns
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| FlightTableError::NoColumn(name.to_string()))
    }

    /// The last `t_s`: when the run's record ends.
    pub fn end_t_s(&self) -> Result<f64, FlightTableError> {
        self.col("t_s")?
            .last()
            .copied()
            .ok_or(FlightTableError::NoRows)
    }

    /// The row whose `t_s` is nearest to `t_s` (rows are 1/rate apart).
    pub fn row_at(&self, t_s: f64) -> Result<usize, FlightTableError> {
        let t = self.col("t_s")?;
        if t.is_empty() {
            return Err(FlightTableError::NoRows);
        }
        let i = t.partition_point(|&x| x < t_s).min(t.len() - 1);
        let best = if i > 0 && (t[i - 1] - t_s).abs() <= (t[i] - t_s).abs() {
            i - 1
        } else {
            i
        };
        Ok(best)
    }

    /// `column` at the row nearest to `t_s`.
    pub fn at(&self, column: &str, t_s: f64) -> Result<f64, FlightTableError> {
        let i = self.row_at(t_s)?;
        Ok(self.col(column)?[i])
    }

    /// Indices of the rows with `lo <= t_s <= hi`.
    pub fn window(&self, lo: f64, hi: f64) -> Result<std::ops::Range<usize>, FlightTableError> {
        let t = self.col("t_s")?;
        let a = t.partition_point(|&x| x < lo);
        let b = t.partition_point(|&x| x <= hi);
        Ok(a..b.max(a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_numbers_and_phase() {
        let t =
            FlightTable::parse("t_s,phase,alt_ft\n0.0,drift,100.5\n0.01,stage1,101.0\n").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.phase, ["drift", "stage1"]);
        assert_eq!(t.col("alt_ft").unwrap(), [100.5, 101.0]);
        assert_eq!(t.at("alt_ft", 0.009).unwrap(), 101.0);
        assert_eq!(t.window(0.005, 1.0).unwrap(), 1..2);
        assert!(t.col("nope").is_err());
        assert!(matches!(
            FlightTable::parse("t_s,phase\n1.0\n"),
            Err(FlightTableError::Width {
                line: 2,
                cells: 1,
                header: 2
            })
        ));
        assert!(matches!(
            FlightTable::parse("t_s,phase\nx,drift\n"),
            Err(FlightTableError::Number { line: 2, ref column, .. }) if column == "t_s"
        ));
        assert!(matches!(
            FlightTable::parse("t_s,phase\n").unwrap().end_t_s(),
            Err(FlightTableError::NoRows)
        ));
    }
}
