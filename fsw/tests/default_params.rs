//! The parameter set the fsw process flies: `FswParams::embedded()`, the compiled-in `fsw/data`, with
//! the trajectory tool's generated `commands.csv` and `estimator_gains.csv`.

use zulu_fsw::{FlightSoftware, FswConfig, FswParams};

#[test]
fn default_parameters_load_and_give_the_seed_timeline() {
    let p = FswParams::embedded().unwrap_or_else(|e| panic!("fsw/data must load: {e}"));
    // Gain table verbatim: 33 rows, 0..320 s.
    assert_eq!(p.gains.table().times().len(), 33);
    let fsw = FlightSoftware::new(p, FswConfig::default()).unwrap();
    let ev = *fsw.events();
    println!("events from fsw/data: {ev:?}");
    assert_eq!(ev.ignite_stage1_s, 5.0);
    assert_eq!((ev.separate_stage1_s, ev.separate_stage2_s), (91.2, 170.0));
    // Stage-2 ignition at or a little before the first separation (seed l.1335: "a little
    // prior to stage-1 burn-out"), stage 3 at or after the second.
    assert!(
        ev.ignite_stage2_s <= 91.2 && ev.ignite_stage2_s > 80.0,
        "{ev:?}"
    );
    assert!(
        ev.ignite_stage3_s >= 170.0 && ev.ignite_stage3_s < 175.0,
        "{ev:?}"
    );
    // Believed burnout near the seed's 315 s insertion (l.1161).
    assert!(
        ev.burnout_stage3_s > 300.0 && ev.burnout_stage3_s < 330.0,
        "{ev:?}"
    );
}
