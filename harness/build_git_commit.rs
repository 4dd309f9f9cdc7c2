//! The commit a binary is built from, captured at build time into the `ZULU_GIT_COMMIT`
//! compile-time variable (`zulu --version`, `fsw --version`, `plant --version`, summary.json's
//! `git_commit`): shared by the build scripts of `harness`, `fsw/app` and `plant/app`.
//!
//! Value: `git rev-parse HEAD` of the workspace, with `-dirty` when a tracked file differs
//! from it; `unknown` when the workspace is not the top of a git work tree (a source tarball,
//! also one unpacked inside some other repository) or git is missing. Cargo re-runs the
//! script when HEAD, the branch, the index or any tracked file of the workspace changes, so
//! the flag follows edits (at the cost of rebuilding the crate).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Prints the `cargo:` lines: the variable and what to re-run on.
pub fn emit() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = manifest.ancestors().find(|d| {
        std::fs::read_to_string(d.join("Cargo.toml")).is_ok_and(|t| t.contains("[workspace]"))
    });
    let commit = root.and_then(commit_of).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=ZULU_GIT_COMMIT={commit}");
    // Without any rerun-if-changed line cargo would re-run on every change in the package.
    println!("cargo:rerun-if-changed=build.rs");
}

/// The trimmed stdout of `git -C root ARGS`, `None` when git fails or is not installed.
/// `GIT_OPTIONAL_LOCKS=0`: `git status` must not rewrite the index, whose change would
/// re-run this script on the next build, and so forever.
fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(root)
        .args(args)
        .env("GIT_OPTIONAL_LOCKS", "0")
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn commit_of(root: &Path) -> Option<String> {
    let top = git(root, &["rev-parse", "--show-toplevel"])?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same(Path::new(&top), root) {
        return None;
    }
    let head = git(root, &["rev-parse", "HEAD"]).filter(|h| !h.is_empty())?;
    let rerun = |p: PathBuf| {
        // A path that does not exist would make cargo re-run the script on every build.
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    };
    if let Some(git_dir) = git(root, &["rev-parse", "--absolute-git-dir"]) {
        rerun(Path::new(&git_dir).join("HEAD"));
        rerun(Path::new(&git_dir).join("index"));
    }
    if let Some(common) = git(
        root,
        &["rev-parse", "--path-format=absolute", "--git-common-dir"],
    ) {
        rerun(Path::new(&common).join("packed-refs"));
        if let Some(branch) = git(root, &["symbolic-ref", "-q", "HEAD"]) {
            rerun(Path::new(&common).join(branch));
        }
    }
    // Each tracked file (not the directories: a directory is scanned whole, build outputs
    // and Python caches included).
    for file in git(root, &["ls-files", "-z"])?.split('\0') {
        if !file.is_empty() {
            rerun(root.join(file));
        }
    }
    let dirty = git(root, &["status", "--porcelain", "--untracked-files=no"])
        .is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{head}-dirty") } else { head })
}
