//! The FlightSoftware API end to end on hand-made frames: sequencer transitions, discrete
//! latching, drift RCS hold, per-stage mixing, validation counters, safe mode and recovery,
//! and a fuzz run of random frames that must never panic nor command out of limits.

mod common;

use common::*;
use zulu_fsw::{FlightSoftware, FswConfig};
use zulu_msgs::{ActuatorCommand, Flag, FlightPhase};

#[test]
fn new_rejects_a_bad_config() {
    let e = config_error(FswConfig {
        rate_hz: 20,
        ..FswConfig::default()
    });
    assert!(e.contains("rate_hz"), "{e}");
}

#[test]
fn loads_the_real_constants_and_gain_table() {
    let g = gains();
    assert_eq!(g.table().times().len(), 33);
    let r30 = g.at(30.0);
    assert_eq!(
        (r30.kml_roll, r30.kml_pitch, r30.kml_yaw),
        (0.072, -0.112, -0.142)
    );
    assert_eq!(r30.kq, [15.60, 5.20, -1.60, 0.310]);
    assert_eq!(r30.kr, [0.685, 0.335, 1.272, 3.08, -0.584]);
    // Between rows: 35 s is half way from 30 to 40: Kq_the = (15.6 + 12.6)/2 = 14.1.
    assert!((g.at(35.0).kq[0] - 14.1).abs() < 1e-12);
    // Zero rows keep TVC inactive in the drift; the 5-10 s rows are attitude-only.
    assert_eq!(g.at(2.0).kq, [0.0; 4]);
    assert_eq!(g.at(8.0).kq[2..], [0.0, 0.0]);
    // Held after the last row.
    assert_eq!(g.at(500.0), g.at(320.0));
}

#[test]
fn nominal_sequence_transitions_and_latching() {
    let mut fsw = fsw();
    let ev = *fsw.events();
    assert!(
        (ev.ignite_stage2_s - (90.5 + 0.1 * 1000.0 / 370_000.0)).abs() < 1e-9,
        "{ev:?}"
    );
    assert_eq!(ev.ignite_stage3_s, 170.0);
    assert!((ev.burnout_stage3_s - (310.0 + 0.1 * 86_000.0 / 87_000.0)).abs() < 1e-9);
    let mut log = Vec::new();
    let mut count = 0;
    let mut prev = ActuatorCommand::default();
    for k in 0..=32_000u64 {
        let c = fsw.step(&frame(k));
        assert_eq!(c.seq, k);
        assert!(within_limits(&c), "k {k}: {c:?}");
        if fsw.transition_count() != count {
            count = fsw.transition_count();
            let tr = fsw.last_transition().unwrap();
            log.push((tr.t_s, tr.from, tr.to));
        }
        // Latched: once set, every discrete stays set.
        for (a, b) in [
            (prev.ignite_stage1.is_set(), c.ignite_stage1.is_set()),
            (prev.separate_stage1.is_set(), c.separate_stage1.is_set()),
            (prev.ignite_stage2.is_set(), c.ignite_stage2.is_set()),
            (prev.separate_stage2.is_set(), c.separate_stage2.is_set()),
            (prev.ignite_stage3.is_set(), c.ignite_stage3.is_set()),
            (prev.cutoff.is_set(), c.cutoff.is_set()),
        ] {
            assert!(!a || b, "k {k}: a discrete command dropped");
        }
        let t = k as f64 * 0.01;
        match k {
            499 => assert!(!c.ignite_stage1.is_set() && c.phase == FlightPhase::Drift as u8),
            500 => assert!(c.ignite_stage1.is_set() && c.phase == FlightPhase::Stage1 as u8),
            9050 => assert!(!c.ignite_stage2.is_set()),
            9051 => assert!(
                c.ignite_stage2.is_set() && !c.separate_stage1.is_set(),
                "stage-2 ignition before separation"
            ),
            9120 => assert!(c.separate_stage1.is_set() && c.phase == FlightPhase::Stage2 as u8),
            17_000 => assert!(
                c.separate_stage2.is_set()
                    && c.ignite_stage3.is_set()
                    && c.phase == FlightPhase::Stage3 as u8
            ),
            31_010 => assert!(
                c.cutoff.is_set() && c.phase == FlightPhase::Coast as u8,
                "t {t}"
            ),
            _ => {}
        }
        prev = c;
    }
    let phases: Vec<(FlightPhase, FlightPhase)> = log.iter().map(|l| (l.1, l.2)).collect();
    assert_eq!(
        phases,
        vec![
            (FlightPhase::PreRelease, FlightPhase::Drift),
            (FlightPhase::Drift, FlightPhase::Stage1),
            (FlightPhase::Stage1, FlightPhase::Stage2),
            (FlightPhase::Stage2, FlightPhase::Stage3),
            (FlightPhase::Stage3, FlightPhase::Coast),
        ]
    );
    assert_eq!(
        fsw.cutoff_reason(),
        Some(zulu_fsw::sequencer::CutoffReason::Burnout)
    );
    assert!(!fsw.is_safe());
    assert_eq!(fsw.telemetry().frames_accepted, 32_001);
}

#[test]
fn drift_rcs_hold_is_nose_down_on_both_jets() {
    let mut fsw = fsw();
    // The first frame's theta is the hold reference + 1 deg nose-down offset: the vehicle sits
    // 1 deg above the hold attitude, so both jets push the nose down (u > 0, force +z ahead of
    // the CG) by the hand value of the mixing doc test, 0.4941, and the gimbals stay at mount.
    let c = fsw.step(&frame(0));
    assert_eq!(c.phase, FlightPhase::Drift as u8);
    assert!(
        (c.rcs_throttle[0] - 0.4941).abs() < 1e-3 && c.rcs_throttle[0] == c.rcs_throttle[1],
        "{c:?}"
    );
    assert_eq!(c.gimbal_pitch_cmd_rad, [mount(); 3]);
    assert_eq!(c.gimbal_yaw_cmd_rad, [0.0; 3]);
    // Pitching down at 0.1 rad/s the damping term reverses it: 2*0.8*1.5*0.1 = 0.24 rad/s^2 up.
    let mut f = frame(1);
    f.gyro_rate_rad_s[1] = -0.1;
    let c = fsw.step(&f);
    assert!(c.rcs_throttle[0] < 0.0 && c.rcs_throttle[0] == c.rcs_throttle[1]);
}

#[test]
fn stage1_and_upper_stage_mixing_in_the_cycle() {
    let mut fsw = fsw();
    let mut c = ActuatorCommand::default();
    for k in 0..=3000 {
        let mut f = frame(k);
        if k == 3000 {
            // 30 s: 1 deg roll error, theta on command.
            f.nav_euler_rad[0] = 1f64.to_radians();
        }
        c = fsw.step(&f);
    }
    assert_eq!(c.phase, FlightPhase::Stage1 as u8);
    let d = fsw.telemetry().accel_demand_rad_s2;
    // Roll demand -Kp_phi*phi - Kr... at 30 s: -1.27 * 0.0174533 = -0.022166 (beta, p, r, psi 0).
    assert!((d[0] + 1.27 * 1f64.to_radians()).abs() < 1e-3, "{d:?}");
    // Differential pitch: dy1 - dy2 = 2 Kml1 p_dot.
    let diff = c.gimbal_pitch_cmd_rad[0] - c.gimbal_pitch_cmd_rad[1];
    assert!((diff - 2.0 * 0.072 * d[0]).abs() < 1e-12);
    let common = 0.5 * (c.gimbal_pitch_cmd_rad[0] + c.gimbal_pitch_cmd_rad[1]) - mount();
    assert!((common - (-0.112) * d[1]).abs() < 1e-12);
    assert_eq!(c.gimbal_pitch_cmd_rad[2], mount());
    assert_eq!(c.rcs_throttle, [0.0, 0.0]);

    for k in 3001..=10_000 {
        let mut f = frame(k);
        if k == 10_000 {
            f.nav_euler_rad[0] = 1f64.to_radians();
            // Above the atmosphere the estimator uses the nav alpha, which the fixture builds
            // equal to theta_cmd - gamma_cmd: no pitch error, so the mixing is not clipped.
            f.nav_alt_ft = 300_000.0;
        }
        c = fsw.step(&f);
    }
    assert_eq!(c.phase, FlightPhase::Stage2 as u8);
    let d = fsw.telemetry().accel_demand_rad_s2;
    // 100 s: slot 2 only, Kml2 -0.129, Kml3 -0.132 (clipped at mount -/+ 5 deg); roll through
    // the jets, 33000/6400 per rad/s^2, plus the roll of the engine side force at the stage-2
    // gimbal 0.005 ft above the believed CG: -(0 - 0.005) * 370 klb * sin(dz), cancelled.
    let five = 5f64.to_radians();
    assert_eq!(
        (c.gimbal_pitch_cmd_rad[0], c.gimbal_pitch_cmd_rad[1]),
        (mount(), mount())
    );
    // Stage-2 pitch trim: thrust through the believed CG (-205, 0.005) from the gimbal
    // (-244.6, 0): atan2(-0.005, 39.6) = -0.00723 deg.
    let trim = zulu_fsw::mixing::thrust_through_cg_pitch_rad(-244.6, 0.0, -205.0, 0.005);
    assert!((trim.to_degrees() + 0.007234).abs() < 1e-5);
    let dy = trim - 0.129 * d[1];
    assert!((dy - mount()).abs() < five, "not clipped: {dy}");
    assert!((c.gimbal_pitch_cmd_rad[2] - dy).abs() < 1e-12);
    let dz = (-0.132 * d[2]).clamp(-five, five);
    assert!((c.gimbal_yaw_cmd_rad[2] - dz).abs() < 1e-12);
    let induced = 0.005 * 370_000.0 * dz.sin();
    let u = 33_000.0 / 6400.0 * d[0] - induced / 6400.0;
    assert!(
        (c.rcs_throttle[1] - u).abs() < 1e-12 && (c.rcs_throttle[0] + u).abs() < 1e-12,
        "{c:?}"
    );
}

#[test]
fn validation_counters_hold_and_safe_mode() {
    let mut fsw = fsw();
    let mut k = 0;
    let mut good = || {
        k += 1;
        frame(k)
    };
    for _ in 0..600 {
        fsw.step(&good());
    }
    let held = fsw.step(&good());
    let tm0 = fsw.telemetry();
    let last_good_seq = tm0.seq;
    // One of each rejection; each answered with the held command.
    let mut nan = frame(last_good_seq + 1);
    nan.nav_euler_rad[1] = f64::NAN;
    let mut range = frame(last_good_seq + 1);
    range.accel_specific_force_ft_s2[2] = 5000.0;
    let dup = frame(last_good_seq);
    let back = frame(last_good_seq - 3);
    let mut stale = frame(last_good_seq + 1);
    stale.stamp = frame(last_good_seq).stamp;
    for f in [nan, range, dup, back] {
        let c = fsw.step(&f);
        assert_eq!(c.gimbal_pitch_cmd_rad, held.gimbal_pitch_cmd_rad);
        assert_eq!(c.seq, f.seq);
        assert!(!c.safe_mode.is_set());
    }
    let tm = fsw.telemetry();
    assert_eq!(
        (
            tm.rejected_non_finite,
            tm.rejected_out_of_range,
            tm.rejected_duplicate,
            tm.rejected_out_of_order,
            tm.rejected_stale
        ),
        (1, 1, 1, 1, 0)
    );
    assert_eq!(tm.consecutive_bad, 4);
    assert_eq!(
        tm.seq, last_good_seq,
        "the last good frame stays the reference"
    );
    assert_eq!(tm.alpha_est_rad, tm0.alpha_est_rad, "estimate held");
    // The fifth bad cycle (default max_bad_cycles = 5) enters safe mode.
    let c = fsw.step(&stale);
    assert_eq!(fsw.telemetry().rejected_stale, 1);
    assert!(c.safe_mode.is_set() && fsw.is_safe());
    assert_eq!(c.phase, FlightPhase::Safe as u8);
    assert_eq!(c.gimbal_pitch_cmd_rad, [mount(); 3]);
    assert_eq!(c.gimbal_yaw_cmd_rad, [0.0; 3]);
    assert_eq!(c.rcs_throttle, [0.0; 2]);
    assert!(
        c.ignite_stage1.is_set(),
        "latched discretes survive safe mode"
    );
    assert_eq!(fsw.last_transition().unwrap().to, FlightPhase::Safe);
    // A time jump (data resume 2 s later): accepted in safe mode (monotonic), and after
    // recovery_good_cycles = 10 good frames control resumes in the mission phase.
    let base = last_good_seq + 300;
    for i in 0..9 {
        let c = fsw.step(&frame(base + i));
        assert!(
            c.safe_mode.is_set(),
            "still safe after {} good frames",
            i + 1
        );
    }
    let c = fsw.step(&frame(base + 9));
    assert!(
        !c.safe_mode.is_set() && c.phase == FlightPhase::Stage1 as u8,
        "{c:?}"
    );
    assert_eq!(fsw.last_transition().unwrap().from, FlightPhase::Safe);
    assert_eq!(fsw.telemetry().consecutive_bad, 0);
}

#[test]
fn missing_frames_count_as_stale_and_lead_to_safe_mode() {
    let mut fsw = fsw();
    for k in 0..700 {
        fsw.step(&frame(k));
    }
    let held = fsw.step(&frame(700));
    for i in 1..=4 {
        let c = fsw.step_without_frame();
        assert_eq!(
            (c.seq, c.gimbal_pitch_cmd_rad),
            (700, held.gimbal_pitch_cmd_rad),
            "held, answering the last frame"
        );
        assert!(!c.safe_mode.is_set());
        assert_eq!(fsw.telemetry().rejected_stale, i);
    }
    let c = fsw.step_without_frame();
    assert!(c.safe_mode.is_set() && c.phase == FlightPhase::Safe as u8);
    assert_eq!(c.gimbal_pitch_cmd_rad, [mount(); 3]);
}

#[test]
fn latching_safe_mode_never_recovers() {
    let cfg = FswConfig {
        safe_mode_latching: true,
        max_bad_cycles: 2,
        ..FswConfig::default()
    };
    let mut fsw = FlightSoftware::new(params(), cfg).unwrap();
    fsw.step(&frame(0));
    fsw.step(&frame(0));
    fsw.step(&frame(0));
    assert!(fsw.is_safe());
    for k in 1..200 {
        assert!(fsw.step(&frame(k)).safe_mode.is_set());
    }
}

/// xorshift64*: a deterministic generator so the fuzz run is reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn f(&mut self) -> f64 {
        match self.next() % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => f64::MAX,
            4 => -0.0,
            5 => f64::MIN_POSITIVE,
            _ => {
                (self.next() as f64 / u64::MAX as f64 - 0.5)
                    * 10f64.powi((self.next() % 12) as i32 - 4)
            }
        }
    }
}

#[test]
fn fuzz_random_frames_never_panic_nor_exceed_limits() {
    let mut fsw = fsw();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for k in 0..100_000u64 {
        let f = if rng.next().is_multiple_of(3) {
            // Mostly-valid frames keep the FSW in and out of safe mode.
            let mut f = frame(k);
            f.gyro_rate_rad_s[(rng.next() % 3) as usize] = rng.f() * 1e-3;
            f
        } else {
            let mut f = frame(k);
            f.seq = match rng.next() % 4 {
                0 => rng.next(),
                1 => k.saturating_sub(rng.next() % 5),
                _ => k,
            };
            f.stamp.sec = (rng.next() % 500) as i32 - 10;
            f.stamp.nanosec = (rng.next() % 1_100_000_000) as u32;
            f.gyro_rate_rad_s = [rng.f(), rng.f(), rng.f()];
            f.accel_specific_force_ft_s2 = [rng.f(), rng.f(), rng.f()];
            f.nav_euler_rad = [rng.f(), rng.f(), rng.f()];
            f.nav_vel_ned_ft_s = [rng.f(), rng.f(), rng.f()];
            f.nav_alt_ft = rng.f() * 1e4;
            f.nav_lat_rad = rng.f();
            f.nav_gamma_rad = rng.f();
            f.nav_heading_rad = rng.f();
            f.gimbal_pitch_rad = [rng.f(), rng.f(), rng.f()];
            f.gimbal_yaw_rad = [rng.f(), rng.f(), rng.f()];
            f.engine_on = [
                rng.next().is_multiple_of(2),
                rng.next().is_multiple_of(2),
                rng.next().is_multiple_of(2),
            ]
            .map(Flag::new);
            f.stage = (rng.next() % 5) as u8;
            f
        };
        let c = fsw.step(&f);
        assert!(within_limits(&c), "k {k}: {c:?} from {f:?}");
        let tm = fsw.telemetry();
        assert!(
            tm.alpha_est_rad.is_finite()
                && tm.beta_est_rad.is_finite()
                && tm.accel_demand_rad_s2.iter().all(|v| v.is_finite())
        );
    }
    let tm = fsw.telemetry();
    let rejected = tm.rejected_non_finite
        + tm.rejected_out_of_range
        + tm.rejected_duplicate
        + tm.rejected_out_of_order
        + tm.rejected_stale;
    assert_eq!(tm.frames_accepted + rejected, 100_000);
    assert!(tm.rejected_non_finite > 0 && tm.rejected_out_of_range > 0 && tm.frames_accepted > 0);
}
