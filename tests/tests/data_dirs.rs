//! `[fsw] params_dir` and `[plant] vehicle_dir`: the directories that replace the parameter
//! files and the vehicle data set compiled into `fsw` and `plant`. A relative path is taken
//! from the config file's directory (the current one for `--set`) and written absolute; a
//! directory that does not load is refused before any process starts (exit 2) naming the key
//! and the file; a directory given reaches the process: an unchanged copy flies bit for bit
//! the embedded flight, a changed value flies another one.

mod common;

use std::path::{Path, PathBuf};

use common::{config, fly, out_dir, stderr};
use zulu_harness::config::ZuluConfig;

fn source_data(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(dir)
}

/// A copy of every file of the source tree's `fsw/data` or `plant/data` in `dest`.
fn copy_data(dir: &str, dest: &Path) {
    std::fs::create_dir_all(dest).unwrap();
    for e in std::fs::read_dir(source_data(dir)).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), dest.join(e.file_name())).unwrap();
        }
    }
}

/// `path`'s text with `from` replaced once by `to` (which must be there).
fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} lacks {from:?}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

fn scratch(name: &str) -> PathBuf {
    let d = out_dir("data_dirs", name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn relative_dirs_resolve_from_the_config_file_or_from_the_current_directory() {
    let d = scratch("relative");
    copy_data("fsw/data", &d.join("params"));
    copy_data("plant/data", &d.join("vehicle"));
    let file = d.join("launch.toml");
    std::fs::write(
        &file,
        "[fsw]\nparams_dir = \"params\"\n[plant]\nvehicle_dir = \"vehicle\"\n",
    )
    .unwrap();
    let c = ZuluConfig::load(&file, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.fsw.params_dir, d.join("params"));
    assert_eq!(c.plant.vehicle_dir, d.join("vehicle"));
    // The resolved config names them absolute (what the processes and a re-flight read).
    assert!(c
        .to_toml()
        .contains(&d.join("params").display().to_string()));
    // --set: from the current directory (cargo runs a test in its package's directory).
    let sets = ["fsw.params_dir=../fsw/data".to_string()];
    let c = ZuluConfig::load(&file, &sets).unwrap_or_else(|e| panic!("{e}"));
    let cwd = std::env::current_dir().unwrap();
    assert_eq!(c.fsw.params_dir, cwd.join("../fsw/data"));
    assert!(c.fsw.params_dir.is_absolute());
    // Empty: the compiled-in data (nothing to resolve).
    let c = ZuluConfig::parse("", Path::new("x.toml"), &[]).unwrap();
    assert!(c.fsw.params_dir.as_os_str().is_empty() && c.plant.vehicle_dir.as_os_str().is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_dir_that_does_not_load_is_refused_naming_key_and_file() {
    let d = scratch("refused");
    let refuse = |text: &str| match ZuluConfig::parse(text, &d.join("bad.toml"), &[]) {
        Ok(c) => panic!("accepted: {c:?}"),
        Err(e) => e.to_string(),
    };
    let has = |msg: &str, parts: &[&str]| {
        for p in parts {
            assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
        }
    };
    // Missing directories.
    has(
        &refuse("[fsw]\nparams_dir = \"nowhere\"\n"),
        &["bad.toml", "fsw.params_dir", "nowhere"],
    );
    has(
        &refuse("[plant]\nvehicle_dir = \"nowhere\"\n"),
        &["bad.toml", "plant.vehicle_dir", "nowhere"],
    );
    // A file missing: named.
    copy_data("fsw/data", &d.join("params"));
    std::fs::remove_file(d.join("params/estimator_gains.csv")).unwrap();
    has(
        &refuse("[fsw]\nparams_dir = \"params\"\n"),
        &["params_dir", "has no estimator_gains.csv"],
    );
    copy_data("plant/data", &d.join("vehicle"));
    std::fs::remove_file(d.join("vehicle/aero_stage2.csv")).unwrap();
    has(
        &refuse("[plant]\nvehicle_dir = \"vehicle\"\n"),
        &["vehicle_dir", "aero_stage2.csv"],
    );
    // A value out of range inside a file: the file and its key.
    copy_data("plant/data", &d.join("vehicle2"));
    edit(
        &d.join("vehicle2/propulsion.toml"),
        "isp_s = ",
        "isp_s = 5000.0 # ",
    );
    has(
        &refuse("[plant]\nvehicle_dir = \"vehicle2\"\n"),
        &["vehicle_dir", "propulsion.toml", "isp_s"],
    );
    // Every file loads, but the data make no vehicle the plant can fly (a release mass below
    // the masses it jettisons): refused here too, not by a plant that fails after the start.
    copy_data("plant/data", &d.join("vehicle3"));
    edit(
        &d.join("vehicle3/vehicle.toml"),
        "mass_slug = 12800.0",
        "mass_slug = 1e-300",
    );
    has(
        &refuse("[plant]\nvehicle_dir = \"vehicle3\"\n"),
        &["plant.vehicle_dir", "vehicle3"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn zulu_fly_refuses_a_missing_dir_with_exit_2() {
    let d = scratch("exit2");
    for set in [
        "fsw.params_dir=/nonexistent/zulu_params",
        "plant.vehicle_dir=/nonexistent/zulu_vehicle",
    ] {
        let o = fly(&config("nominal_iox2.toml"), &d.join("run"), &[set]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        let key = set.split('=').next().unwrap().split('.').nth(1).unwrap();
        assert!(
            err.contains("config refused") && err.contains(key) && err.contains("/nonexistent"),
            "{err}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// flight.csv of a 12 s flight of the nominal config with `sets`.
fn short_flight(d: &Path, name: &str, sets: &[String]) -> Vec<u8> {
    let out = d.join(name);
    let mut all = vec!["run.duration_s=12".to_string()];
    all.extend_from_slice(sets);
    let o = fly(&config("nominal_iox2.toml"), &out, &all);
    assert_eq!(
        o.status.code(),
        Some(common::outcome_code("burnout_before_target")),
        "{name}: {}",
        stderr(&o)
    );
    common::assert_short_flight(&o, &out);
    std::fs::read(out.join("flight.csv")).unwrap()
}

#[test]
fn the_dirs_reach_the_processes() {
    let d = scratch("flights");
    let embedded = short_flight(&d, "embedded", &[]);
    // Unchanged copies: the same flight, bit for bit.
    copy_data("fsw/data", &d.join("params"));
    copy_data("plant/data", &d.join("vehicle"));
    let dirs = [
        format!("fsw.params_dir={}", d.join("params").display()),
        format!("plant.vehicle_dir={}", d.join("vehicle").display()),
    ];
    assert!(
        short_flight(&d, "copies", &dirs) == embedded,
        "unchanged copies of fsw/data and plant/data fly the embedded flight"
    );
    // The FSW's pitch gain on theta from ignition (5 s) on: another flight.
    copy_data("fsw/data", &d.join("params_gain"));
    edit(
        &d.join("params_gain/fcs_gains.csv"),
        "\n5.0,0.109,-0.275,-0.32,17.95,",
        "\n5.0,0.109,-0.275,-0.32,12.00,",
    );
    let gain = format!("fsw.params_dir={}", d.join("params_gain").display());
    assert!(
        short_flight(&d, "gain", &[gain]) != embedded,
        "a changed gain in params_dir must change the flight"
    );
    // The plant's release speed: another flight.
    copy_data("plant/data", &d.join("vehicle_release"));
    let vehicle_toml = d.join("vehicle_release/vehicle.toml");
    let text = std::fs::read_to_string(&vehicle_toml).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("speed_ft_s"))
        .expect("vehicle.toml has [release] speed_ft_s")
        .to_string();
    edit(&vehicle_toml, &line, "speed_ft_s = 700.0");
    let release = format!("plant.vehicle_dir={}", d.join("vehicle_release").display());
    assert!(
        short_flight(&d, "release", &[release]) != embedded,
        "a changed release speed in vehicle_dir must change the flight"
    );
    let _ = std::fs::remove_dir_all(&d);
}
