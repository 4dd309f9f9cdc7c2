//! Record files read back on the ground: CSV tables of numbers by column name.
//!
//! CSV columns are the row's serde fields flattened with `.` (`telemetry.seq`,
//! `pos_eci_ft.0`); numbers are written in Rust's shortest round-trip form, so the same
//! values give the same bytes and reading them back gives the same `f64`.

use std::collections::HashMap;
use std::path::Path;

pub use crate::error::TableError;

/// A record file read back: columns by name, one `f64` per cell; the sequence-number
/// columns ([`is_seq_column`]) also exactly, as `u64` ([`Table::seq_col`]): an `f64` holds
/// integers exactly only up to 2^53, and the merge matches rows by `seq`.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    index: HashMap<String, usize>,
    /// Column index -> that column's cells as `u64`, row for row.
    seqs: HashMap<usize, Vec<u64>>,
}

/// Whether column `name` is a sequence number (`seq`, `telemetry.seq`, `command.seq`, ...):
/// kept exactly as `u64` besides its `f64`.
pub fn is_seq_column(name: &str) -> bool {
    name == "seq" || name.ends_with(".seq")
}

/// The sequence-number columns of `names`, by index.
pub fn seq_columns(names: &[String]) -> Vec<usize> {
    names
        .iter()
        .enumerate()
        .filter(|(_, n)| is_seq_column(n))
        .map(|(i, _)| i)
        .collect()
}

impl Table {
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let text = std::fs::read_to_string(path).map_err(|source| TableError::Read {
            path: path.to_path_buf(),
            source,
        })?;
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
        let seq_cols = seq_columns(&names);
        let mut seqs: Vec<Vec<u64>> = vec![Vec::new(); seq_cols.len()];
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let line_no = i + 2;
            let cells: Vec<&str> = line.split(',').collect();
            // The width first: every cell below then exists.
            if cells.len() != names.len() {
                return Err(TableError::Width {
                    path: path.to_path_buf(),
                    line: line_no,
                    cells: cells.len(),
                    header: names.len(),
                });
            }
            let row: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
            let row = row.map_err(|source| TableError::Number {
                path: path.to_path_buf(),
                line: line_no,
                source,
            })?;
            for (k, &c) in seq_cols.iter().enumerate() {
                let cell = cells[c];
                let v = cell.parse::<u64>().map_err(|source| TableError::Seq {
                    path: path.to_path_buf(),
                    line: line_no,
                    column: names[c].clone(),
                    cell: cell.to_string(),
                    source,
                })?;
                seqs[k].push(v);
            }
            rows.push(row);
        }
        let seqs = seq_cols.into_iter().zip(seqs).collect();
        Ok(Self::with_seqs(names, rows, seqs))
    }

    /// A table of `rows` under the column `names` (each row as long as `names`, as
    /// [`Self::read`] makes them).
    /// Sequence-number columns come from the `f64` cells: exact only below 2^53; a table made
    /// from records uses [`Self::with_seqs`].
    pub fn from_rows(names: Vec<String>, rows: Vec<Vec<f64>>) -> Self {
        let seqs = seq_columns(&names)
            .into_iter()
            .map(|c| (c, rows.iter().map(|r| r[c] as u64).collect()))
            .collect();
        Self::with_seqs(names, rows, seqs)
    }

    /// As [`Self::from_rows`], with the sequence-number columns given exactly (column index
    /// -> its cells, row for row, for every column [`is_seq_column`] names).
    pub fn with_seqs(
        names: Vec<String>,
        rows: Vec<Vec<f64>>,
        seqs: HashMap<usize, Vec<u64>>,
    ) -> Self {
        let index = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        Self {
            names,
            rows,
            index,
            seqs,
        }
    }

    /// The sequence-number column `name`, exactly, row for row.
    pub fn seq_col(&self, name: &str) -> Result<&[u64], TableError> {
        let c = self.col(name)?;
        self.seqs
            .get(&c)
            .map(Vec::as_slice)
            .ok_or_else(|| TableError::NotSeq(name.to_string()))
    }

    /// Index of column `name`.
    pub fn col(&self, name: &str) -> Result<usize, TableError> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| TableError::NoColumn(name.to_string()))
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
        assert_eq!(t.seq_col("seq").unwrap(), (0..100).collect::<Vec<u64>>());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn seq_columns_are_exact_beyond_f64_integers() {
        let dir = std::env::temp_dir().join(format!("zulu_seq_exact_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        // 2^53 + 1 has no f64: as f64 it reads back as 2^53, the seq before it.
        let big = (1u64 << 53) + 1;
        std::fs::write(&path, format!("seq,x\n{}\n{big},2\n", "9007199254740992,1")).unwrap();
        let t = Table::read(&path).unwrap();
        assert_eq!(t.seq_col("seq").unwrap(), [big - 1, big]);
        assert_eq!(
            t.rows[0][0], t.rows[1][0],
            "the f64 cells cannot tell them apart"
        );
        assert!(t.seq_col("x").is_err());
        std::fs::write(&path, "seq,x\n-1,1\n").unwrap();
        let e = Table::read(&path).unwrap_err();
        assert!(e.to_string().contains("not a sequence number"), "{e}");
        assert!(
            matches!(&e, TableError::Seq { line: 2, column, .. } if column == "seq"),
            "{e:?}"
        );
        std::fs::write(&path, "seq,x\n1,2\n2\n").unwrap();
        let e = Table::read(&path).unwrap_err();
        assert!(
            matches!(
                e,
                TableError::Width {
                    line: 3,
                    cells: 1,
                    header: 2,
                    ..
                }
            ),
            "{e:?}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
