//! Messages from a loop to stderr without the loop ever writing to a file descriptor: the
//! loop pushes into a bounded lock-free SPSC queue (rtrb) and a non-real-time thread prints.

use std::io::Write;
use std::thread::JoinHandle;

/// Writes `line` and its newline to stderr in one `write`, so the lines of the `plant` and
/// `fsw` processes, which share the launcher's stderr, never interleave mid-line
/// (`eprintln!` may split a formatted line into several writes).
pub fn say(line: &str) {
    let mut buf = String::with_capacity(line.len() + 1);
    buf.push_str(line);
    buf.push('\n');
    let _ = std::io::stderr().lock().write_all(buf.as_bytes());
}

/// How long the printer with nothing to print waits before it looks again: its lines
/// (progress, warnings) can be that late, and it wakes a CPU of the loops less often;
/// `finish` wakes it at once.
const PRINTER_IDLE_WAIT: std::time::Duration = std::time::Duration::from_millis(10);

/// The loop's side of the stderr printer.
pub struct EventLog {
    tx: rtrb::Producer<String>,
    dropped: u64,
    printer: Option<JoinHandle<()>>,
}

impl EventLog {
    pub fn spawn(capacity: usize) -> std::io::Result<Self> {
        let (tx, mut rx) = rtrb::RingBuffer::<String>::new(capacity);
        let printer = std::thread::Builder::new()
            .name("event-log".into())
            .spawn(move || loop {
                match rx.pop() {
                    Ok(line) => say(&line),
                    Err(_) if rx.is_abandoned() => break,
                    Err(_) => std::thread::park_timeout(PRINTER_IDLE_WAIT),
                }
            })?;
        Ok(Self {
            tx,
            dropped: 0,
            printer: Some(printer),
        })
    }

    /// Queues one line; never blocks (a full queue drops the line and counts it).
    pub fn say(&mut self, line: String) {
        if self.tx.push(line).is_err() {
            self.dropped += 1;
        }
    }

    /// Lines dropped because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Prints what is queued and stops the printer.
    pub fn finish(mut self) {
        let printer = self.printer.take();
        drop(self);
        if let Some(p) = printer {
            p.thread().unpark();
            let _ = p.join();
        }
    }
}
