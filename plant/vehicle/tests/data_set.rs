//! Loading, generated-file freshness and the typed errors of the loader.

use std::path::{Path, PathBuf};

use zulu_vehicle::synthesis::{synthesize, GENERATED_FILES};
use zulu_vehicle::{VehicleData, VehicleDataError};

fn data_dir() -> PathBuf {
    VehicleData::source_dir()
}

#[test]
fn committed_generated_files_are_exactly_what_the_synthesis_tool_writes() {
    let s = synthesize(&data_dir()).expect("synthesis runs");
    assert_eq!(s.files.len(), GENERATED_FILES.len());
    for (name, text) in &s.files {
        let committed = std::fs::read_to_string(data_dir().join(name)).unwrap();
        assert!(
            committed == *text,
            "{name} differs from the synthesis output: run `cargo run -p zulu_vehicle --bin synthesize_vehicle_data`"
        );
    }
}

#[test]
fn data_set_shape() {
    let v = VehicleData::embedded().unwrap();
    assert_eq!(v.stages[0].aero.machs().len(), 16);
    assert_eq!(v.stages[0].aero.alphas_deg().len(), 24);
    assert_eq!(v.stages[0].aero.betas_deg().len(), 3);
    assert_eq!(v.stages[1].aero.alphas_deg().len(), 15);
    assert_eq!(v.stages[2].aero.alphas_deg().len(), 15);
    let slots: Vec<Vec<usize>> = v
        .stages
        .iter()
        .map(|s| s.engines.iter().map(|e| e.slot).collect())
        .collect();
    assert_eq!(slots, vec![vec![0, 1], vec![2], vec![2]]);
    assert_eq!(v.stages[0].jettison_mass_slug, 826.6);
    assert_eq!(v.stages[1].jettison_mass_slug, 395.4);
    for s in &v.stages {
        for e in &s.engines {
            assert!((e.max_deflection_rad.to_degrees() - 5.0).abs() < 1e-12);
            assert!((e.rate_limit_rad_s.to_degrees() - 25.0).abs() < 1e-12);
            assert!((e.mount_pitch_rad.to_degrees() - 0.7).abs() < 1e-12);
        }
    }
    assert_eq!(v.stages[2].engines[0].gimbal_ft, [-200.0, 0.0, 0.06]);
    assert_eq!(v.rcs[0].location_ft, [-120.0, -4.0, 0.0]);
    assert_eq!(v.rcs[1].max_thrust_lbf, 800.0);
    assert!((v.release.euler_rad[1].to_degrees() - 49.766).abs() < 1e-12);
    assert_eq!(v.timeline.stage1_separation_s, 91.2);
}

#[test]
fn thrust_is_zero_before_ignition_and_after_burnout() {
    let v = VehicleData::embedded().unwrap();
    for s in &v.stages {
        let c = &s.engines[0].thrust;
        assert_eq!(c.thrust_lbf(-0.1), 0.0);
        assert_eq!(c.thrust_lbf(c.burn_time_s() + 0.1), 0.0);
        assert_eq!(c.thrust_lbf(f64::NAN), 0.0);
        assert!(c.thrust_lbf(0.5 * c.burn_time_s()) > 50_000.0);
    }
    // stage 2 ignites before the stage-1 burnout, and the plant-side overlap is a real overlap
    let f = v.nominal_thrust_lbf(90.5);
    assert!(f[0] > 0.0 && f[2] > 0.0);
}

#[test]
fn lookups_clamp_at_the_grid_edges_and_propagate_nan() {
    let v = VehicleData::embedded().unwrap();
    let a = &v.stages[0].aero;
    let edge = a.coefficients(10.0, 160f64.to_radians(), 5f64.to_radians());
    let beyond = a.coefficients(30.0, 200f64.to_radians(), 20f64.to_radians());
    assert_eq!(edge, beyond);
    assert_eq!(edge, a.node(15, 23, 2));
    assert!(a.coefficients(f64::NAN, 0.0, 0.0).cz.is_nan());
    let m = &v.mass_table;
    assert_eq!(
        m.at_mass(20000.0).inertia_slug_ft2,
        m.at_mass(12800.0).inertia_slug_ft2
    );
    assert_eq!(m.at_mass(1.0).cg_ft, m.at_mass(459.0).cg_ft);
}

#[test]
fn interpolation_between_nodes_is_linear() {
    let v = VehicleData::embedded().unwrap();
    let a = &v.stages[1].aero;
    let n0 = a.node(3, 5, 1);
    let n1 = a.node(3, 6, 1);
    let mid = a.coefficients(a.machs()[3], 1.5f64.to_radians(), 0.0);
    assert!((mid.cz - 0.5 * (n0.cz + n1.cz)).abs() < 1e-12);
    assert!((mid.cm - 0.5 * (n0.cm + n1.cm)).abs() < 1e-12);
}

fn copy_data_to(tmp: &Path) {
    std::fs::create_dir_all(tmp).unwrap();
    for e in std::fs::read_dir(data_dir()).unwrap() {
        let e = e.unwrap();
        if e.path().is_file() {
            std::fs::copy(e.path(), tmp.join(e.file_name())).unwrap();
        }
    }
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_vehicle_test_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    copy_data_to(&d);
    d
}

fn edit(dir: &Path, file: &str, from: &str, to: &str) {
    let p = dir.join(file);
    let s = std::fs::read_to_string(&p).unwrap();
    assert!(s.contains(from), "{file} has no `{from}`");
    std::fs::write(&p, s.replacen(from, to, 1)).unwrap();
}

#[test]
fn unknown_key_is_a_typed_error_naming_file_and_key() {
    let d = tmp_dir("unknown_key");
    edit(
        &d,
        "vehicle.toml",
        "sref_ft2 = 47.308",
        "sref_ft2 = 47.308\nsref_m2 = 4.4",
    );
    let e = VehicleData::load(&d).unwrap_err();
    assert!(matches!(e, VehicleDataError::Toml { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("vehicle.toml") && msg.contains("sref_m2"),
        "{msg}"
    );
}

#[test]
fn out_of_range_value_names_the_key_and_the_range() {
    let d = tmp_dir("range");
    edit(
        &d,
        "vehicle.toml",
        "rate_limit_deg_s = 25.0",
        "rate_limit_deg_s = -25.0",
    );
    let msg = VehicleData::load(&d).unwrap_err().to_string();
    assert!(
        msg.contains("actuator.rate_limit_deg_s") && msg.contains("allowed"),
        "{msg}"
    );
}

#[test]
fn malformed_csv_names_the_file_and_column() {
    let d = tmp_dir("csv");
    edit(&d, "mass_properties.csv", "\n12800,", "\nabc,");
    let msg = VehicleData::load(&d).unwrap_err().to_string();
    assert!(
        msg.contains("mass_properties.csv") && msg.contains("mass_slug"),
        "{msg}"
    );
    let d = tmp_dir("grid");
    edit(&d, "aero_stage2.csv", "\n0.35,-4,-5,", "\n0.36,-4,-5,");
    let msg = VehicleData::load(&d).unwrap_err().to_string();
    assert!(msg.contains("aero_stage2.csv"), "{msg}");
}

/// The compiled-in copy cannot drift from `plant/data`: each embedded file is the committed
/// one byte for byte, and it is every file the loader reads (the embedded set loads, and
/// every `.csv`/`.toml` of `plant/data` the loader does not read is a tool's input).
#[test]
fn embedded_data_set_is_the_committed_one() {
    for (name, text) in zulu_vehicle::EMBEDDED {
        let on_disk = std::fs::read_to_string(data_dir().join(name)).unwrap();
        assert!(
            text == on_disk,
            "embedded {name} differs from plant/data/{name}"
        );
    }
    let mut not_embedded: Vec<String> = std::fs::read_dir(data_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !zulu_vehicle::EMBEDDED.iter().any(|(e, _)| e == n))
        .collect();
    not_embedded.sort();
    assert_eq!(
        not_embedded,
        ["README.md", "synthesis.toml", "trajectory_design.csv"],
        "only the docs and the tools' inputs stay out of the binaries"
    );
    let embedded = VehicleData::embedded().unwrap();
    let loaded = VehicleData::load(&data_dir()).unwrap();
    // VehicleData has no PartialEq: its Debug text holds every value, bit-exact floats.
    assert_eq!(format!("{embedded:?}"), format!("{loaded:?}"));
}

#[test]
fn a_vehicle_dir_replaces_the_embedded_set_and_is_checked() {
    let d = tmp_dir("override");
    edit(&d, "propulsion.toml", "isp_s = 276", "isp_s = 280");
    let v = VehicleData::load_dir(&d).unwrap();
    let embedded = VehicleData::embedded().unwrap();
    let isp = |v: &VehicleData| v.stages[1].engines[0].isp_s;
    assert_eq!((isp(&v), isp(&embedded)), (280.0, 276.0));
    // Not a directory, no directory, a table missing: each named.
    let e = VehicleData::load_dir(&d.join("vehicle.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("vehicle.toml") && e.contains("not a directory"),
        "{e}"
    );
    let gone = d.join("gone");
    let e = VehicleData::load_dir(&gone).unwrap_err().to_string();
    assert!(e.contains(&gone.display().to_string()), "{e}");
    std::fs::remove_file(d.join("thrust_stage3.csv")).unwrap();
    let e = VehicleData::load_dir(&d).unwrap_err().to_string();
    assert!(e.contains("thrust_stage3.csv"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `nan` and `inf` are valid TOML; in a vehicle file they are refused naming the file and the
/// key, also for keys that have no range check of their own (stations, release angles).
#[test]
fn a_non_finite_number_anywhere_in_a_vehicle_file_is_refused_naming_its_key() {
    let cases = [
        (
            "vehicle.toml",
            "mrc_ft = [-228.19, 0.0, 0.0]",
            "mrc_ft = [-228.19, nan, 0.0]",
            "geometry.mrc_ft[1]",
        ),
        (
            "vehicle.toml",
            "lon_deg = 0.0 ",
            "lon_deg = -inf ",
            "release.lon_deg",
        ),
        (
            "vehicle.toml",
            "location_ft = [-120.0, 4.0, 0.0]",
            "location_ft = [inf, 4.0, 0.0]",
            "rcs[1].location_ft[0]",
        ),
    ];
    for (n, (file, from, to, key)) in cases.into_iter().enumerate() {
        let d = tmp_dir(&format!("nonfinite_{n}"));
        edit(&d, file, from, to);
        let err = VehicleData::load_dir(&d).unwrap_err().to_string();
        assert!(
            err.contains(file) && err.contains(key) && err.contains("finite"),
            "{to}: {err}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
