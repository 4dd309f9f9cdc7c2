//! The plant flying the committed Zulu data set (`plant/data`, crate `zulu_vehicle`): the
//! release conditions of the seed, the ballistic drift, and the nominal event sequence
//! flown open loop (gimbals at their mounts: the unstable vehicle tumbles, which also shows
//! the plant stays finite and typed through any attitude).

use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::vehicle_model::G0_FT_S2;
use zulu_plant::{Plant, PlantConfig};
use zulu_vehicle::VehicleData;

const DT: f64 = 0.01;

fn zulu() -> (VehicleData, Plant) {
    let v = VehicleData::embedded().unwrap();
    let p = Plant::new(v.clone(), PlantConfig::default(), DT).unwrap();
    (v, p)
}

/// The nominal timeline's event levels at `t`, gimbals at the mounts, RCS off.
fn nominal(v: &VehicleData, t: f64) -> ActuatorCommand {
    let tl = &v.timeline;
    let mount = v.stages[0].engines[0].mount_pitch_rad;
    ActuatorCommand {
        gimbal_pitch_cmd_rad: [mount; 3],
        ignite_stage1: Flag::new(t >= tl.stage1_ignition_s),
        ignite_stage2: Flag::new(t >= tl.stage2_ignition_s),
        separate_stage1: Flag::new(t >= tl.stage1_separation_s),
        separate_stage2: Flag::new(t >= tl.stage2_separation_s),
        ignite_stage3: Flag::new(t >= tl.stage3_ignition_s),
        cutoff: Flag::new(t >= tl.insertion_s),
        ..Default::default()
    }
}

/// Seed Init.m (lines 1056-1061): 43,031 ft, 436.7 ft/s, gamma 45.034 deg, theta 49.766 deg,
/// alpha 4.73 deg, heading north; qbar 48 +/- 3 psf at release (seed-analysis envelope).
#[test]
fn release_conditions_are_the_seeds() {
    let (_, p) = zulu();
    let s = p.sensors();
    let t = p.truth();
    assert!((s.nav_alt_ft - 43_031.0).abs() < 1e-6);
    assert!((t.vel_ft_s - 436.7).abs() < 1e-9);
    assert!((s.nav_gamma_rad.to_degrees() - 45.034).abs() < 1e-9);
    assert!((s.nav_euler_rad[1].to_degrees() - 49.766).abs() < 1e-9);
    assert!(
        (t.alpha_rad.to_degrees() - 4.73).abs() < 0.01,
        "alpha {}",
        t.alpha_rad.to_degrees()
    );
    assert!((t.qbar_psf - 48.0).abs() < 3.0, "qbar {}", t.qbar_psf);
    assert!((t.mass_slug - 12_800.0).abs() < 1e-9);
    assert_eq!((t.lat_rad, t.lon_rad), (0.0, 0.0));
    assert!(
        (t.cg_ft[0] + 228.19).abs() < 0.5,
        "release CG {:?}",
        t.cg_ft
    );
}

/// The 5 s drift before ignition is ballistic: gamma(5 s) is about 26 deg whatever the
/// aero (seed-analysis.md, "checks that hold"), and nothing burns.
#[test]
fn the_drift_is_ballistic() {
    let (v, mut p) = zulu();
    while p.time_s() < 5.0 - 1e-9 {
        p.step_frame(&nominal(&v, p.time_s())).unwrap();
    }
    let t = p.truth();
    assert!(
        (t.gamma_rad.to_degrees() - 26.0).abs() < 1.5,
        "gamma(5 s) = {}",
        t.gamma_rad.to_degrees()
    );
    assert_eq!(t.mass_slug, 12_800.0);
    assert_eq!(t.thrust_lbf, [0.0; 3]);
    assert!(t.alt_ft > 43_031.0, "still climbing: {}", t.alt_ft);
}

/// The whole nominal event sequence, open loop, to 320 s: the stages switch at the commanded
/// frames, each separation drops exactly its jettisoned mass, and the mass at the end is the
/// release mass less the jettisoned masses less every engine's impulse / (Isp g0) (the data
/// set's own exact integral of its thrust curves).
#[test]
fn nominal_sequence_open_loop_burns_what_the_thrust_curves_say() {
    let (v, mut p) = zulu();
    let mut last_stage = 1;
    while p.time_s() < 320.0 - 1e-9 {
        let m_before = p.state().body.mass_slug;
        p.step_frame(&nominal(&v, p.time_s())).unwrap();
        let s = p.sensors();
        if s.stage != last_stage {
            let jettison = v.stages[last_stage as usize - 1].jettison_mass_slug;
            let drop = m_before - p.state().body.mass_slug;
            // One frame of burning at most (< 2 slug) on top of the jettisoned mass.
            assert!(
                drop >= jettison - 1e-9 && drop < jettison + 2.0,
                "stage {last_stage} drop {drop}"
            );
            last_stage = s.stage;
        }
    }
    assert_eq!(last_stage, 3);
    let t = p.truth();
    assert_eq!(t.thrust_lbf, [0.0; 3], "cut off at insertion");
    let mut propellant = 0.0;
    for (k, st) in v.stages.iter().enumerate() {
        let ignition = [
            v.timeline.stage1_ignition_s,
            v.timeline.stage2_ignition_s,
            v.timeline.stage3_ignition_s,
        ][k];
        for e in &st.engines {
            let burn_end = if k == 2 {
                v.timeline.insertion_s - ignition
            } else {
                e.thrust.burn_time_s()
            };
            propellant += e.thrust.impulse_lbf_s(burn_end) / (e.isp_s * G0_FT_S2);
        }
    }
    let jettisoned: f64 = v.stages.iter().map(|s| s.jettison_mass_slug).sum();
    let expected = 12_800.0 - jettisoned - propellant;
    // The cutoff acts at the first frame at or after the insertion time: within a frame's flow.
    assert!(
        (t.mass_slug - expected).abs() < 1.0,
        "end mass {} vs {expected}",
        t.mass_slug
    );
    assert!(t.mass_slug.is_finite() && t.alt_ft.is_finite());
}
