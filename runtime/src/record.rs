//! Run records: each process records what it sends, one binary record (CDR messages) per
//! row, from a non-real-time thread fed through a bounded lock-free SPSC queue (rtrb). After
//! the run the launcher (the harness) decodes them into CSV record files and merges those by
//! `seq` (flight.csv, summary.json).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use crate::record_file::RecordRow;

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
    /// the harness's `record_csv::RECORDS`). `lossless`: [`Self::push`] waits for room (lockstep: every
    /// row must be kept); otherwise a full queue drops the sample and counts it.
    pub fn spawn(path: &Path, capacity: usize, lossless: bool) -> std::io::Result<Self> {
        let (tx, mut rx) = rtrb::RingBuffer::<T>::new(capacity);
        let file = std::fs::File::create(path)?;
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Never in a real-time loop's way (the thread inherits the loop's SCHED_FIFO).
                crate::leave_realtime();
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
