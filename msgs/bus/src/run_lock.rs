//! Advisory locks of a run's shared resources (`flock(2)` on a lock file): a run's output
//! directory and its iceoryx2 prefix. The kernel releases a `flock` when the last file
//! descriptor of its open file goes, however the holder ends (SIGKILL included), so a lock
//! file nobody holds is a dead run's, and a held one is a live run's.
//!
//! `zulu fly` hands its lock descriptors to its children (they are inherited across
//! `exec`): a lock outlives a SIGKILLed launcher until its children are gone too.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::fd::{AsRawFd, RawFd};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Why a lock was not taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds it.
    #[error("{what} is in use by another run ({}, lock {}): wait for it to end or choose another", holder_text(*.holder), .path.display())]
    Busy {
        what: String,
        path: PathBuf,
        holder: Option<u32>,
    },
    #[error("cannot lock {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn holder_text(pid: Option<u32>) -> String {
    pid.map_or_else(|| "pid unknown".into(), |p| format!("zulu pid {p}"))
}

/// A held lock; released (and its file removed) on drop.
#[derive(Debug)]
pub struct RunLock {
    file: File,
    path: PathBuf,
}

impl RunLock {
    /// Takes the lock at `path` (created if missing) without waiting: `Busy` if a live
    /// process holds it. `what` names the resource in the error ("output directory runs/x").
    /// Writes this process's pid into the file for the error of the next one.
    pub fn acquire(path: &Path, what: &str) -> Result<Self, LockError> {
        let io = |source| LockError::Io {
            path: path.to_path_buf(),
            source,
        };
        // A holder that ends removes the file while holding it: the file opened here may be
        // one just removed, so the lock counts only if `path` still names it afterwards.
        for _ in 0..16 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(io)?;
            if !try_flock(&file).map_err(io)? {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(LockError::Busy {
                    what: what.to_string(),
                    path: path.to_path_buf(),
                    holder: text.trim().parse().ok(),
                });
            }
            let same = match (file.metadata(), std::fs::metadata(path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            file.set_len(0).map_err(io)?;
            file.rewind().map_err(io)?;
            writeln!(file, "{}", std::process::id()).map_err(io)?;
            return Ok(Self {
                file,
                path: path.to_path_buf(),
            });
        }
        Err(io(std::io::Error::other(
            "the lock file kept being replaced",
        )))
    }

    /// Whether a live process holds the lock at `path` (false if there is no such file).
    pub fn is_held(path: &Path) -> bool {
        let Ok(file) = File::open(path) else {
            return false;
        };
        // Taken: nobody held it (the lock goes again with `file`). An error other than
        // EWOULDBLOCK says nothing about a holder: counted as held, so nothing is removed.
        !matches!(try_flock(&file), Ok(true))
    }

    /// The lock's descriptor, for children that must hold it too (clear its FD_CLOEXEC).
    pub fn raw_fd(&self) -> RawFd {
        self.file.as_raw_fd()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Removed while still held: the next run creates a fresh file (see `acquire`).
        let _ = std::fs::remove_file(&self.path);
    }
}

/// `flock(LOCK_EX | LOCK_NB)`: Ok(true) taken, Ok(false) held by someone else.
fn try_flock(file: &File) -> std::io::Result<bool> {
    // SAFETY: flock(2) on a descriptor `file` owns; no pointers.
    let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
        Ok(false)
    } else {
        Err(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_a_second_taker_and_is_free_again_after_drop() {
        let dir = std::env::temp_dir().join(format!("zulu_run_lock_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.lock");
        let first = RunLock::acquire(&path, "test resource").unwrap();
        assert!(RunLock::is_held(&path));
        // flock locks belong to the open file: a second open in this process is refused too.
        match RunLock::acquire(&path, "test resource") {
            Err(LockError::Busy { holder, .. }) => assert_eq!(holder, Some(std::process::id())),
            other => panic!("expected Busy, got {other:?}"),
        }
        drop(first);
        assert!(!path.exists(), "released lock's file removed");
        assert!(!RunLock::is_held(&path));
        let again = RunLock::acquire(&path, "test resource").unwrap();
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
