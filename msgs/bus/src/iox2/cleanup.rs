//! The per-run prefix of every iceoryx2 file, the removal of a finished run's files, and of
//! the files of runs that died without removing theirs (a SIGKILLed launcher).
//!
//! Each live run holds a lock on `<LOCK_DIR>/<prefix>.lock` ([`RunPrefix::lock`], a
//! `flock` its processes hold too): a lock file nobody holds names a dead run. A unique
//! prefix (`zulu_<launcher pid>_<ns>_`) without a lock file is a dead run's when its pid is.

use std::path::{Path, PathBuf};

use iceoryx2::prelude::*;

/// Where POSIX shared memory lives on Linux.
const SHM_DIR: &str = "/dev/shm";
/// iceoryx2's root directory (node and service description files): on tmpfs, not iceoryx2's
/// default `/tmp/iceoryx2/`. iceoryx2 writes and `fsync`s a file for every node, service and
/// port; on a disk-backed `/tmp` (ext4 on this VM) that cost 2-8 ms per endpoint and made the
/// five endpoints of a process take 20-50 ms of start-up; on tmpfs the `fsync` is free
/// (0.1-0.3 ms per endpoint). The files are as short-lived as the run, so nothing is lost.
pub const ROOT_DIR: &str = "/dev/shm/zulu_iceoryx2/";
/// The runs' prefix locks. Its name starts with `.`, which no prefix does, so no prefix's
/// removal ever matches it; `/dev/shm` itself is scanned for files only.
pub const LOCK_DIR: &str = "/dev/shm/zulu_iceoryx2/.run_locks/";
/// Longest prefix accepted (iceoryx2 file names are limited; leave room for its suffixes).
const MAX_PREFIX_LEN: usize = 48;

/// Why a run prefix, or the iceoryx2 configuration made from it, was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PrefixError {
    /// Not 1 to 48 characters of `[A-Za-z0-9_-]`.
    #[error(
        "iceoryx2 prefix '{prefix}' must be 1 to {MAX_PREFIX_LEN} characters of [A-Za-z0-9_-]"
    )]
    Invalid { prefix: String },
    /// iceoryx2 refused [`ROOT_DIR`] as its root path.
    #[error("iceoryx2 root directory {ROOT_DIR}: {source:?}")]
    RootDir {
        #[source]
        source: SemanticStringError,
    },
    /// iceoryx2 refused the prefix as a file name.
    #[error("iceoryx2 prefix '{prefix}': {source:?}")]
    FileName {
        prefix: String,
        #[source]
        source: SemanticStringError,
    },
}

/// The file-name prefix of one run: every iceoryx2 file the run creates starts with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunPrefix(String);

impl RunPrefix {
    /// A prefix from the run's name: ASCII letters, digits, `_` and `-`, 1 to 48 characters.
    pub fn new(prefix: &str) -> Result<Self, PrefixError> {
        let ok_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if prefix.is_empty() || prefix.len() > MAX_PREFIX_LEN || !prefix.chars().all(ok_char) {
            return Err(PrefixError::Invalid {
                prefix: prefix.to_string(),
            });
        }
        Ok(Self(prefix.to_string()))
    }

    /// A prefix no other run on this machine uses: `zulu_<pid>_<ns>_`.
    pub fn unique() -> Self {
        let ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        Self(format!(
            "zulu_{}_{}_",
            std::process::id(),
            ns % 1_000_000_000_000
        ))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The iceoryx2 configuration of this run: the default one with the run's prefix and
    /// [`ROOT_DIR`] as the root directory.
    pub fn iceoryx2_config(&self) -> Result<Config, PrefixError> {
        let mut config = Config::default();
        let root = iceoryx2_bb_system_types::path::Path::new(ROOT_DIR.as_bytes())
            .map_err(|source| PrefixError::RootDir { source })?;
        config.global.set_root_path(&root);
        config.global.prefix =
            FileName::new(self.0.as_bytes()).map_err(|source| PrefixError::FileName {
                prefix: self.0.clone(),
                source,
            })?;
        Ok(config)
    }

    /// The iceoryx2 root directory (node and service descriptions).
    fn root_dir() -> &'static Path {
        Path::new(ROOT_DIR)
    }

    /// Deletes every file of this run in `/dev/shm` and under the iceoryx2 root directory,
    /// but those that also start with a live run's longer prefix (theirs, not ours). Call it
    /// once all processes of the run have exited; returns how many were removed.
    pub fn remove_files(&self) -> usize {
        let live = live_prefixes();
        self.files()
            .iter()
            .filter(|p| !shadowed(&self.0, &live, p))
            .filter(|p| {
                if p.is_dir() {
                    std::fs::remove_dir_all(p).is_ok()
                } else {
                    std::fs::remove_file(p).is_ok()
                }
            })
            .count()
    }

    /// Takes this prefix's run lock: `Busy` if a live run uses the prefix. Hold it from
    /// before the run's processes start until after [`Self::remove_files`].
    pub fn lock(&self) -> Result<crate::run_lock::RunLock, crate::run_lock::LockError> {
        let io = |source| crate::run_lock::LockError::Io {
            path: PathBuf::from(LOCK_DIR),
            source,
        };
        std::fs::create_dir_all(LOCK_DIR).map_err(io)?;
        let lock = crate::run_lock::RunLock::acquire(
            &Self::lock_path(&self.0),
            &format!("iceoryx2 prefix {}", self.0),
        )?;
        // iceoryx2 tells a run's files by their prefix alone: with two live prefixes one of
        // which starts with the other, the shorter run's listing and clean-up would take the
        // longer one's files for its own. Refused, whichever of the two came first.
        let overlap = live_prefixes().into_iter().find(|other| {
            other != &self.0 && (other.starts_with(&self.0) || self.0.starts_with(other.as_str()))
        });
        if let Some(other) = overlap {
            drop(lock);
            let path = Self::lock_path(&other);
            let holder = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| t.trim().parse().ok());
            return Err(crate::run_lock::LockError::Busy {
                what: format!(
                    "iceoryx2 prefix {} overlaps the prefix {other} of a live run, so it",
                    self.0
                ),
                path,
                holder,
            });
        }
        Ok(lock)
    }

    fn lock_path(prefix: &str) -> PathBuf {
        Path::new(LOCK_DIR).join(format!("{prefix}.lock"))
    }

    /// Removes the files of every dead run: a prefix whose lock file nobody holds, and a
    /// unique prefix without a lock file whose launcher pid is gone. Files that also match a
    /// live run's longer prefix are left alone. Returns the prefixes cleaned.
    pub fn remove_stale_runs() -> Vec<String> {
        let (live, locked) = lock_files();
        let mut dead = locked;
        let mut found = Vec::new();
        collect_unique_prefixes(Path::new(SHM_DIR), false, &mut found);
        collect_unique_prefixes(Self::root_dir(), true, &mut found);
        found.sort();
        found.dedup();
        for (prefix, pid) in found {
            let known = live.contains(&prefix) || dead.contains(&prefix);
            if !known && !Path::new("/proc").join(pid.to_string()).exists() {
                dead.push(prefix);
            }
        }
        let mut cleaned = Vec::new();
        for prefix in dead {
            // Taken before anything is removed: a run starting with this prefix right now
            // either holds it (and this skips) or waits for the removal to finish.
            let Ok(lock) =
                crate::run_lock::RunLock::acquire(&Self::lock_path(&prefix), "iceoryx2 prefix")
            else {
                continue;
            };
            let run = RunPrefix(prefix.clone());
            for p in run.files().iter().filter(|p| !shadowed(&prefix, &live, p)) {
                let _ = if p.is_dir() {
                    std::fs::remove_dir_all(p)
                } else {
                    std::fs::remove_file(p)
                };
            }
            drop(lock);
            cleaned.push(prefix);
        }
        cleaned
    }

    /// The run's files that exist right now (for tests and diagnostics).
    pub fn files(&self) -> Vec<PathBuf> {
        let mut out = Vec::new();
        collect_prefixed(Path::new(SHM_DIR), &self.0, false, &mut out);
        collect_prefixed(Self::root_dir(), &self.0, true, &mut out);
        out
    }
}

/// The prefixes of the lock files in [`LOCK_DIR`]: (held by a live run, held by nobody).
fn lock_files() -> (Vec<String>, Vec<String>) {
    let (mut live, mut free) = (Vec::new(), Vec::new());
    if let Ok(entries) = std::fs::read_dir(LOCK_DIR) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(prefix) = name.strip_suffix(".lock") else {
                continue;
            };
            if crate::run_lock::RunLock::is_held(&e.path()) {
                live.push(prefix.to_string());
            } else {
                free.push(prefix.to_string());
            }
        }
    }
    (live, free)
}

/// The prefixes of the live runs (their lock held; this process's own lock counts too).
fn live_prefixes() -> Vec<String> {
    lock_files().0
}

/// Whether the file `p`, which starts with `prefix`, is a live run's with a longer prefix.
fn shadowed(prefix: &str, live: &[String], p: &Path) -> bool {
    let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
    live.iter().any(|l| {
        l.len() > prefix.len()
            && l.starts_with(prefix)
            && name.as_deref().is_some_and(|n| n.starts_with(l.as_str()))
    })
}

/// `zulu_<pid>_<ns>_` at the start of `name` ([`RunPrefix::unique`]): the prefix and pid.
fn unique_prefix_of(name: &str) -> Option<(String, u32)> {
    let rest = name.strip_prefix("zulu_")?;
    let (pid, rest) = rest.split_once('_')?;
    let (ns, _) = rest.split_once('_')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(pid) || !digits(ns) {
        return None;
    }
    Some((format!("zulu_{pid}_{ns}_"), pid.parse().ok()?))
}

fn collect_unique_prefixes(dir: &Path, recurse: bool, out: &mut Vec<(String, u32)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let is_dir = entry.file_type().map(|t| t.is_dir()).unwrap_or(false);
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(found) = unique_prefix_of(&name) {
            out.push(found);
        } else if is_dir && recurse && !name.starts_with('.') {
            collect_unique_prefixes(&entry.path(), recurse, out);
        }
    }
}

/// The entries of `dir` whose names start with `prefix`; with `recurse`, also in its
/// subdirectories (but the lock directory, named with a leading `.`). Without `recurse`
/// (`/dev/shm` itself) files only: a prefix such as `zulu` must never match a directory
/// there (the iceoryx2 root directory).
fn collect_prefixed(dir: &Path, prefix: &str, recurse: bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let is_dir = entry.file_type().map(|t| t.is_dir()).unwrap_or(false);
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || (is_dir && !recurse) {
            continue;
        }
        if name.starts_with(prefix) {
            out.push(path);
        } else if is_dir && recurse {
            collect_prefixed(&path, prefix, recurse, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_prefixes_are_recognised_with_their_pid() {
        assert_eq!(
            unique_prefix_of("zulu_123_456_iox2_abc"),
            Some(("zulu_123_456_".into(), 123))
        );
        assert_eq!(unique_prefix_of("zulu_123_456"), None);
        assert_eq!(unique_prefix_of("zulu_12a_456_x"), None);
        assert_eq!(unique_prefix_of("mine_1_2_x"), None);
    }

    /// A dead run's files (its lock file unheld, as after a SIGKILL) are removed by the
    /// next cleanup; a live run's (lock held) are not, even when the dead prefix is a
    /// prefix of the live one.
    #[test]
    fn stale_runs_are_removed_and_live_ones_kept() {
        let tag = std::process::id();
        let dead = RunPrefix::new(&format!("zulutest{tag}")).unwrap();
        let live = RunPrefix::new(&format!("zulutest{tag}x")).unwrap();
        std::fs::create_dir_all(Path::new(ROOT_DIR).join("nodes")).unwrap();
        let dead_file = Path::new(SHM_DIR).join(format!("{}_seg", dead.as_str()));
        let dead_node = Path::new(ROOT_DIR)
            .join("nodes")
            .join(format!("{}_n", dead.as_str()));
        let live_file = Path::new(SHM_DIR).join(format!("{}_seg", live.as_str()));
        for f in [&dead_file, &dead_node, &live_file] {
            std::fs::write(f, b"x").unwrap();
        }
        let live_lock = live.lock().unwrap();
        // The dead run's lock file as a SIGKILLed holder leaves it: there, held by nobody
        // (the kernel drops a flock with its holder's last descriptor; nobody unlinked it).
        std::fs::create_dir_all(LOCK_DIR).unwrap();
        let fd_path = RunPrefix::lock_path(dead.as_str());
        std::fs::write(&fd_path, b"1\n").unwrap();
        assert!(!crate::run_lock::RunLock::is_held(&fd_path));
        let cleaned = RunPrefix::remove_stale_runs();
        assert!(cleaned.contains(&dead.as_str().to_string()), "{cleaned:?}");
        assert!(!cleaned.contains(&live.as_str().to_string()));
        assert!(
            !dead_file.exists() && !dead_node.exists(),
            "dead run's files removed"
        );
        assert!(!fd_path.exists(), "dead run's lock file removed");
        assert!(live_file.exists(), "the live run's file is kept");
        assert!(matches!(
            live.lock(),
            Err(crate::run_lock::LockError::Busy { .. })
        ));
        drop(live_lock);
        live.remove_files();
    }

    /// Two live runs whose prefixes overlap (one starts with the other) are never both
    /// started, whichever came first; a run's clean-up leaves a longer live prefix's files.
    #[test]
    fn overlapping_prefixes_are_refused_and_clean_up_keeps_the_longer_live_runs_files() {
        let tag = std::process::id();
        let short = RunPrefix::new(&format!("zuluovl{tag}")).unwrap();
        let long = RunPrefix::new(&format!("zuluovl{tag}_long")).unwrap();
        let long_lock = long.lock().unwrap();
        let e = short.lock().unwrap_err().to_string();
        assert!(
            e.contains("overlaps the prefix") && e.contains(long.as_str()),
            "{e}"
        );
        drop(long_lock);
        let short_lock = short.lock().unwrap();
        let e = long.lock().unwrap_err().to_string();
        assert!(e.contains(short.as_str()), "{e}");
        drop(short_lock);

        // The short run ends while the long one (started when the short was gone) flies.
        let long_lock = long.lock().unwrap();
        let long_file = Path::new(SHM_DIR).join(format!("{}_seg", long.as_str()));
        let short_file = Path::new(SHM_DIR).join(format!("{}_seg", short.as_str()));
        for f in [&long_file, &short_file] {
            std::fs::write(f, b"x").unwrap();
        }
        assert_eq!(short.remove_files(), 1);
        assert!(!short_file.exists() && long_file.exists());
        drop(long_lock);
        assert_eq!(long.remove_files(), 1);
    }
}
