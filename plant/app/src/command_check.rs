//! The plant's acceptance of an actuator command: the answer to the frame it just sent,
//! finite, in range. Everything else is rejected and counted by cause.
//!
//! A command whose bytes are not a message (a flag byte other than 0/1:
//! [`zulu_msgs::WireCheck`]) is refused by the bus before it gets here and counted by cause
//! (`plant_stats.json` `bus_rejected`); here it is out of range, the check's own guard for any
//! other caller.

use zulu_msgs::{ActuatorCommand, FlightPhase, Time, WireCheck};
pub use zulu_runtime::stats::RejectCounts;

/// Largest gimbal deflection a command may ask for (rad): far beyond the +/-5 deg travel
/// (seed section 3.1) about the 0.7 deg mount, so only garbage is refused; the actuator
/// model clips what passes.
pub const MAX_GIMBAL_CMD_RAD: f64 = 0.35;

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    NonFinite,
    OutOfRange,
    /// Answers the frame already answered.
    Duplicate,
    /// Answers an older frame, or one not sent yet.
    OutOfOrder,
    /// The right seq with the wrong stamp: not an answer to this frame.
    Stale,
}

impl Rejection {
    /// Counts this rejection under its cause.
    pub fn count_in(self, counts: &mut RejectCounts) {
        let n = match self {
            Rejection::NonFinite => &mut counts.non_finite,
            Rejection::OutOfRange => &mut counts.out_of_range,
            Rejection::Duplicate => &mut counts.duplicate,
            Rejection::OutOfOrder => &mut counts.out_of_order,
            Rejection::Stale => &mut counts.stale,
        };
        *n += 1;
    }
}

/// Checks `cmd` as the answer to frame `seq` stamped `stamp`; `last_accepted` is the seq of
/// the last command taken (None before the first).
pub fn check_command(
    cmd: &ActuatorCommand,
    seq: u64,
    stamp: Time,
    last_accepted: Option<u64>,
) -> Result<(), Rejection> {
    let values = cmd
        .gimbal_pitch_cmd_rad
        .iter()
        .chain(&cmd.gimbal_yaw_cmd_rad)
        .chain(&cmd.rcs_throttle);
    if values.clone().any(|v| !v.is_finite()) {
        return Err(Rejection::NonFinite);
    }
    if Some(cmd.seq) == last_accepted {
        return Err(Rejection::Duplicate);
    }
    if cmd.seq != seq {
        return Err(Rejection::OutOfOrder);
    }
    if cmd.stamp != stamp {
        return Err(Rejection::Stale);
    }
    let gimbal_ok = cmd
        .gimbal_pitch_cmd_rad
        .iter()
        .chain(&cmd.gimbal_yaw_cmd_rad)
        .all(|g| g.abs() <= MAX_GIMBAL_CMD_RAD);
    let rcs_ok = cmd.rcs_throttle.iter().all(|u| u.abs() <= 1.0);
    if !gimbal_ok
        || !rcs_ok
        || FlightPhase::from_u8(cmd.phase).is_none()
        || cmd.wire_check().is_err()
    {
        return Err(Rejection::OutOfRange);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good(seq: u64) -> ActuatorCommand {
        ActuatorCommand {
            seq,
            stamp: Time::from_secs_f64(seq as f64 * 0.01),
            phase: 2,
            ..Default::default()
        }
    }

    #[test]
    fn each_fault_is_named() {
        let t = |s: u64| Time::from_secs_f64(s as f64 * 0.01);
        assert_eq!(check_command(&good(5), 5, t(5), Some(4)), Ok(()));
        assert_eq!(
            check_command(&good(4), 5, t(5), Some(4)),
            Err(Rejection::Duplicate)
        );
        assert_eq!(
            check_command(&good(3), 5, t(5), Some(4)),
            Err(Rejection::OutOfOrder)
        );
        assert_eq!(
            check_command(&good(6), 5, t(5), Some(4)),
            Err(Rejection::OutOfOrder)
        );
        let mut c = good(5);
        c.stamp = t(4);
        assert_eq!(check_command(&c, 5, t(5), Some(4)), Err(Rejection::Stale));
        let mut c = good(5);
        c.rcs_throttle[1] = f64::NAN;
        assert_eq!(
            check_command(&c, 5, t(5), Some(4)),
            Err(Rejection::NonFinite)
        );
        let mut c = good(5);
        c.gimbal_yaw_cmd_rad[2] = 1.0;
        assert_eq!(
            check_command(&c, 5, t(5), Some(4)),
            Err(Rejection::OutOfRange)
        );
        let mut c = good(5);
        c.cutoff = zulu_msgs::Flag::from_byte(3);
        assert_eq!(
            check_command(&c, 5, t(5), Some(4)),
            Err(Rejection::OutOfRange)
        );
        let mut c = good(5);
        c.phase = 99;
        assert_eq!(
            check_command(&c, 5, t(5), Some(4)),
            Err(Rejection::OutOfRange)
        );
    }
}
