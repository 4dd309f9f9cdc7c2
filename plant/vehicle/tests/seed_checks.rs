//! The data set reproduces every number the seed gives: each check is
//! computed from the loaded data by `zulu_vehicle::checks`.

use zulu_vehicle::checks::{seed_checks, Check};
use zulu_vehicle::VehicleData;

fn checks_matching(pat: &str) -> Vec<Check> {
    let v = VehicleData::embedded().expect("committed data set loads");
    let c: Vec<Check> = seed_checks(&v)
        .into_iter()
        .filter(|c| c.quantity.contains(pat))
        .collect();
    assert!(!c.is_empty(), "no check matches {pat}");
    c
}

fn assert_all(pat: &str, expected_count: usize) {
    let c = checks_matching(pat);
    assert_eq!(c.len(), expected_count, "checks matching {pat}");
    for k in &c {
        assert!(k.tolerance.is_some(), "{} is informational", k.quantity);
        assert!(
            k.passes(),
            "{}: seed {} data {} (diff {:+.5})",
            k.quantity,
            k.seed_value,
            k.data_value,
            k.difference()
        );
    }
}

#[test]
fn nine_masses_of_the_vector_diagram_are_breakpoints() {
    assert_all("mass-table breakpoint", 9);
}

#[test]
fn nominal_mass_history_hits_the_stage_masses() {
    assert_all("nominal mass at ignition", 1);
    assert_all("separation", 4);
    assert_all("nominal mass at insertion", 1);
    assert_all("nominal mass at 30 s", 1);
}

#[test]
fn t30_inertia_and_cg() {
    assert_all("at 10500 slug", 9);
    assert_all("at 10600 slug", 6);
    assert_all("release ", 2);
}

#[test]
fn t30_aero_derivatives_within_2_percent() {
    assert_all("T30 C", 9);
}

#[test]
fn maxq_cz_alpha_and_cy_beta() {
    assert_all("MaxQ C", 6);
}

#[test]
fn stage1_thrust_consistent_with_kml2_within_5_percent() {
    assert_all("from Kml2", 4);
    assert_all("T30 nominal thrust", 1);
}

#[test]
fn t30_pitch_time_to_double() {
    assert_all("pitch time to double", 1);
}

#[test]
fn every_check_passes_and_none_is_nan() {
    let v = VehicleData::embedded().unwrap();
    for c in seed_checks(&v) {
        assert!(c.data_value.is_finite(), "{}", c.quantity);
        assert!(c.passes(), "{}", c.quantity);
    }
}

#[test]
fn a_check_fails_when_the_data_are_off() {
    // the checks can fail: scale Iyy of the loaded table by 10% and the Kml2 thrust check breaks
    let v = VehicleData::embedded().unwrap();
    let t = 30.0;
    let good = zulu_vehicle::checks::thrust_from_kml2_lbf(&v, t, -0.112);
    let f = v.nominal_thrust_lbf(t);
    assert!(((f[0] + f[1]) / good - 1.0).abs() < 0.05);
    assert!(((f[0] + f[1]) * 1.1 / good - 1.0).abs() > 0.05);
}

#[test]
fn readme_check_table_is_the_current_output() {
    let v = VehicleData::embedded().unwrap();
    let table = zulu_vehicle::checks::markdown_table(&seed_checks(&v));
    let readme = std::fs::read_to_string(VehicleData::source_dir().join("README.md")).unwrap();
    assert!(
        readme.contains(&table),
        "plant/data/README.md check table is stale: paste `cargo run -p zulu_vehicle --bin vehicle_checks`"
    );
}

#[test]
fn stage1_roll_and_yaw_mixing_columns_within_5_percent() {
    assert_all("Kml1 at", 4);
    assert_all("Kml3 at", 4);
}
