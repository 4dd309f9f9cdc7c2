//! Record files read back on the ground: CSV tables of numbers by column name.
//!
//! CSV columns are the row's serde fields flattened with `.` (`telemetry.seq`,
//! `pos_eci_ft.0`); numbers are written in Rust's shortest round-trip form, so the same
//! values give the same bytes and reading them back gives the same `f64`.

use std::collections::HashMap;
use std::path::Path;

/// A record file read back: columns by name, one `f64` per cell.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    index: HashMap<String, usize>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        // A process killed mid-write leaves a last line without its newline: drop it.
        let complete = match text.rfind('\n') {
            Some(i) => &text[..=i],
            None => "",
        };
        let mut lines = complete.lines();
        let Some(header) = lines.next() else {
            return Ok(Self::default());
        };
        let names: Vec<String> = header.split(',').map(str::to_string).collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
            let row = row.map_err(|e| format!("{} line {}: {e}", path.display(), i + 2))?;
            if row.len() != names.len() {
                return Err(format!(
                    "{} line {}: {} cells, header has {}",
                    path.display(),
                    i + 2,
                    row.len(),
                    names.len()
                ));
            }
            rows.push(row);
        }
        Ok(Self::from_rows(names, rows))
    }

    /// A table of `rows` under the column `names` (each row as long as `names`, as
    /// [`Self::read`] makes them).
    pub fn from_rows(names: Vec<String>, rows: Vec<Vec<f64>>) -> Self {
        let index = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        Self { names, rows, index }
    }

    /// Index of column `name`.
    pub fn col(&self, name: &str) -> Result<usize, String> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| format!("record has no column `{name}`"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_exactly() {
        let dir = std::env::temp_dir().join(format!("zulu_record_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (bin, path) = (dir.join("t.rec"), dir.join("t.csv"));
        let mut sink = zulu_runtime::record::RecordSink::spawn(&bin, 4, true).unwrap();
        let msgs: Vec<zulu_msgs::PlantTruth> = (0..100)
            .map(|k| zulu_msgs::PlantTruth {
                seq: k,
                alt_ft: 0.1 * k as f64 + 1e-17,
                ..Default::default()
            })
            .collect();
        for m in &msgs {
            assert!(sink.push(*m));
        }
        assert_eq!(sink.finish().unwrap(), 100);
        crate::record_csv::record_to_csv::<zulu_msgs::PlantTruth>(&bin, &path).unwrap();
        let t = Table::read(&path).unwrap();
        let (seq, alt) = (t.col("seq").unwrap(), t.col("alt_ft").unwrap());
        assert_eq!(t.rows.len(), 100);
        for (row, m) in t.rows.iter().zip(&msgs) {
            assert_eq!(row[seq], m.seq as f64);
            assert_eq!(row[alt].to_bits(), m.alt_ft.to_bits());
        }
        assert!(t.col("pos_eci_ft.2").is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
