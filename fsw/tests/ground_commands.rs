//! Ground commands applied by the FlightSoftware at frame boundaries: safe mode entered and
//! held by the ground and released by it, the heading maneuver retargeted, every rejection
//! counted without any effect on the flight, and random commands that never panic.

mod common;

use common::*;
use zulu_fsw::ground_command::{GroundAction, GroundRejection};
use zulu_fsw::{FlightSoftware, FswConfig};
use zulu_msgs::{FlightPhase, GroundCommand, GroundCommandCode};

fn command(seq: u64, t_s: f64, code: GroundCommandCode) -> GroundCommand {
    GroundCommand {
        seq,
        stamp: Time::from_secs_f64(t_s),
        code: code as u8,
        heading_change_rad: 0.0,
        ..Default::default()
    }
}

/// An FSW flown through frames 0..k (k/100 s).
fn flown_to(k: u64) -> FlightSoftware {
    let mut fsw = fsw();
    for i in 0..k {
        fsw.step(&frame(i));
    }
    fsw
}

#[test]
fn safe_mode_entered_by_the_ground_is_held_until_the_ground_releases_it() {
    let mut fsw = flown_to(1000);
    assert_eq!(
        fsw.apply_ground_command(&command(7, 9.99, GroundCommandCode::SafeModeEnter)),
        Ok(GroundAction::EnterSafeMode)
    );
    // The very next frame is answered safe: gimbals at the mount, RCS off, phase Safe.
    let c = fsw.step(&frame(1000));
    assert!(
        c.safe_mode.is_set() && c.phase == FlightPhase::Safe as u8,
        "{c:?}"
    );
    assert_eq!(c.gimbal_pitch_cmd_rad, [mount(); 3]);
    assert_eq!(c.rcs_throttle, [0.0; 2]);
    assert!(c.ignite_stage1.is_set(), "latched discretes stay");
    let tm = fsw.telemetry();
    assert_eq!((tm.ground_accepted, tm.ground_last_seq), (1, 7));
    assert!(tm.ground_safe_hold.is_set() && tm.safe_mode.is_set());
    // Good data for far longer than recovery_good_cycles (10): still safe, held.
    for k in 1001..1300 {
        assert!(fsw.step(&frame(k)).safe_mode.is_set(), "k {k}");
    }
    assert_eq!(
        fsw.apply_ground_command(&command(8, 12.99, GroundCommandCode::SafeModeExit)),
        Ok(GroundAction::ReleaseSafeMode)
    );
    assert!(!fsw.telemetry().ground_safe_hold.is_set());
    // Released after hundreds of good frames: control resumes at the next one.
    let c = fsw.step(&frame(1300));
    assert!(
        !c.safe_mode.is_set() && c.phase == FlightPhase::Stage1 as u8,
        "{c:?}"
    );
    assert_eq!(fsw.telemetry().ground_accepted, 2);
    assert_eq!(fsw.last_transition().unwrap().from, FlightPhase::Safe);
}

#[test]
fn a_release_does_not_lift_a_latching_safe_mode() {
    let cfg = FswConfig {
        safe_mode_latching: true,
        ..FswConfig::default()
    };
    let mut fsw = FlightSoftware::new(params(), cfg).unwrap();
    for k in 0..600 {
        fsw.step(&frame(k));
    }
    fsw.apply_ground_command(&command(1, 5.99, GroundCommandCode::SafeModeEnter))
        .unwrap();
    fsw.step(&frame(600));
    fsw.apply_ground_command(&command(2, 6.0, GroundCommandCode::SafeModeExit))
        .unwrap();
    for k in 601..700 {
        assert!(fsw.step(&frame(k)).safe_mode.is_set(), "k {k}");
    }
}

#[test]
fn a_heading_change_retargets_the_maneuver_from_where_the_command_is() {
    let rate = FswConfig::default().heading_change_rate_deg_s.to_radians();
    let change = -3f64.to_radians();
    let mut planned = flown_to(2000);
    let mut fsw = flown_to(2000);
    let mut h = command(1, 19.99, GroundCommandCode::HeadingChange);
    h.heading_change_rad = change;
    assert_eq!(
        fsw.apply_ground_command(&h),
        Ok(GroundAction::HeadingChange { change_rad: change })
    );
    // From the frame boundary at 19.99 s the command ramps towards ref - 3 deg (ref = 0, the
    // heading of the first frame) at the configured rate; the plan would hold 0 until 40 s.
    for k in 2000..=8000u64 {
        fsw.step(&frame(k));
        planned.step(&frame(k));
        let t = k as f64 * 0.01;
        let expected = (-(rate * (t - 19.99))).max(change);
        let got = fsw.telemetry().heading_cmd_rad;
        assert!((got - expected).abs() < 1e-9, "t {t}: {got} vs {expected}");
    }
    assert!((fsw.telemetry().heading_cmd_rad - change).abs() < 1e-12);
    // The planned +2 deg maneuver at 40 s no longer applies; without the command it does.
    assert!((planned.telemetry().heading_cmd_rad - 2f64.to_radians()).abs() < 1e-12);
    // A second change starts from where the command is (-3 deg) and ramps to +1 deg.
    let mut h2 = command(2, 80.0, GroundCommandCode::HeadingChange);
    h2.heading_change_rad = 1f64.to_radians();
    fsw.apply_ground_command(&h2).unwrap();
    fsw.step(&frame(8001));
    let got = fsw.telemetry().heading_cmd_rad;
    assert!((got - (change + rate * 0.01)).abs() < 1e-9, "{got}");
    // Heading changes stay clear of safe mode.
    assert!(!fsw.is_safe());
}

#[test]
fn every_rejection_is_counted_and_changes_nothing() {
    let mut reference = flown_to(1500);
    let mut fsw = flown_to(1500);
    let ok = command(5, 14.99, GroundCommandCode::SafeModeExit);
    // The accepted one first, so the sequence rules have a last seq to check against
    // (releasing a hold that is not there changes nothing either).
    assert!(fsw.apply_ground_command(&ok).is_ok());
    let mut heading_nan = command(6, 14.99, GroundCommandCode::HeadingChange);
    heading_nan.heading_change_rad = f64::NAN;
    let mut heading_far = command(6, 14.99, GroundCommandCode::HeadingChange);
    heading_far.heading_change_rad = 20f64.to_radians();
    let mut bad_stamp = command(6, 14.99, GroundCommandCode::SafeModeEnter);
    bad_stamp.stamp.nanosec = 2_000_000_000;
    let cases = [
        (heading_nan, GroundRejection::NonFinite),
        (
            GroundCommand {
                code: 0,
                ..command(6, 14.99, GroundCommandCode::SafeModeEnter)
            },
            GroundRejection::UnknownCode,
        ),
        (
            GroundCommand {
                code: 200,
                ..command(6, 14.99, GroundCommandCode::SafeModeEnter)
            },
            GroundRejection::UnknownCode,
        ),
        (heading_far, GroundRejection::OutOfRange),
        (bad_stamp, GroundRejection::OutOfRange),
        (
            command(5, 14.99, GroundCommandCode::SafeModeEnter),
            GroundRejection::Duplicate,
        ),
        (
            command(4, 14.99, GroundCommandCode::SafeModeEnter),
            GroundRejection::OutOfOrder,
        ),
        (
            command(6, 9.98, GroundCommandCode::SafeModeEnter),
            GroundRejection::Stale,
        ),
        (
            command(6, 20.0, GroundCommandCode::SafeModeEnter),
            GroundRejection::Stale,
        ),
    ];
    for (cmd, why) in cases {
        assert_eq!(fsw.apply_ground_command(&cmd), Err(why), "{cmd:?}");
    }
    let tm = fsw.telemetry();
    assert_eq!(
        (
            tm.ground_accepted,
            tm.ground_rejected_non_finite,
            tm.ground_rejected_unknown_code,
            tm.ground_rejected_out_of_range,
            tm.ground_rejected_duplicate,
            tm.ground_rejected_out_of_order,
            tm.ground_rejected_stale,
        ),
        (1, 1, 2, 2, 1, 1, 2)
    );
    assert_eq!(tm.ground_last_seq, 5, "rejections do not move the last seq");
    // The flight is exactly the one without any ground command.
    for k in 1500..2500 {
        assert_eq!(fsw.step(&frame(k)), reference.step(&frame(k)), "k {k}");
    }
}

/// A forged command numbered 2^64-1 (or any far jump, before or after the station's first)
/// is refused and counted without moving the last seq, so the real station's next command is
/// accepted; a jump of exactly the window is still taken.
#[test]
fn a_far_seq_jump_is_refused_and_cannot_lock_the_ground_station_out() {
    use zulu_fsw::ground_command::GROUND_SEQ_WINDOW;
    let mut fsw = flown_to(1000);
    let t = 9.99;
    for seq in [u64::MAX, GROUND_SEQ_WINDOW + 1, 1 << 40] {
        assert_eq!(
            fsw.apply_ground_command(&command(seq, t, GroundCommandCode::SafeModeEnter)),
            Err(GroundRejection::SeqJump),
            "first command, seq {seq}"
        );
    }
    assert!(fsw
        .apply_ground_command(&command(1, t, GroundCommandCode::HeadingChange))
        .is_ok());
    for seq in [u64::MAX, 1 + GROUND_SEQ_WINDOW + 1, u64::MAX / 2] {
        assert_eq!(
            fsw.apply_ground_command(&command(seq, t, GroundCommandCode::SafeModeEnter)),
            Err(GroundRejection::SeqJump),
            "after seq 1, seq {seq}"
        );
    }
    let tm = fsw.telemetry();
    assert_eq!((tm.ground_rejected_seq_jump, tm.ground_last_seq), (6, 1));
    assert!(!tm.safe_mode.is_set(), "no jump was applied");
    assert_eq!(
        fsw.apply_ground_command(&command(2, t, GroundCommandCode::SafeModeEnter)),
        Ok(GroundAction::EnterSafeMode),
        "the station's next command"
    );
    assert!(fsw
        .apply_ground_command(&command(
            2 + GROUND_SEQ_WINDOW,
            t,
            GroundCommandCode::SafeModeExit
        ))
        .is_ok());
    assert_eq!(fsw.telemetry().ground_last_seq, 2 + GROUND_SEQ_WINDOW);
}

#[test]
fn before_the_first_frame_there_is_no_time_to_check_a_command_against() {
    let mut fsw = fsw();
    assert_eq!(
        fsw.apply_ground_command(&command(1, 0.0, GroundCommandCode::SafeModeEnter)),
        Err(GroundRejection::Stale)
    );
    assert_eq!(fsw.telemetry().ground_rejected_stale, 1);
    assert!(!fsw.step(&frame(0)).safe_mode.is_set());
    // Once the FSW has a time, the same seq is accepted (rejections do not consume it).
    assert!(fsw
        .apply_ground_command(&command(1, 0.0, GroundCommandCode::SafeModeEnter))
        .is_ok());
}

#[test]
fn the_age_limit_is_the_configured_one() {
    let cfg = FswConfig {
        ground_command_max_age_s: 30.0,
        ..FswConfig::default()
    };
    let mut fsw = FlightSoftware::new(params(), cfg).unwrap();
    for k in 0..4001 {
        fsw.step(&frame(k));
    }
    // 40 s now: a 25 s old command passes at 30 s, a 31 s old one does not.
    assert!(fsw
        .apply_ground_command(&command(1, 15.0, GroundCommandCode::SafeModeExit))
        .is_ok());
    assert_eq!(
        fsw.apply_ground_command(&command(2, 8.99, GroundCommandCode::SafeModeExit)),
        Err(GroundRejection::Stale)
    );
    let e = config_error(FswConfig {
        ground_command_max_age_s: 0.0,
        ..FswConfig::default()
    });
    assert!(e.contains("ground_command_max_age_s"), "{e}");
}

/// xorshift64*: deterministic random ground commands between the frames of a flight.
#[test]
fn random_ground_commands_never_panic_nor_command_out_of_limits() {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        s.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    let specials = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -0.0];
    let mut fsw = fsw();
    let mut outcomes = 0u64;
    for k in 0..20_000u64 {
        if next() % 8 == 0 {
            let r = next();
            let cmd = GroundCommand {
                // Mostly a station's numbering (repeats, small steps), sometimes a far jump.
                seq: if r % 3 == 0 { r >> 40 } else { outcomes / 2 },
                stamp: Time {
                    sec: ((next() % 400) as i32) - 50,
                    nanosec: (next() % 1_100_000_000) as u32,
                },
                code: (next() % 6) as u8,
                heading_change_rad: if r % 5 == 0 {
                    specials[(r >> 8) as usize % specials.len()]
                } else {
                    ((next() % 1000) as f64 / 1000.0 - 0.5) * 0.5
                },
                ..Default::default()
            };
            let _ = fsw.apply_ground_command(&cmd);
            outcomes += 1;
        }
        let c = fsw.step(&frame(k));
        assert!(within_limits(&c), "k {k}: {c:?}");
    }
    let tm = fsw.telemetry();
    let counted = tm.ground_accepted
        + tm.ground_rejected_non_finite
        + tm.ground_rejected_unknown_code
        + tm.ground_rejected_out_of_range
        + tm.ground_rejected_duplicate
        + tm.ground_rejected_out_of_order
        + tm.ground_rejected_seq_jump
        + tm.ground_rejected_stale;
    assert_eq!(counted, outcomes, "every command is counted exactly once");
    assert!(
        tm.ground_accepted > 0 && tm.ground_rejected_stale > 0 && tm.ground_rejected_seq_jump > 0,
        "{tm:?}"
    );
}
