//! The binaries installed, away from the source tree: `zulu` with its `fsw` and `plant` in
//! `ROOT/bin`, started from `/` with a copied config, an environment with nothing of cargo in
//! it and (as root, in a mount namespace of its own) this clone hidden under an empty tmpfs,
//! flies the nominal flight to orbit: the parameter files and the vehicle data set are
//! compiled in, the commit is the build's.
//!
//! How ROOT is filled: by default the workspace's own release binaries (the ones this test
//! run built) are copied into `ROOT/bin`, which is what `cargo install` puts there. With
//! `ZULU_CARGO_INSTALL=1` the test runs the real `cargo install --offline --locked --root ROOT
//! --path` of `harness`, `fsw/app` and `plant/app` instead, into `<target dir>/install-test`
//! (a target directory of its own: `cargo test` holds the workspace's lock, and the three
//! packages resolve features alone): cold that compiles every dependency again, far too
//! long for every CI run (docs/install.md has the measured times), warm only what changed.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

/// The cargo target directory this test was built into (`<target>/<profile>/deps/<test>`).
fn target_dir() -> PathBuf {
    let profile = common::workspace_binary("zulu");
    profile
        .parent()
        .and_then(Path::parent)
        .expect("a test runs from <target>/<profile>/deps")
        .to_path_buf()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `cargo install --offline --locked --root root --path <package>` for each package.
fn install(root: &Path) {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    for package in ["harness", "fsw/app", "plant/app"] {
        let o = Command::new(&cargo)
            .args(["install", "--offline", "--locked", "--quiet", "--root"])
            .arg(root)
            .arg("--path")
            .arg(workspace_root().join(package))
            .env("CARGO_TARGET_DIR", target_dir().join("install-test"))
            .stdin(Stdio::null())
            .output()
            .expect("run cargo install");
        assert!(o.status.success(), "cargo install {package}: {}", text(&o));
    }
}

/// Whether this process may hide a directory in a mount namespace of its own (root, and
/// `unshare` installed and allowed here).
fn can_hide_the_clone() -> bool {
    Command::new("unshare")
        .args(["--mount", "--propagation", "private", "true"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// What `cargo install` leaves in `root/bin`, from the binaries this test run built.
fn copy_built(root: &Path) {
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let zulu = common::zulu();
    for name in ["zulu", "fsw", "plant"] {
        std::fs::copy(zulu.with_file_name(name), bin.join(name)).unwrap();
    }
}

#[test]
fn installed_binaries_fly_to_orbit_away_from_the_clone() {
    let scratch = common::out_dir("installed", "root");
    let root = scratch.join("root");
    std::fs::create_dir_all(&root).unwrap();
    if std::env::var("ZULU_CARGO_INSTALL").is_ok_and(|v| v == "1") {
        install(&root);
    } else {
        copy_built(&root);
    }
    let bin = root.join("bin");
    for name in ["zulu", "fsw", "plant"] {
        assert!(
            bin.join(name).is_file(),
            "{name} installed in {}",
            bin.display()
        );
        let o = Command::new(bin.join(name))
            .arg("--version")
            .output()
            .unwrap();
        let v = text(&o);
        assert!(o.status.success(), "{name} --version: {v}");
        // The commit the binaries were built at (a build before the last commit of a
        // working tree says an older one than this test's own: not compared).
        let commit = v
            .split("(commit ")
            .nth(1)
            .and_then(|c| c.split(')').next())
            .unwrap_or("");
        let hash = commit.trim_end_matches("-dirty");
        assert!(
            v.starts_with(&format!("{name} {}", env!("CARGO_PKG_VERSION")))
                && (hash == "unknown"
                    || (hash.len() == 40 && hash.chars().all(|c| c.is_ascii_hexdigit()))),
            "{name} --version gives the crate version and the build's commit (test build: {}): {v}",
            zulu_harness::GIT_COMMIT
        );
    }
    // A config copied out of the clone; outputs outside it too.
    let cfg = scratch.join("config/nominal.toml");
    std::fs::create_dir_all(cfg.parent().unwrap()).unwrap();
    std::fs::copy(common::config("nominal_iox2.toml"), &cfg).unwrap();
    let out = scratch.join("out");
    let zulu = bin.join("zulu");
    let hidden = can_hide_the_clone();
    let mut cmd = if hidden {
        // The clone under an empty tmpfs for this one command: nothing of it can be read.
        let mut c = Command::new("unshare");
        c.args(["--mount", "--propagation", "private", "--", "sh", "-c"])
            .arg(
                r#"mount -t tmpfs zulu_hidden_clone "$1" && cd / && exec "$2" fly "$3" --out "$4""#,
            )
            .arg("sh")
            .arg(workspace_root())
            .arg(&zulu)
            .arg(&cfg)
            .arg(&out);
        c
    } else {
        eprintln!(
            "installed: cannot make a mount namespace here (not root?): flying from / with the \
             clone still readable"
        );
        let mut c = Command::new(&zulu);
        c.arg("fly")
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .current_dir("/");
        c
    };
    let o = cmd
        .env_clear()
        .env("PATH", "/usr/sbin:/usr/bin:/sbin:/bin")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(o.status.success(), "installed zulu fly: {}", text(&o));
    let summary = common::summary(&out);
    assert_eq!(summary["completed"], true, "{summary:#}");
    assert_eq!(summary["outcome"], "orbit", "{summary:#}");
    assert!(
        summary["perigee_km"].as_f64().is_some_and(|p| p > 100.0),
        "{summary:#}"
    );
    // The summary names the commit the installed zulu says it was built at.
    let version = text(
        &Command::new(root.join("bin/zulu"))
            .arg("--version")
            .output()
            .unwrap(),
    );
    let commit = summary["git_commit"].as_str().unwrap_or("none");
    assert!(
        version.contains(&format!("(commit {commit})")),
        "summary git_commit {commit} vs {version}"
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
