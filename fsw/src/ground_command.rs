//! Validation of one ground command (`zulu_msgs::GroundCommand`) against the FSW's state:
//! what it asks for, or why it is refused. Pure and allocation-free; the FSW applies an
//! accepted command at a frame boundary ([`crate::FlightSoftware::apply_ground_command`]).

use zulu_msgs::{GroundCommand, GroundCommandCode, Time, WireCheck};

/// Largest heading change a ground command may ask for (deg): the range the launch config
/// allows for the planned maneuver (`[fsw] heading_change_deg`).
pub const HEADING_CHANGE_MAX_DEG: f64 = 10.0;

/// Largest step ahead of the last accepted ground `seq` a command may take (the first
/// command counts from 0: its `seq` is at most this). The ground station is a foreign node by
/// design, unauthenticated without DDS Security, so its `seq` is bounded: a command numbered
/// 2^64-1, or any far jump, would otherwise be accepted and leave the real station no `seq`
/// above it (every later command of it refused as out of order: locked out). Within the
/// window the station can always continue at the FSW's `ground_last_seq` (telemetry) + 1.
/// 256: a station numbers its commands 1, 2, ...; gaps come only from commands lost or
/// refused in between, and the FSW's inbox holds 64 (`GROUND_QUEUE_CAPACITY`).
pub const GROUND_SEQ_WINDOW: u64 = 256;

/// What an accepted ground command does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundAction {
    /// Safe mode, held until [`GroundAction::ReleaseSafeMode`].
    EnterSafeMode,
    /// Lift the ground hold of safe mode (the FSW's own recovery rule then decides).
    ReleaseSafeMode,
    /// Retarget the lateral maneuver to the reference direction plus this change (rad).
    HeadingChange { change_rad: f64 },
}

/// Why a ground command was refused (one counter each in `FswTelemetry::ground_rejected_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroundRejection {
    /// A NaN or infinite value.
    NonFinite,
    /// A code that is none of [`GroundCommandCode`].
    UnknownCode,
    /// A heading change beyond [`HEADING_CHANGE_MAX_DEG`], or a malformed stamp.
    OutOfRange,
    /// `seq` equal to the last accepted one (a retransmission).
    Duplicate,
    /// `seq` below the last accepted one.
    OutOfOrder,
    /// `seq` more than [`GROUND_SEQ_WINDOW`] ahead of the last accepted one (of 0, for the
    /// first command).
    SeqJump,
    /// The stamp is more than the allowed age away from the FSW's time (either way), or the
    /// FSW has no time yet (no sensor frame accepted).
    Stale,
}

/// The FSW state a ground command is checked against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundContext {
    /// `seq` of the last accepted ground command.
    pub last_seq: Option<u64>,
    /// The FSW's time: the stamp of its last accepted sensor frame.
    pub now: Option<Time>,
    /// Largest allowed |FSW time - command stamp| (s).
    pub max_age_s: f64,
}

/// Checks `cmd`: values first (non-finite, code, range), then its sequence number (repeated,
/// backwards, or beyond [`GROUND_SEQ_WINDOW`] ahead), then its age, so a retransmitted command
/// is a duplicate however old it is. A command whose bytes are not a message (a non-zero
/// padding byte: [`zulu_msgs::WireCheck`]) is out of range here; the bus refuses it before
/// (counted by cause in `bus_rejected`), this is the library's own guard for any other caller.
///
/// ```
/// use zulu_fsw::ground_command::{check_ground_command, GroundAction, GroundContext};
/// use zulu_msgs::{GroundCommand, GroundCommandCode, Time};
/// let ctx = GroundContext { last_seq: None, now: Some(Time::from_secs_f64(20.0)), max_age_s: 5.0 };
/// let cmd = GroundCommand { seq: 1, stamp: Time::from_secs_f64(19.5),
///     code: GroundCommandCode::SafeModeEnter as u8, heading_change_rad: 0.0, ..Default::default() };
/// assert_eq!(check_ground_command(&cmd, &ctx), Ok(GroundAction::EnterSafeMode));
/// ```
pub fn check_ground_command(
    cmd: &GroundCommand,
    ctx: &GroundContext,
) -> Result<GroundAction, GroundRejection> {
    if !cmd.heading_change_rad.is_finite() {
        return Err(GroundRejection::NonFinite);
    }
    let code = GroundCommandCode::from_u8(cmd.code).ok_or(GroundRejection::UnknownCode)?;
    let stamp_ok = cmd.stamp.sec >= 0 && cmd.stamp.nanosec < 1_000_000_000;
    let change_ok = cmd.heading_change_rad.abs() <= HEADING_CHANGE_MAX_DEG.to_radians() + 1e-12;
    if !stamp_ok
        || (code == GroundCommandCode::HeadingChange && !change_ok)
        || cmd.wire_check().is_err()
    {
        return Err(GroundRejection::OutOfRange);
    }
    match ctx.last_seq {
        Some(last) if cmd.seq == last => return Err(GroundRejection::Duplicate),
        Some(last) if cmd.seq < last => return Err(GroundRejection::OutOfOrder),
        // Above the last accepted one (or any, for the first): no overflow either way.
        last => {
            if cmd.seq - last.unwrap_or(0) > GROUND_SEQ_WINDOW {
                return Err(GroundRejection::SeqJump);
            }
        }
    }
    let Some(now) = ctx.now else {
        return Err(GroundRejection::Stale);
    };
    let age_s = (now.as_nanos() - cmd.stamp.as_nanos()) as f64 * 1e-9;
    // Written so that a NaN age (it cannot be one) would also be refused.
    if !(age_s.abs() <= ctx.max_age_s) {
        return Err(GroundRejection::Stale);
    }
    Ok(match code {
        GroundCommandCode::SafeModeEnter => GroundAction::EnterSafeMode,
        GroundCommandCode::SafeModeExit => GroundAction::ReleaseSafeMode,
        GroundCommandCode::HeadingChange => GroundAction::HeadingChange {
            change_rad: cmd.heading_change_rad,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(last_seq: Option<u64>, now_s: f64) -> GroundContext {
        GroundContext {
            last_seq,
            now: Some(Time::from_secs_f64(now_s)),
            max_age_s: 5.0,
        }
    }

    fn cmd(seq: u64, t_s: f64, code: GroundCommandCode) -> GroundCommand {
        GroundCommand {
            seq,
            stamp: Time::from_secs_f64(t_s),
            code: code as u8,
            heading_change_rad: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn each_code_gives_its_action() {
        let c = ctx(Some(3), 20.0);
        assert_eq!(
            check_ground_command(&cmd(4, 20.0, GroundCommandCode::SafeModeEnter), &c),
            Ok(GroundAction::EnterSafeMode)
        );
        assert_eq!(
            check_ground_command(&cmd(9, 20.0, GroundCommandCode::SafeModeExit), &c),
            Ok(GroundAction::ReleaseSafeMode)
        );
        let mut h = cmd(5, 20.0, GroundCommandCode::HeadingChange);
        h.heading_change_rad = -3f64.to_radians();
        assert_eq!(
            check_ground_command(&h, &c),
            Ok(GroundAction::HeadingChange {
                change_rad: -3f64.to_radians()
            })
        );
        // The first command may take any seq from 0 to the window.
        for seq in [0, 1, GROUND_SEQ_WINDOW] {
            assert!(check_ground_command(
                &cmd(seq, 20.0, GroundCommandCode::SafeModeExit),
                &ctx(None, 20.0)
            )
            .is_ok());
        }
    }

    #[test]
    fn each_rejection() {
        let c = ctx(Some(10), 20.0);
        let ok = cmd(11, 19.0, GroundCommandCode::SafeModeEnter);
        assert!(check_ground_command(&ok, &c).is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let m = GroundCommand {
                heading_change_rad: bad,
                ..ok
            };
            assert_eq!(
                check_ground_command(&m, &c),
                Err(GroundRejection::NonFinite)
            );
        }
        for code in [0u8, 4, 99, 255] {
            let m = GroundCommand { code, ..ok };
            assert_eq!(
                check_ground_command(&m, &c),
                Err(GroundRejection::UnknownCode)
            );
        }
        let mut h = cmd(11, 19.0, GroundCommandCode::HeadingChange);
        h.heading_change_rad = 10.5f64.to_radians();
        assert_eq!(
            check_ground_command(&h, &c),
            Err(GroundRejection::OutOfRange)
        );
        h.heading_change_rad = -10f64.to_radians();
        assert!(
            check_ground_command(&h, &c).is_ok(),
            "the limit itself is allowed"
        );
        // A heading value is only range-checked for the heading command.
        let m = GroundCommand {
            heading_change_rad: 1.0,
            ..ok
        };
        assert!(check_ground_command(&m, &c).is_ok());
        let mut m = ok;
        m.stamp.nanosec = 1_000_000_000;
        assert_eq!(
            check_ground_command(&m, &c),
            Err(GroundRejection::OutOfRange)
        );
        m.stamp = Time {
            sec: -1,
            nanosec: 0,
        };
        assert_eq!(
            check_ground_command(&m, &c),
            Err(GroundRejection::OutOfRange)
        );
        assert_eq!(
            check_ground_command(&GroundCommand { seq: 10, ..ok }, &c),
            Err(GroundRejection::Duplicate)
        );
        assert_eq!(
            check_ground_command(&GroundCommand { seq: 2, ..ok }, &c),
            Err(GroundRejection::OutOfOrder)
        );
        // Stale: older than the allowed age, or as far ahead; the limit itself passes.
        assert_eq!(
            check_ground_command(&cmd(11, 14.99, GroundCommandCode::SafeModeEnter), &c),
            Err(GroundRejection::Stale)
        );
        assert_eq!(
            check_ground_command(&cmd(11, 25.01, GroundCommandCode::SafeModeEnter), &c),
            Err(GroundRejection::Stale)
        );
        assert!(check_ground_command(&cmd(11, 15.0, GroundCommandCode::SafeModeEnter), &c).is_ok());
        // No FSW time yet: nothing to check the stamp against.
        let none = GroundContext { now: None, ..c };
        assert_eq!(
            check_ground_command(&ok, &none),
            Err(GroundRejection::Stale)
        );
    }

    /// The sequence window, at its edges and far beyond: a command that jumps is refused and
    /// changes nothing, so the next in-window command (the real station's) is still taken.
    #[test]
    fn seq_beyond_the_window_ahead_is_refused_and_the_station_keeps_going() {
        let w = GROUND_SEQ_WINDOW;
        for (last, seq, ok) in [
            (None, w, true),
            (None, w + 1, false),
            (None, u64::MAX, false),
            (Some(0), w, true),
            (Some(10), 10 + w, true),
            (Some(10), 11 + w, false),
            (Some(10), u64::MAX, false),
            (Some(10), 10 + (1 << 40), false),
            (Some(u64::MAX - 1), u64::MAX, true),
            (Some(u64::MAX - w - 2), u64::MAX, false),
        ] {
            let got = check_ground_command(
                &cmd(seq, 20.0, GroundCommandCode::SafeModeEnter),
                &ctx(last, 20.0),
            );
            if ok {
                assert!(got.is_ok(), "last {last:?} seq {seq}: {got:?}");
            } else {
                assert_eq!(
                    got,
                    Err(GroundRejection::SeqJump),
                    "last {last:?} seq {seq}"
                );
            }
        }
    }

    #[test]
    fn values_are_checked_before_the_sequence_and_the_sequence_before_the_age() {
        let c = ctx(Some(10), 100.0);
        // An unknown code with a repeated seq is an unknown code.
        let m = GroundCommand {
            seq: 10,
            code: 42,
            ..cmd(10, 100.0, GroundCommandCode::SafeModeEnter)
        };
        assert_eq!(
            check_ground_command(&m, &c),
            Err(GroundRejection::UnknownCode)
        );
        // An old retransmission is a duplicate, not stale.
        assert_eq!(
            check_ground_command(&cmd(10, 1.0, GroundCommandCode::SafeModeEnter), &c),
            Err(GroundRejection::Duplicate)
        );
        // A far jump is a jump however stale it is too.
        assert_eq!(
            check_ground_command(&cmd(u64::MAX, 1.0, GroundCommandCode::SafeModeEnter), &c),
            Err(GroundRejection::SeqJump)
        );
    }
}
