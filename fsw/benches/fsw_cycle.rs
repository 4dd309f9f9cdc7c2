//! One FSW control cycle (`FlightSoftware::step`), target median <= 5 us on the project
//! machine. Two cases side by side: an accepted frame walking through the flight (drift,
//! stage 1, stage 2, stage 3; the FSW is re-cloned every 300 s of flight outside the cycle
//! so stamps stay monotonic), a rejected (duplicate) frame, and the accepted frame with L1/L2
//! evicted before each cycle (what the real-time loop, asleep between cycles, sees).
//!
//! Run: `cargo bench -p zulu_fsw --bench fsw_cycle`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use zulu_fsw::{
    EstimatorTable, FlightSoftware, FswConfig, FswParams, GainTable, GuidanceProfile, TimeTable,
};
use zulu_msgs::{Flag, SensorFrame, Time};

/// The real gain table and constants; a small guidance/estimator profile built here (the
/// bench must not depend on the generated commands.csv / estimator_gains.csv).
fn params() -> FswParams {
    let dir = FswParams::source_dir();
    let rows: Vec<(f64, [f64; 6])> = vec![
        (0.0, [48.766, 45.0, 0.0, 0.0, 0.0, 12800.0]),
        (5.0, [48.766, 26.0, 450_308.0, 450_308.0, 0.0, 12800.0]),
        (30.0, [62.78, 57.9, 450_308.0, 450_308.0, 0.0, 10600.0]),
        (90.5, [30.0, 28.0, 400_000.0, 400_000.0, 0.0, 6200.0]),
        (90.6, [30.0, 28.0, 400_000.0, 400_000.0, 370_000.0, 6190.0]),
        (91.2, [30.0, 28.0, 0.0, 0.0, 370_000.0, 5302.8]),
        (170.0, [10.0, 10.0, 0.0, 0.0, 370_000.0, 1988.5]),
        (170.01, [10.0, 10.0, 0.0, 0.0, 87_000.0, 1593.1]),
        (315.0, [0.0, 0.0, 0.0, 0.0, 87_000.0, 459.0]),
    ];
    let (t, r): (Vec<f64>, Vec<[f64; 6]>) = rows.into_iter().unzip();
    let guidance = GuidanceProfile::from_table(TimeTable::new("bench", t, r).unwrap()).unwrap();
    let est = EstimatorTable::from_table(
        TimeTable::new(
            "bench",
            vec![0.0, 100.0],
            vec![[-0.3678, 0.0, -0.062], [-0.1, 0.0, -0.02]],
        )
        .unwrap(),
    )
    .unwrap();
    let constants = FswParams::load_constants(&dir.join("fsw_params.toml")).unwrap();
    FswParams::from_parts(
        GainTable::load(&dir.join("fcs_gains.csv")).unwrap(),
        guidance,
        est,
        constants,
    )
    .unwrap()
}

fn frame(k: u64) -> SensorFrame {
    let t = k as f64 * 0.01;
    let theta = (60.0 - 0.15 * t).to_radians();
    let gamma = (55.0 - 0.15 * t).to_radians();
    SensorFrame {
        seq: k,
        stamp: Time::from_secs_f64(t),
        gyro_rate_rad_s: [0.001, -0.002, 0.0005],
        accel_specific_force_ft_s2: [84.0, 0.3, -2.0],
        nav_euler_rad: [0.002, theta, 0.01],
        nav_vel_ned_ft_s: [1270.0 * gamma.cos(), 5.0, -1270.0 * gamma.sin()],
        nav_lat_rad: 0.01,
        nav_lon_rad: 0.0,
        nav_alt_ft: 43_000.0 + 1000.0 * t,
        nav_gamma_rad: gamma,
        nav_heading_rad: 0.005,
        gimbal_pitch_rad: [0.012; 3],
        gimbal_yaw_rad: [0.001; 3],
        engine_on: [t < 91.2, t < 91.2, t > 90.6].map(Flag::new),
        stage: if t < 91.2 {
            1
        } else if t < 170.0 {
            2
        } else {
            3
        },
        ..Default::default()
    }
}

fn bench_cycle(c: &mut Criterion) {
    let base = FlightSoftware::new(params(), FswConfig::default()).unwrap();
    // Frames prepared outside the measurement: 300 s of flight at 100 Hz.
    let frames: Vec<SensorFrame> = (0..30_000).map(frame).collect();
    let mut g = c.benchmark_group("fsw_cycle");
    {
        let mut fsw = base.clone();
        let mut k = 0usize;
        g.bench_function("accepted_frame_through_flight", |b| {
            b.iter(|| {
                if k == frames.len() {
                    k = 0;
                    fsw = base.clone();
                }
                let cmd = fsw.step(black_box(&frames[k]));
                k += 1;
                black_box(cmd)
            })
        });
    }
    {
        let mut fsw = base.clone();
        for f in &frames[..3000] {
            fsw.step(f);
        }
        let dup = frames[2999];
        g.bench_function("rejected_duplicate_frame", |b| {
            b.iter(|| black_box(fsw.step(black_box(&dup))))
        });
    }
    {
        // The real-time loop's case: the FSW sleeps ~10 ms between cycles while other work
        // (its recorders, other processes, the host) runs on its core, so a cycle starts with
        // caches that no longer hold its state, tables and code. An 8 MiB write between the
        // timed cycles (not timed) evicts L1 and L2 (2 MiB per core here) as that does; L3
        // keeps the data, so this is a lower bound of a cold cycle. Few, short samples: each
        // timed cycle costs an eviction of ~0.1 ms.
        let mut fsw = base.clone();
        let mut k = 0usize;
        let mut evict = vec![0u8; 8 << 20];
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_secs(1));
        g.bench_function("accepted_frame_cold_cache", |b| {
            b.iter_custom(|iters| {
                let mut timed = Duration::ZERO;
                for _ in 0..iters {
                    if k == frames.len() {
                        k = 0;
                        fsw = base.clone();
                    }
                    for i in (0..evict.len()).step_by(64) {
                        evict[i] = evict[i].wrapping_add(1);
                    }
                    black_box(&evict);
                    let t0 = Instant::now();
                    let cmd = fsw.step(black_box(&frames[k]));
                    timed += t0.elapsed();
                    black_box(cmd);
                    k += 1;
                }
                timed
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_cycle);
criterion_main!(benches);
