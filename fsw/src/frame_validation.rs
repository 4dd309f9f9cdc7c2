//! Input validation of one sensor frame, inside the cycle: non-finite values, values outside
//! their physical range, a repeated or backward sequence number, a stamp that does not advance
//! or that disagrees with the sequence step (a jump). Pure and allocation-free.
//!
//! A frame whose bytes are not a message (an `engine_on` flag byte other than 0/1, a non-zero
//! padding byte: [`zulu_msgs::WireCheck`]) never reaches the FSW process's flight computer:
//! the bus refuses it and the loop counts it by cause (`fsw_stats.json` `bus_rejected`). Here
//! it is out of range, the library's own guard for any other caller.

use zulu_msgs::{SensorFrame, WireCheck};

use crate::SensorLimits;

/// Why a frame was rejected (one counter each in `FswTelemetry`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    NonFinite,
    OutOfRange,
    Duplicate,
    OutOfOrder,
    /// Stamp did not advance, jumped against the sequence step, or the gap is too long.
    Stale,
}

/// The last accepted frame's sequence number and stamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Anchor {
    pub seq: u64,
    pub stamp_ns: i64,
}

/// Timing rules of [`check_frame`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingRules {
    pub period_s: f64,
    pub tolerance_s: f64,
    pub max_gap_s: f64,
    /// Only require `seq` and stamp to increase (used in safe mode to re-anchor after a
    /// genuine time discontinuity).
    pub relaxed: bool,
}

/// The slack of the stamp comparisons (s): bus stamps are whole nanoseconds, each within half
/// a nanosecond of its frame's time, so a stamp difference is within 1 ns of the period's
/// multiple (a period such as 1/300 s is no whole number of ns); 2 ns also covers the f64
/// rounding of the comparison. Without it `stamp_tolerance_s = 0` or `max_frame_gap_s` equal
/// to the period, both allowed, would refuse genuine frames.
pub const STAMP_SLACK_S: f64 = 2e-9;

fn finite(a: &[f64]) -> bool {
    a.iter().all(|v| v.is_finite())
}

fn within(a: &[f64], max: f64) -> bool {
    a.iter().all(|v| v.abs() <= max)
}

/// Checks `f`; on success returns the stamp step from the anchor (s), 0 for the first frame.
pub fn check_frame(
    f: &SensorFrame,
    anchor: Option<Anchor>,
    lim: &SensorLimits,
    timing: &TimingRules,
) -> Result<f64, Rejection> {
    let scalars = [
        f.nav_lat_rad,
        f.nav_lon_rad,
        f.nav_alt_ft,
        f.nav_gamma_rad,
        f.nav_heading_rad,
    ];
    if !(finite(&f.gyro_rate_rad_s)
        && finite(&f.accel_specific_force_ft_s2)
        && finite(&f.nav_euler_rad)
        && finite(&f.nav_vel_ned_ft_s)
        && finite(&scalars)
        && finite(&f.gimbal_pitch_rad)
        && finite(&f.gimbal_yaw_rad))
    {
        return Err(Rejection::NonFinite);
    }
    use std::f64::consts::{FRAC_PI_2, PI};
    let eps = 1e-9;
    let stamp_ok = f.stamp.nanosec < 1_000_000_000
        && f.stamp.sec >= 0
        && f.stamp.as_secs_f64() <= lim.stamp_max_s;
    if !(stamp_ok
        && within(&f.gyro_rate_rad_s, lim.gyro_max_rad_s)
        && within(&f.accel_specific_force_ft_s2, lim.accel_max_ft_s2)
        && f.nav_euler_rad[0].abs() <= PI + eps
        && f.nav_euler_rad[1].abs() <= FRAC_PI_2 + eps
        && f.nav_euler_rad[2].abs() <= 2.0 * PI + eps
        && within(&f.nav_vel_ned_ft_s, lim.speed_max_ft_s)
        && f.nav_lat_rad.abs() <= FRAC_PI_2 + eps
        && f.nav_lon_rad.abs() <= 2.0 * PI + eps
        && f.nav_alt_ft >= lim.alt_min_ft
        && f.nav_alt_ft <= lim.alt_max_ft
        && f.nav_gamma_rad.abs() <= FRAC_PI_2 + eps
        && f.nav_heading_rad.abs() <= 2.0 * PI + eps
        && within(&f.gimbal_pitch_rad, lim.gimbal_max_rad)
        && within(&f.gimbal_yaw_rad, lim.gimbal_max_rad)
        && (1..=3).contains(&f.stage)
        && f.wire_check().is_ok())
    {
        return Err(Rejection::OutOfRange);
    }
    let Some(a) = anchor else { return Ok(0.0) };
    if f.seq == a.seq {
        return Err(Rejection::Duplicate);
    }
    if f.seq < a.seq {
        return Err(Rejection::OutOfOrder);
    }
    let dt = (f.stamp.as_nanos() - a.stamp_ns) as f64 * 1e-9;
    if !(dt > 0.0) {
        return Err(Rejection::Stale);
    }
    if timing.relaxed {
        return Ok(dt);
    }
    let expected = (f.seq - a.seq) as f64 * timing.period_s;
    if (dt - expected).abs() > timing.tolerance_s + STAMP_SLACK_S
        || dt > timing.max_gap_s + STAMP_SLACK_S
    {
        return Err(Rejection::Stale);
    }
    Ok(dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::Time;

    fn frame(seq: u64, t: f64) -> SensorFrame {
        SensorFrame {
            seq,
            stamp: Time::from_secs_f64(t),
            stage: 1,
            nav_alt_ft: 43_000.0,
            ..Default::default()
        }
    }

    fn rules() -> TimingRules {
        TimingRules {
            period_s: 0.01,
            tolerance_s: 0.002,
            max_gap_s: 0.2,
            relaxed: false,
        }
    }

    /// A period that is no whole number of ns (300 Hz), at the tightest rules allowed
    /// (`stamp_tolerance_s = 0`, `max_frame_gap_s` = the period): every genuine frame is
    /// taken; a stamp off by more than the slack is not.
    #[test]
    fn whole_nanosecond_stamps_pass_the_tightest_rules_allowed() {
        let lim = SensorLimits::default();
        let period_s = 1.0 / 300.0;
        let tight = TimingRules {
            period_s,
            tolerance_s: 0.0,
            max_gap_s: period_s,
            relaxed: false,
        };
        for k in 0..3000u64 {
            let prev = frame(k, k as f64 * period_s);
            let a = Some(Anchor {
                seq: k,
                stamp_ns: prev.stamp.as_nanos(),
            });
            let next = frame(k + 1, (k + 1) as f64 * period_s);
            assert!(
                check_frame(&next, a, &lim, &tight).is_ok(),
                "frame {}",
                k + 1
            );
            let mut late = next;
            late.stamp = Time::from_secs_f64((next.stamp.as_nanos() + 4) as f64 * 1e-9);
            assert_eq!(check_frame(&late, a, &lim, &tight), Err(Rejection::Stale));
        }
    }

    #[test]
    fn each_rejection() {
        let lim = SensorLimits::default();
        let a = Some(Anchor {
            seq: 10,
            stamp_ns: Time::from_secs_f64(0.1).as_nanos(),
        });
        let dt = check_frame(&frame(11, 0.11), a, &lim, &rules()).unwrap();
        assert!((dt - 0.01).abs() < 1e-9, "{dt}");
        let mut f = frame(11, 0.11);
        f.gyro_rate_rad_s[1] = f64::NAN;
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::NonFinite)
        );
        let mut f = frame(11, 0.11);
        f.accel_specific_force_ft_s2[0] = f64::INFINITY;
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::NonFinite)
        );
        let mut f = frame(11, 0.11);
        f.gyro_rate_rad_s[0] = 4.0;
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::OutOfRange)
        );
        let mut f = frame(11, 0.11);
        f.stage = 0;
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::OutOfRange)
        );
        let mut f = frame(11, 0.11);
        f.engine_on[1] = zulu_msgs::Flag::from_byte(2);
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::OutOfRange)
        );
        let mut f = frame(11, 0.11);
        f.stamp.nanosec = 2_000_000_000;
        assert_eq!(
            check_frame(&f, a, &lim, &rules()),
            Err(Rejection::OutOfRange)
        );
        assert_eq!(
            check_frame(&frame(10, 0.11), a, &lim, &rules()),
            Err(Rejection::Duplicate)
        );
        assert_eq!(
            check_frame(&frame(9, 0.11), a, &lim, &rules()),
            Err(Rejection::OutOfOrder)
        );
        assert_eq!(
            check_frame(&frame(11, 0.1), a, &lim, &rules()),
            Err(Rejection::Stale)
        );
        // Jump: one seq step but 0.05 s of stamp.
        assert_eq!(
            check_frame(&frame(11, 0.15), a, &lim, &rules()),
            Err(Rejection::Stale)
        );
        // Skipped frames: three seq steps and 0.03 s is consistent.
        assert!(check_frame(&frame(13, 0.13), a, &lim, &rules()).is_ok());
        // Too long a gap even if consistent.
        assert_eq!(
            check_frame(&frame(40, 0.4), a, &lim, &rules()),
            Err(Rejection::Stale)
        );
        // Relaxed (safe mode): only monotonic.
        let relaxed = TimingRules {
            relaxed: true,
            ..rules()
        };
        assert!(check_frame(&frame(11, 5.0), a, &lim, &relaxed).is_ok());
        assert_eq!(
            check_frame(&frame(11, 0.05), a, &lim, &relaxed),
            Err(Rejection::Stale)
        );
        // First frame: no anchor, only values.
        assert_eq!(check_frame(&frame(0, 0.0), None, &lim, &rules()), Ok(0.0));
    }
}
