//! The seed's dispersion cases and a winds case, flown through `zulu fly` (two processes,
//! lockstep over iceoryx2) from `launch_configs/dispersion_*.toml` / `winds_*.toml`:
//! * seed 1.1: stage 1 with Ycg = 0.5 ft and a constant 1000 ft-lb yaw torque: the engines
//!   yaw to balance the moments and the vehicle flies with a sideslip (seed line 166);
//! * seed 1.2: stage 2 with Ycg = 0.5 ft: the yaw gimbal trims near +1.4 deg at 100 s
//!   (seed line 567);
//! * winds: shear + turbulence + a gust pulse at MaxQ: Q-alpha stays below 3500 psf-deg.
//!
//! Every case must still reach orbit: perigee >= 150 km, apogee <= 350 km (seed-analysis.md).
//! The flights run one at a time (each process busy-polls its pinned core).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

mod common;

use zulu_harness::output::flight_table::FlightTable;
use zulu_harness::table::Table;

static ONE_FLIGHT_AT_A_TIME: Mutex<()> = Mutex::new(());

struct Run {
    dir: PathBuf,
    table: FlightTable,
    summary: serde_json::Value,
}

fn fly(config: &str) -> Run {
    let _one = ONE_FLIGHT_AT_A_TIME
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("regression_{}", config.trim_end_matches(".toml")));
    let _ = std::fs::remove_dir_all(&dir);
    let out = common::fly::<&str>(&common::config(config), &dir, &[]);
    assert!(
        out.status.success(),
        "zulu fly {config}: {}",
        common::stderr(&out)
    );
    let summary =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let table = FlightTable::read(&dir.join("flight.csv")).unwrap();
    Run {
        dir,
        table,
        summary,
    }
}

/// Orbit insertion inside the envelope's orbit rows.
fn assert_orbit(run: &Run) {
    let s = &run.summary;
    let num = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    assert_eq!(s["completed"], true, "{}: {s}", run.dir.display());
    assert_eq!(s["outcome"], "orbit", "{}: {s}", run.dir.display());
    assert!(
        num("perigee_km") >= 150.0,
        "perigee {} km",
        num("perigee_km")
    );
    assert!(num("apogee_km") <= 350.0, "apogee {} km", num("apogee_km"));
    assert!(
        num("insertion_gamma_deg").abs() <= 0.3,
        "gamma at insertion {} deg",
        num("insertion_gamma_deg")
    );
}

fn mean(t: &FlightTable, col: &str, lo: f64, hi: f64) -> f64 {
    let v = t.col(col).unwrap();
    let w = t.window(lo, hi).unwrap();
    let n = w.len() as f64;
    w.map(|i| v[i]).sum::<f64>() / n
}

#[test]
fn seed_1_1_stage1_ycg_and_yaw_torque_trims_in_yaw_and_reaches_orbit() {
    let run = fly("dispersion_stage1_ycg_yaw_torque.toml");
    assert_orbit(&run);
    let t = &run.table;
    // Over the trimmed part of stage 1 (after the pitch-up, before separation at ~91 s):
    // both side engines yaw together to balance the Ycg offset and the torque. Measured
    // +1.42 deg each; nominal flight: +0.02 deg.
    let (dz1, dz2) = (
        mean(t, "dz1_deg", 20.0, 85.0),
        mean(t, "dz2_deg", 20.0, 85.0),
    );
    assert!(
        (0.7..=3.0).contains(&dz1),
        "engine-1 yaw trim {dz1:.3} deg, expected a positive trim of about 1.4 deg"
    );
    assert!(
        (dz1 - dz2).abs() < 0.05,
        "engines 1 and 2 trim together: {dz1} vs {dz2}"
    );
    // "The beta angle from the modified trajectory is no longer zero" (seed l.166): measured
    // +1.5 deg mean (nominal: -0.54 deg during the heading change).
    let beta = mean(t, "beta_deg", 20.0, 85.0);
    assert!(
        (0.5..=4.0).contains(&beta),
        "mean sideslip in stage 1 {beta:.3} deg, expected a positive trim sideslip"
    );
    // Stage 2 and 3 have no dispersion: engine 3 trims back near zero.
    let dz3 = mean(t, "dz3_deg", 110.0, 165.0);
    assert!(dz3.abs() < 0.3, "engine-3 yaw in stage 2 {dz3:.3} deg");
}

#[test]
fn seed_1_2_stage2_ycg_trims_the_yaw_gimbal_near_1_4_deg_and_reaches_orbit() {
    let run = fly("dispersion_stage2_ycg.toml");
    assert_orbit(&run);
    let t = &run.table;
    // Seed l.567: "The Y_CG shift causes the TVC engine to rotate in yaw dz = +1.4 deg" at
    // 100 s. Measured: +1.39 deg.
    let dz3 = t.at("dz3_deg", 100.0).unwrap();
    assert!(
        (1.1..=1.7).contains(&dz3),
        "engine-3 yaw gimbal at 100 s = {dz3:.3} deg, seed: +1.4 deg"
    );
    // Still positive (biased) through stage 2.
    let dz3_mean = mean(t, "dz3_deg", 95.0, 165.0);
    assert!(
        dz3_mean > 0.7,
        "engine-3 mean yaw trim in stage 2 {dz3_mean:.3} deg"
    );
    // Stage 1 is nominal.
    let dz1 = mean(t, "dz1_deg", 20.0, 85.0);
    assert!(dz1.abs() < 0.2, "stage-1 yaw trim {dz1:.3} deg");
}

#[test]
fn winds_shear_turbulence_and_gust_at_maxq_keep_qalpha_below_3500() {
    let run = fly("winds_shear_turbulence_gust.toml");
    assert_orbit(&run);
    let qa = run.summary["max_qalpha_psf_deg"].as_f64().unwrap();
    assert!(qa < 3500.0, "max Q-alpha {qa:.1} psf-deg");
    let t = &run.table;
    let q = t.col("qalpha_psf_deg").unwrap();
    assert!(
        q.iter().all(|&v| v < 3500.0),
        "Q-alpha in flight.csv reaches {}",
        q.iter().cloned().fold(0.0, f64::max)
    );
    // The winds were really there: the gust pulse (60 ft/s east, 34.5-37.5 s) on top of the
    // shear in the plant's truth.
    let truth = Table::read(&run.dir.join("plant_truth.csv")).unwrap();
    let (cs, cns, ce) = (
        truth.col("stamp.sec").unwrap(),
        truth.col("stamp.nanosec").unwrap(),
        truth.col("wind_ned_ft_s.1").unwrap(),
    );
    let east_at = |t_s: f64| {
        truth
            .rows
            .iter()
            .min_by(|a, b| {
                let ta = (a[cs] + a[cns] * 1e-9 - t_s).abs();
                let tb = (b[cs] + b[cns] * 1e-9 - t_s).abs();
                ta.total_cmp(&tb)
            })
            .map(|r| r[ce])
            .unwrap()
    };
    let gust = east_at(36.0) - east_at(34.5);
    assert!(
        gust > 30.0,
        "east wind rises by {gust:.1} ft/s into the gust"
    );
    assert!(
        east_at(10.0) > 50.0,
        "shear cross-wind at ~45 kft: {}",
        east_at(10.0)
    );
    let maxq_t = run.summary["maxq_time_s"].as_f64().unwrap();
    assert!((33.0..=41.0).contains(&maxq_t), "MaxQ at {maxq_t} s");
}
