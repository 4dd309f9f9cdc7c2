//! Lockstep: what the FSW does with a frame the plant's watchdog offered again.
//!
//! The plant waits `run.lockstep_frame_timeout_ms` per try for the answer to frame `k`;
//! after `run.peer_timeout_frames` silent tries it offers `k` again on each further try, so
//! that a restarted FSW, which never saw it, picks up. An FSW that was only descheduled that
//! long answers `k` late and then finds the copies queued behind it (the plant sends `k + 1`
//! only after it took `k`'s answer, so the copies come before it). Stepping each copy would
//! count a duplicate, a bad cycle, and five of them put a healthy FSW in safe mode.
//!
//! So a copy equal to the frame last stepped is answered again with the command sent for it
//! (the plant passes over an answer equal to the one it took, and takes it if the first
//! never arrived), up to [`ANSWERS_AGAIN_MAX`] times per frame. Beyond that every copy is
//! stepped as before: a plant that keeps offering the same frame did not take the answer
//! (it refused it: a non-finite or out-of-range command), and the FSW's duplicates, bad
//! cycles and safe command are what end that loop, loudly.

use zulu_msgs::{ActuatorCommand, SensorFrame};

/// Copies of one frame answered again: twice as many as a stall can queue (the iceoryx2
/// subscriber buffer, 16; a ROS 2 reader keeps 10), so that a copy the plant sends while the
/// FSW's late answer is on its way still finds room.
pub const ANSWERS_AGAIN_MAX: u32 = 2 * zulu_bus::iox2::SUBSCRIBER_BUFFER as u32;

/// The last frame stepped, its answer, and how often it was answered again.
#[derive(Debug, Default)]
pub struct Reoffers {
    last: Option<(SensorFrame, ActuatorCommand)>,
    answered_again: u32,
}

impl Reoffers {
    /// Frame `frame` was stepped and answered with `cmd`. A copy stepped past the limit keeps
    /// the count: the copies after it are stepped too (the bound is per frame, so a refused
    /// answer costs [`ANSWERS_AGAIN_MAX`] copies once, then the FSW's duplicate handling).
    pub fn stepped(&mut self, frame: SensorFrame, cmd: ActuatorCommand) {
        if self.last.as_ref().map(|(f, _)| f) != Some(&frame) {
            self.answered_again = 0;
        }
        self.last = Some((frame, cmd));
    }

    /// The command to send again if `frame` is a copy of the frame last stepped (equal in
    /// every field: a frame holding a NaN never is, and is stepped and rejected), at most
    /// [`ANSWERS_AGAIN_MAX`] times; `None`: step it.
    pub fn answer_again(&mut self, frame: &SensorFrame) -> Option<ActuatorCommand> {
        let (last, cmd) = self.last.as_ref()?;
        if last != frame || self.answered_again >= ANSWERS_AGAIN_MAX {
            return None;
        }
        self.answered_again += 1;
        Some(*cmd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::Time;

    fn frame(seq: u64) -> SensorFrame {
        SensorFrame {
            seq,
            stamp: Time::from_secs_f64(seq as f64 * 0.01),
            nav_alt_ft: 43_000.0,
            stage: 1,
            ..Default::default()
        }
    }

    /// The answer to `frame(seq)` (only its identity matters here).
    fn answer(seq: u64) -> ActuatorCommand {
        let f = frame(seq);
        ActuatorCommand {
            seq: f.seq,
            stamp: f.stamp,
            ..Default::default()
        }
    }

    #[test]
    fn nothing_is_a_copy_before_the_first_frame() {
        assert_eq!(Reoffers::default().answer_again(&frame(0)), None);
    }

    #[test]
    fn a_copy_is_answered_again_up_to_the_limit_then_stepped() {
        let mut r = Reoffers::default();
        r.stepped(frame(7), answer(7));
        for _ in 0..ANSWERS_AGAIN_MAX {
            assert_eq!(r.answer_again(&frame(7)), Some(answer(7)));
        }
        assert_eq!(r.answer_again(&frame(7)), None, "past the limit: stepped");
        // Stepping the copy keeps the count: the copies after it are stepped too.
        r.stepped(frame(7), answer(7));
        assert_eq!(r.answer_again(&frame(7)), None);
        // The next frame stepped starts a new count.
        r.stepped(frame(8), answer(8));
        assert_eq!(r.answer_again(&frame(8)), Some(answer(8)));
    }

    #[test]
    fn same_seq_other_values_or_nan_is_not_a_copy() {
        let mut r = Reoffers::default();
        let mut f = frame(7);
        r.stepped(f, answer(7));
        let mut other = f;
        other.nav_alt_ft += 1.0;
        assert_eq!(r.answer_again(&other), None);
        assert_eq!(r.answer_again(&frame(6)), None);
        f.gyro_rate_rad_s[0] = f64::NAN;
        r.stepped(f, answer(7));
        assert_eq!(r.answer_again(&f), None, "NaN != NaN: stepped, rejected");
    }
}
