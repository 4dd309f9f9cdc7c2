//! Run records: each process records what it sends, one binary record (CDR messages) per
//! row, from a non-real-time thread fed through a bounded lock-free SPSC queue (rtrb). After
//! the run the launcher (the harness) decodes them into CSV record files and merges those by
//! `seq` (flight.csv, summary.json).
//!
//! Guarantees (docs/flight_records.md, "Flush guarantees"):
//! - the writer hands what it wrote to the OS at least every [`FLUSH_PERIOD`] of wall clock,
//!   whatever its buffer holds, and on every way a sink ends (`finish`, drop on an error
//!   return, a signal's stop): a process killed with SIGKILL loses at most the last
//!   [`FLUSH_PERIOD`] of rows (plus what its queue held), never more;
//! - a writer that dies (an I/O error such as a full disk, a panic) never leaves the loop
//!   waiting: the queue's consumer is gone, which [`RecordSink::push`] sees on its next
//!   push (a lossless push stops waiting at once), and in a process that armed it
//!   (`install_stop_handler`) the writer's death requests the loop's stop itself, so the
//!   flight ends within a frame; `finish` then returns the writer's error, naming the file
//!   and the OS error;
//! - a writer that is alive but makes no room (blocked in a write) stops a lossless push
//!   after [`LOSSLESS_WAIT_LIMIT`], the same way.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::record_file::RecordRow;

/// How long a recorder with nothing to write waits before it looks again. Each wake-up takes
/// a CPU from one of the two loops for a context switch, so it batches: at lockstep speed
/// (~6 us per frame) 4 ms is ~700 rows, a sixth of the queue; `finish` and a full lossless
/// queue wake it at once.
const RECORDER_IDLE_WAIT: Duration = Duration::from_millis(4);

/// The longest a written row stays in the writer's buffer (wall clock): what a SIGKILL of
/// the process can lose at most. One `write(2)` a second is nothing next to the rows.
pub const FLUSH_PERIOD: Duration = Duration::from_secs(1);

/// While draining a busy queue the writer looks at the clock once per this many rows (a
/// lockstep flight never lets the queue run empty, so the flush check cannot wait for that).
const FLUSH_CHECK_ROWS: u64 = 64;

/// How long a lossless push waits for room before it gives up on a writer that is alive but
/// writes nothing (a write blocked on a hung file system). Long next to any scheduling delay
/// of the writer thread on a loaded machine (it drains 4096 rows in about a millisecond).
pub const LOSSLESS_WAIT_LIMIT: Duration = Duration::from_secs(5);

/// How long closing a sink waits for its writer to drain the queue and flush: then the sink
/// reports it stalled and the process goes on ending (the thread dies with the process).
const FINISH_WAIT_LIMIT: Duration = Duration::from_secs(10);

/// Why a record file was not written in full.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The writer's `write` or `flush` failed (ENOSPC: "disk full writing ...").
    #[error("{} writing {} in {}: {source}", io_kind(.source), file_name(.file), parent(.file))]
    Write {
        file: PathBuf,
        source: std::io::Error,
    },
    /// The writer thread panicked.
    #[error("the recorder of {} panicked", .file.display())]
    Panicked { file: PathBuf },
    /// The writer made no room (lossless push) or did not end (close) within `waited_s`.
    #[error("the recorder of {} stalled: no progress in {waited_s:.1} s", .file.display())]
    Stalled { file: PathBuf, waited_s: f64 },
}

impl RecordError {
    /// The record file concerned.
    pub fn file(&self) -> &Path {
        match self {
            RecordError::Write { file, .. }
            | RecordError::Panicked { file }
            | RecordError::Stalled { file, .. } => file,
        }
    }
}

fn io_kind(e: &std::io::Error) -> &'static str {
    match e.raw_os_error() {
        Some(libc::ENOSPC) => "disk full",
        Some(libc::EDQUOT) => "disk quota exceeded",
        Some(libc::EIO) => "I/O error",
        _ => "failed",
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
}

fn parent(p: &Path) -> String {
    p.parent()
        .map_or_else(|| ".".into(), |d| d.display().to_string())
}

/// What the writer thread ends with.
type WriterResult = Result<u64, RecordError>;

/// On the writer thread: reports its death (error return or panic) to the process, so a
/// loop that is not pushing right now still stops (`signals::recorder_failed`).
struct DeathNotice {
    clean: bool,
}

impl Drop for DeathNotice {
    fn drop(&mut self) {
        if !self.clean {
            crate::signals::recorder_failed();
        }
    }
}

/// The producer side of a record file, owned by a process's loop: the loop pushes the row
/// struct into a bounded lock-free queue; the recorder thread CDR-encodes it into the binary
/// record file (`record_file.rs`). The CSV text is made on the ground (`record_csv.rs`).
pub struct RecordSink<T: RecordRow> {
    /// `None` once closed.
    tx: Option<rtrb::Producer<T>>,
    lossless: bool,
    dropped: u64,
    /// The writer is gone (its error comes with `finish`), or a lossless push gave up on it.
    failed: bool,
    /// A lossless push waited [`LOSSLESS_WAIT_LIMIT`] in vain (seconds waited).
    stalled_s: Option<f64>,
    writer: Option<JoinHandle<WriterResult>>,
    path: PathBuf,
}

impl<T: RecordRow> RecordSink<T> {
    /// Starts the writer thread of the binary record file `path` (`<stem>.rec`, see
    /// the harness's `record_csv::RECORDS`). `lossless`: [`Self::push`] waits for room (lockstep: every
    /// row must be kept); otherwise a full queue drops the sample and counts it.
    pub fn spawn(path: &Path, capacity: usize, lossless: bool) -> std::io::Result<Self> {
        let file = std::fs::File::create(path)?;
        Self::spawn_into(path, file, capacity, lossless, FLUSH_PERIOD)
    }

    /// As [`Self::spawn`], writing into `out` (named `path` in errors), flushed at least every
    /// `flush_period`: for a writer other than a file (tests inject failing ones).
    pub fn spawn_into<W: Write + Send + 'static>(
        path: &Path,
        out: W,
        capacity: usize,
        lossless: bool,
        flush_period: Duration,
    ) -> std::io::Result<Self> {
        let (tx, mut rx) = rtrb::RingBuffer::<T>::new(capacity);
        let file = path.to_path_buf();
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Never in a real-time loop's way (the thread inherits the loop's SCHED_FIFO).
                crate::leave_realtime();
                let mut notice = DeathNotice { clean: false };
                let mut out = BufWriter::with_capacity(1 << 20, out);
                let written = write_rows(&mut rx, &mut out, flush_period);
                // What reached the buffer before a failure still goes out (best effort: the
                // failed write may fail again; the error reported is the first).
                let flushed = out.flush();
                let result = written.and_then(|rows| flushed.map(|()| rows));
                notice.clean = result.is_ok();
                // The consumer goes with this closure: the loop's next push sees it gone.
                drop(rx);
                result.map_err(|source| RecordError::Write { file, source })
            })?;
        Ok(Self {
            tx: Some(tx),
            lossless,
            dropped: 0,
            failed: false,
            stalled_s: None,
            writer: Some(writer),
            path: path.to_path_buf(),
        })
    }

    /// Queues one row; never blocks unless the sink is lossless. Returns false if the row
    /// was not queued: dropped (full queue, counted in [`Self::dropped`]) or the writer is
    /// gone ([`Self::failed`]: the loop ends, `finish` names the cause). A lossless push
    /// waits for room only while the writer is alive, and at most [`LOSSLESS_WAIT_LIMIT`].
    pub fn push(&mut self, msg: T) -> bool {
        let Some(tx) = self.tx.as_mut() else {
            return false;
        };
        if self.failed {
            self.dropped += 1;
            return false;
        }
        let mut msg = match tx.push(msg) {
            Ok(()) => return true,
            Err(rtrb::PushError::Full(back)) => back,
        };
        if !self.lossless || tx.is_abandoned() {
            self.failed |= tx.is_abandoned();
            self.dropped += 1;
            return false;
        }
        // Lockstep only (real time drops instead): the writer may be idle-waiting.
        let started = Instant::now();
        let mut spins = 0u32;
        loop {
            if let Some(w) = &self.writer {
                w.thread().unpark();
            }
            std::thread::yield_now();
            match tx.push(msg) {
                Ok(()) => return true,
                Err(rtrb::PushError::Full(back)) => msg = back,
            }
            // A dead writer never makes room: its consumer is gone with it.
            if tx.is_abandoned() {
                self.failed = true;
                self.dropped += 1;
                return false;
            }
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) && started.elapsed() >= LOSSLESS_WAIT_LIMIT {
                self.failed = true;
                self.stalled_s = Some(started.elapsed().as_secs_f64());
                self.dropped += 1;
                crate::signals::recorder_failed();
                return false;
            }
        }
    }

    /// Rows not queued: dropped because the queue was full, or pushed after the writer died.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// True once the writer is known gone (a push saw it) or stalled: the file is incomplete.
    pub fn failed(&self) -> bool {
        self.failed
            || self.tx.as_ref().is_some_and(rtrb::Producer::is_abandoned)
            || self.writer.as_ref().is_some_and(JoinHandle::is_finished)
    }

    /// The record file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Closes the queue, waits for the writer to drain and flush it; returns the rows written,
    /// or why the file is incomplete (naming the file and the OS error).
    pub fn finish(mut self) -> Result<u64, RecordError> {
        self.close()
    }

    fn close(&mut self) -> Result<u64, RecordError> {
        // Closing the queue is the writer's signal to drain it and end.
        drop(self.tx.take());
        let Some(w) = self.writer.take() else {
            return Ok(0);
        };
        // The queue is closed: wake the writer from its idle wait to drain it.
        w.thread().unpark();
        let started = Instant::now();
        while !w.is_finished() {
            if started.elapsed() >= FINISH_WAIT_LIMIT {
                // Detached: it dies with the process.
                return Err(RecordError::Stalled {
                    file: self.path.clone(),
                    waited_s: started.elapsed().as_secs_f64(),
                });
            }
            w.thread().unpark();
            std::thread::sleep(Duration::from_millis(1));
        }
        let written = w.join().map_err(|_| RecordError::Panicked {
            file: self.path.clone(),
        })?;
        match (written, self.stalled_s) {
            (Err(e), _) => Err(e),
            // The writer came back after a lossless push gave up: rows are missing anyway.
            (Ok(_), Some(waited_s)) => Err(RecordError::Stalled {
                file: self.path.clone(),
                waited_s,
            }),
            (Ok(rows), None) => Ok(rows),
        }
    }
}

/// A sink dropped without `finish` (an error return, a panic of the loop) still drains and
/// flushes its queue: the rows up to the failure are the ones worth having.
impl<T: RecordRow> Drop for RecordSink<T> {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = self.close();
        }
    }
}

/// The writer thread's work: the header, then every row queued, until the queue is closed
/// and empty. Flushes at least every `flush_period` while rows come.
fn write_rows<T: RecordRow, W: Write>(
    rx: &mut rtrb::Consumer<T>,
    out: &mut BufWriter<W>,
    flush_period: Duration,
) -> std::io::Result<u64> {
    crate::record_file::write_header::<T>(out)?;
    // The header goes out at once: a process killed early leaves a readable (empty) file.
    out.flush()?;
    let mut last_flush = Instant::now();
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
            if rows.is_multiple_of(FLUSH_CHECK_ROWS) && last_flush.elapsed() >= flush_period {
                out.flush()?;
                last_flush = Instant::now();
            }
        }
        if !out.buffer().is_empty() && last_flush.elapsed() >= flush_period {
            out.flush()?;
            last_flush = Instant::now();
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};
    use zulu_msgs::Health;

    /// What the sink's writer handed to its output (past the BufWriter): the bytes written
    /// and the number of `flush` calls; fails with `fail` once `limit` bytes are in.
    #[derive(Clone, Default)]
    struct Probe {
        bytes: Arc<Mutex<Vec<u8>>>,
        limit: Option<usize>,
        fail: Option<i32>,
        panic_at_write: bool,
    }

    impl Write for Probe {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            assert!(!self.panic_at_write, "injected writer panic");
            let mut bytes = self.bytes.lock().unwrap();
            if let Some(limit) = self.limit {
                if bytes.len() + b.len() > limit {
                    return Err(std::io::Error::from_raw_os_error(
                        self.fail.unwrap_or(libc::ENOSPC),
                    ));
                }
            }
            bytes.extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn row(seq: u64) -> Health {
        Health {
            seq,
            ..Default::default()
        }
    }

    /// Header plus `rows` rows of [`row`], as the file would hold them.
    fn file_bytes(rows: u64) -> Vec<u8> {
        let mut out = Vec::new();
        crate::record_file::write_header::<Health>(&mut out).unwrap();
        for k in 0..rows {
            row(k).encode(&mut out).unwrap();
        }
        out
    }

    fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
        // Bounded, generous: the writer thread only has to be scheduled once.
        let t0 = Instant::now();
        while !cond() {
            assert!(t0.elapsed() < Duration::from_secs(30), "never: {what}");
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// A full disk kills the writer: a lossless push (the lockstep sink that used to spin
    /// forever on the full queue) returns, every later push says the row was not queued,
    /// and `finish` names the file and the OS error; what fit before the failure was
    /// written (the header at least).
    #[test]
    fn a_dead_writer_never_blocks_a_lossless_push_and_finish_names_the_cause() {
        let header_len = file_bytes(0).len();
        let probe = Probe {
            limit: Some(header_len + 10),
            ..Default::default()
        };
        let path = Path::new("/runs/x/plant_truth.rec");
        let mut sink =
            RecordSink::<Health>::spawn_into(path, probe.clone(), 4, true, Duration::ZERO).unwrap();
        let mut queued = 0u64;
        // Far more rows than the queue holds: without the dead-writer check the lossless
        // push would wait forever for room that never comes.
        for k in 0..10_000 {
            if sink.push(row(k)) {
                queued += 1;
            }
        }
        assert!(sink.failed(), "the sink knows its writer is gone");
        assert!(queued < 10_000, "rows after the death are not queued");
        assert_eq!(sink.dropped(), 10_000 - queued);
        let err = sink.finish().unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with("disk full writing plant_truth.rec in /runs/x: "),
            "{text}"
        );
        assert!(text.contains("os error 28"), "{text}");
        assert_eq!(err.file(), path);
        assert_eq!(&probe.bytes.lock().unwrap()[..], &file_bytes(0)[..]);
    }

    /// Another OS error is named as it is.
    #[test]
    fn an_io_error_is_reported_with_its_os_error() {
        let probe = Probe {
            limit: Some(0),
            fail: Some(libc::EIO),
            ..Default::default()
        };
        let sink = RecordSink::<Health>::spawn_into(
            Path::new("/d/fsw_health.rec"),
            probe,
            4,
            true,
            FLUSH_PERIOD,
        )
        .unwrap();
        let text = sink.finish().unwrap_err().to_string();
        assert!(
            text.starts_with("I/O error writing fsw_health.rec in /d: "),
            "{text}"
        );
    }

    /// A writer that panics is a dead writer too: pushes return, `finish` says it panicked.
    #[test]
    fn a_panicking_writer_never_blocks_a_push() {
        let probe = Probe {
            panic_at_write: true,
            ..Default::default()
        };
        let mut sink = RecordSink::<Health>::spawn_into(
            Path::new("/d/fsw_record.rec"),
            probe,
            4,
            true,
            FLUSH_PERIOD,
        )
        .unwrap();
        for k in 0..1000 {
            sink.push(row(k));
        }
        assert!(sink.failed());
        let err = sink.finish().unwrap_err();
        assert!(matches!(err, RecordError::Panicked { .. }), "{err}");
    }

    /// Rows reach the output within the flush period without `finish`: with a zero period
    /// they are out as soon as the writer has them; with an hour's period (and less than
    /// the buffer), only the header is, until the sink closes.
    #[test]
    fn rows_are_flushed_by_the_period_not_by_the_buffer_filling() {
        let eager = Probe::default();
        let mut sink = RecordSink::<Health>::spawn_into(
            Path::new("/d/a.rec"),
            eager.clone(),
            64,
            true,
            Duration::ZERO,
        )
        .unwrap();
        for k in 0..5 {
            assert!(sink.push(row(k)));
        }
        let want = file_bytes(5);
        wait_for("the five rows flushed", || {
            *eager.bytes.lock().unwrap() == want
        });

        let lazy = Probe::default();
        let mut sink2 = RecordSink::<Health>::spawn_into(
            Path::new("/d/b.rec"),
            lazy.clone(),
            64,
            true,
            Duration::from_secs(3600),
        )
        .unwrap();
        for k in 0..5 {
            assert!(sink2.push(row(k)));
        }
        // The queue drained into the writer's buffer, not to the output.
        wait_for("the queue drained", || {
            sink2.tx.as_ref().unwrap().slots() == 64
        });
        assert_eq!(*lazy.bytes.lock().unwrap(), file_bytes(0));
        assert_eq!(sink2.finish().unwrap(), 5);
        assert_eq!(*lazy.bytes.lock().unwrap(), want);
        assert_eq!(sink.finish().unwrap(), 5);
    }

    /// A sink dropped without `finish` (an error return of the loop) still writes its rows.
    #[test]
    fn a_dropped_sink_drains_and_flushes() {
        let probe = Probe::default();
        let mut sink = RecordSink::<Health>::spawn_into(
            Path::new("/d/c.rec"),
            probe.clone(),
            8,
            true,
            Duration::from_secs(3600),
        )
        .unwrap();
        for k in 0..100 {
            assert!(sink.push(row(k)));
        }
        drop(sink);
        assert_eq!(*probe.bytes.lock().unwrap(), file_bytes(100));
    }
}
