//! Run records: each process records what it sends, one binary record (CDR messages) per
//! row, from a non-real-time thread fed through a bounded lock-free SPSC queue (rtrb). After
//! the run the launcher decodes them into CSV record files (`record_csv.rs`) and merges
//! those by `seq` (flight.csv, summary.json).
//!
//! CSV columns are the row's serde fields flattened with `.` (`telemetry.seq`,
//! `pos_eci_ft.0`); numbers are written in Rust's shortest round-trip form, so the same
//! values give the same bytes and reading them back gives the same `f64`.

use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use serde::Serialize;

use crate::record_file::RecordRow;

/// Flattens a serde value into (column, text) pairs.
fn flatten(prefix: &str, v: &serde_json::Value, names: &mut Vec<String>, vals: &mut Vec<String>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        serde_json::Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| flatten(&join(k), x, names, vals)),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| flatten(&join(&i.to_string()), x, names, vals)),
        serde_json::Value::Bool(b) => {
            names.push(prefix.to_string());
            vals.push(if *b { "1".into() } else { "0".into() });
        }
        serde_json::Value::Number(n) => {
            names.push(prefix.to_string());
            vals.push(match n.as_f64() {
                Some(f) if n.is_f64() => format!("{f:?}"),
                _ => n.to_string(),
            });
        }
        other => {
            names.push(prefix.to_string());
            vals.push(other.to_string());
        }
    }
}

/// Column names and texts of one message.
pub fn columns<T: Serialize>(msg: &T) -> (Vec<String>, Vec<String>) {
    let (mut names, mut vals) = (Vec::new(), Vec::new());
    let v = serde_json::to_value(msg).unwrap_or(serde_json::Value::Null);
    flatten("", &v, &mut names, &mut vals);
    (names, vals)
}

/// How long a recorder with nothing to write waits before it looks again. Each wake-up takes
/// a CPU from one of the two loops for a context switch, so it batches: at lockstep speed
/// (~6 us per frame) 4 ms is ~700 rows, a sixth of the queue; `finish` and a full lossless
/// queue wake it at once.
const RECORDER_IDLE_WAIT: std::time::Duration = std::time::Duration::from_millis(4);

/// The producer side of a record file, owned by a process's loop: the loop pushes the row
/// struct into a bounded lock-free queue; the recorder thread CDR-encodes it into the binary
/// record file (`record_file.rs`). The CSV text is made on the ground (`record_csv.rs`).
pub struct RecordSink<T: RecordRow> {
    tx: rtrb::Producer<T>,
    lossless: bool,
    dropped: u64,
    writer: Option<JoinHandle<std::io::Result<u64>>>,
    path: PathBuf,
}

impl<T: RecordRow> RecordSink<T> {
    /// Starts the writer thread of the binary record file `path` (`<stem>.rec`, see
    /// `record_csv::RECORDS`). `lossless`: [`Self::push`] waits for room (lockstep: every
    /// row must be kept); otherwise a full queue drops the sample and counts it.
    pub fn spawn(path: &Path, capacity: usize, lossless: bool) -> std::io::Result<Self> {
        let (tx, mut rx) = rtrb::RingBuffer::<T>::new(capacity);
        let file = std::fs::File::create(path)?;
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Never in a real-time loop's way (the thread inherits the loop's SCHED_FIFO).
                crate::proc::leave_realtime();
                let mut out = BufWriter::with_capacity(1 << 20, file);
                crate::record_file::write_header::<T>(&mut out)?;
                let mut rows = 0u64;
                // One buffer for every row: no allocation per message once it has grown.
                let mut buf = Vec::with_capacity(4096);
                loop {
                    let mut any = false;
                    while let Ok(msg) = rx.pop() {
                        buf.clear();
                        msg.encode(&mut buf).map_err(std::io::Error::other)?;
                        out.write_all(&buf)?;
                        rows += 1;
                        any = true;
                    }
                    if !any {
                        if rx.is_abandoned() && rx.is_empty() {
                            break;
                        }
                        std::thread::park_timeout(RECORDER_IDLE_WAIT);
                    }
                }
                out.flush()?;
                Ok(rows)
            })?;
        Ok(Self {
            tx,
            lossless,
            dropped: 0,
            writer: Some(writer),
            path: path.to_path_buf(),
        })
    }

    /// Queues one row; never blocks unless the sink is lossless. Returns false if dropped.
    pub fn push(&mut self, msg: T) -> bool {
        let mut msg = msg;
        loop {
            match self.tx.push(msg) {
                Ok(()) => return true,
                Err(rtrb::PushError::Full(back)) if self.lossless => {
                    msg = back;
                    // Lockstep only (real time drops instead): the writer may be idle-waiting.
                    if let Some(w) = &self.writer {
                        w.thread().unpark();
                    }
                    std::thread::yield_now();
                }
                Err(rtrb::PushError::Full(_)) => {
                    self.dropped += 1;
                    return false;
                }
            }
        }
    }

    /// Rows dropped because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Closes the queue, waits for the writer to drain it; returns the rows written.
    pub fn finish(mut self) -> std::io::Result<u64> {
        let writer = self.writer.take();
        let path = self.path.clone();
        drop(self);
        match writer {
            Some(w) => {
                // The queue is closed: wake the writer from its idle wait to drain it.
                w.thread().unpark();
                w.join().map_err(|_| {
                    std::io::Error::other(format!("recorder of {} panicked", path.display()))
                })?
            }
            None => Ok(0),
        }
    }
}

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
        let mut sink = RecordSink::spawn(&bin, 4, true).unwrap();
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
