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

/// The pitch command never steps: between any two rows of `commands.csv` (the edge rows
/// 0.001 s before each event included) theta moves at most 30 deg/s, a rate the 25 deg/s
/// gimbals can follow (the design's fastest is the 8 deg/s pitch-up after ignition).
/// At cutoff in particular the command holds the burnout attitude: a coast attitude in the
/// rows after insertion would be a ~17 deg step the FSW flies as a ramp over the last
/// command interval of the burn.
#[test]
fn the_pitch_command_has_no_step_anywhere_and_holds_at_cutoff() {
    let p = FswParams::embedded().unwrap();
    let table = p.guidance.table();
    let (t, rows) = (table.times(), table.rows());
    let mut fastest = (0.0, 0.0);
    for k in 1..t.len() {
        let rate = (rows[k][0] - rows[k - 1][0]).abs() / (t[k] - t[k - 1]);
        if rate > fastest.0 {
            fastest = (rate, t[k]);
        }
    }
    assert!(
        fastest.0 <= 30.0,
        "theta_cmd moves {:.1} deg/s at {} s",
        fastest.0,
        fastest.1
    );
    // Around the believed cutoff (stage-3 thrust ends at 315 s) the command is the burn's.
    let before = table.at(314.5)[0];
    let after = table.at(316.0)[0];
    assert!((after - before).abs() < 0.1, "{before} -> {after}");
}
