//! The per-run prefix of every iceoryx2 file, and the removal of a finished run's files.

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
/// Longest prefix accepted (iceoryx2 file names are limited; leave room for its suffixes).
const MAX_PREFIX_LEN: usize = 48;

/// The file-name prefix of one run: every iceoryx2 file the run creates starts with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunPrefix(String);

impl RunPrefix {
    /// A prefix from the run's name: ASCII letters, digits, `_` and `-`, 1 to 48 characters.
    pub fn new(prefix: &str) -> Result<Self, String> {
        let ok_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if prefix.is_empty() || prefix.len() > MAX_PREFIX_LEN || !prefix.chars().all(ok_char) {
            return Err(format!(
                "iceoryx2 prefix '{prefix}' must be 1 to {MAX_PREFIX_LEN} characters of [A-Za-z0-9_-]"
            ));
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
    pub fn iceoryx2_config(&self) -> Result<Config, String> {
        let mut config = Config::default();
        let root = iceoryx2_bb_system_types::path::Path::new(ROOT_DIR.as_bytes())
            .map_err(|e| format!("iceoryx2 root directory {ROOT_DIR}: {e:?}"))?;
        config.global.set_root_path(&root);
        config.global.prefix = FileName::new(self.0.as_bytes())
            .map_err(|e| format!("iceoryx2 prefix '{}': {e:?}", self.0))?;
        Ok(config)
    }

    /// The iceoryx2 root directory (node and service descriptions).
    fn root_dir() -> &'static Path {
        Path::new(ROOT_DIR)
    }

    /// Deletes every file of this run in `/dev/shm` and under the iceoryx2 root directory.
    /// Call it once all processes of the run have exited; returns how many were removed.
    pub fn remove_files(&self) -> usize {
        let mut removed = remove_prefixed(Path::new(SHM_DIR), &self.0, false);
        removed += remove_prefixed(Self::root_dir(), &self.0, true);
        removed
    }

    /// The run's files that exist right now (for tests and diagnostics).
    pub fn files(&self) -> Vec<PathBuf> {
        let mut out = Vec::new();
        collect_prefixed(Path::new(SHM_DIR), &self.0, false, &mut out);
        collect_prefixed(Self::root_dir(), &self.0, true, &mut out);
        out
    }
}

fn collect_prefixed(dir: &Path, prefix: &str, recurse: bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let is_dir = entry.file_type().map(|t| t.is_dir()).unwrap_or(false);
        if entry.file_name().to_string_lossy().starts_with(prefix) {
            out.push(path);
        } else if is_dir && recurse {
            collect_prefixed(&path, prefix, recurse, out);
        }
    }
}

fn remove_prefixed(dir: &Path, prefix: &str, recurse: bool) -> usize {
    let mut found = Vec::new();
    collect_prefixed(dir, prefix, recurse, &mut found);
    found
        .iter()
        .filter(|p| {
            if p.is_dir() {
                std::fs::remove_dir_all(p).is_ok()
            } else {
                std::fs::remove_file(p).is_ok()
            }
        })
        .count()
}
