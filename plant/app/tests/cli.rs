//! The `plant` binary on its own, on a process config file written by hand (`[process]` and
//! the tables it reads): it refuses a bad config with the file and key, and a plant
//! whose FSW never shows up gives up after the connect timeout with a clear message.
//! (Building this test also builds the `plant` binary the `zulu` launcher starts.)

use std::process::Command;

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_plant_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_bad_config_is_refused_naming_file_and_key() {
    let d = dir("bad");
    let cfg = d.join("config.toml");
    std::fs::write(
        &cfg,
        "[process]\nframe_rate_hz = 100.0\n[plant]\nsubstep_s = 1.0\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_plant"))
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&d)
        .args(["--prefix", "zulu_cli_bad_"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("plant: error") && err.contains("config.toml") && err.contains("substep_s"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn without_an_fsw_the_plant_gives_up_after_the_connect_timeout() {
    let d = dir("alone");
    let cfg = d.join("config.toml");
    std::fs::write(
        &cfg,
        "[process]\nframe_rate_hz = 100.0\n[run]\nconnect_timeout_s = 0.3\n[cores]\nplant_core = -1\n",
    )
    .unwrap();
    let prefix = format!("zulu_cli_alone_{}_", std::process::id());
    let o = Command::new(env!("CARGO_BIN_EXE_plant"))
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&d)
        .args(["--prefix", &prefix])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("the FSW did not connect within 0.3 s"),
        "{err}"
    );
    zulu_bus::iox2::RunPrefix::new(&prefix)
        .unwrap()
        .remove_files();
    let _ = std::fs::remove_dir_all(d);
}
