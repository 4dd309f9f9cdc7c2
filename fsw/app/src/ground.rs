//! Ground commands into the FSW loop (`[ros2] ground_commands = true`): the process's ROS 2
//! side thread (`zulu::proc::Ros2Side`) takes them off DDS into a bounded lock-free inbox (a
//! full inbox drops and counts). The loop never touches DDS for them: [`WithGroundCommands`]
//! drains the inbox at each frame boundary, just before the flight computer steps the frame,
//! so an accepted command shows in the very command that answers that frame. The flight
//! software validates and counts each one; each verdict is also said on stderr through a
//! bounded lock-free queue to a printer thread (the ground operator's confirmation).

use zulu::proc::{EventLog, Inbox};
use zulu_fsw::ground_command::{GroundAction, GroundRejection};
use zulu_msgs::{ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandCode, SensorFrame};

use crate::FlightComputer;

/// Ground commands the inbox holds; a ground station sending faster than the FSW's frames
/// drain them loses the excess (counted by the ROS 2 side, printed at the end).
pub const GROUND_QUEUE_CAPACITY: usize = 64;

/// Most ground commands applied at one frame boundary, so a flood cannot stretch a cycle;
/// the rest wait for the next frame.
pub const GROUND_COMMANDS_PER_FRAME: usize = 8;

/// What the flight software made of one ground command.
pub type GroundVerdict = Result<GroundAction, GroundRejection>;

/// Verdict lines queued for the printer; a full queue drops the line (counted by the log).
const VERDICT_LOG_CAPACITY: usize = 256;

/// Where the loop finds its ground commands: never blocks, never calls DDS.
pub trait GroundInbox {
    fn next_command(&mut self) -> Option<GroundCommand>;
}

impl GroundInbox for Inbox<GroundCommand> {
    fn next_command(&mut self) -> Option<GroundCommand> {
        self.pop()
    }
}

/// A flight computer fed the queued ground commands at each frame boundary. Without an inbox
/// (ground commands off) it is the flight computer itself, unchanged.
pub struct WithGroundCommands<F, I = Inbox<GroundCommand>> {
    inner: F,
    inbox: Option<I>,
    taken: u64,
    log: Option<EventLog>,
}

impl<F: FlightComputer, I: GroundInbox> WithGroundCommands<F, I> {
    /// With an inbox, also starts the printer of the verdicts (`fsw: ground command ...`).
    pub fn new(inner: F, inbox: Option<I>) -> std::io::Result<Self> {
        let log = match inbox {
            Some(_) => Some(EventLog::spawn(VERDICT_LOG_CAPACITY)?),
            None => None,
        };
        Ok(Self {
            inner,
            inbox,
            taken: 0,
            log,
        })
    }

    /// Prints the verdicts still queued and stops the printer.
    pub fn finish(self) {
        if let Some(log) = self.log {
            log.finish();
        }
    }

    /// Ground commands taken from the inbox and handed to the flight computer so far.
    pub fn taken(&self) -> u64 {
        self.taken
    }

    pub fn inner(&self) -> &F {
        &self.inner
    }

    /// Hands at most [`GROUND_COMMANDS_PER_FRAME`] queued commands to the flight computer.
    /// Lock-free; allocation-free but for the verdict lines.
    fn drain(&mut self) {
        let Some(inbox) = self.inbox.as_mut() else {
            return;
        };
        for _ in 0..GROUND_COMMANDS_PER_FRAME {
            let Some(cmd) = inbox.next_command() else {
                break;
            };
            let verdict = self.inner.ground_command(&cmd);
            self.taken += 1;
            if let (Some(log), Some(verdict)) = (self.log.as_mut(), verdict) {
                // A rare event (ground commands, at most a few per frame): the line is built
                // here and printed by the log's thread.
                let t_s = self.inner.telemetry().stamp.as_secs_f64();
                log.say(describe(&cmd, &verdict, t_s));
            }
        }
    }
}

impl<F: FlightComputer, I: GroundInbox> FlightComputer for WithGroundCommands<F, I> {
    fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        self.drain();
        self.inner.step(frame)
    }
    fn telemetry(&self) -> FswTelemetry {
        self.inner.telemetry()
    }
    fn peer_lost(&mut self) {
        self.inner.peer_lost()
    }
    fn step_without_frame(&mut self) {
        self.inner.step_without_frame()
    }
    fn ground_command(&mut self, cmd: &GroundCommand) -> Option<GroundVerdict> {
        self.inner.ground_command(cmd)
    }
}

/// `fsw: ground command seq 10 SAFE_MODE_ENTER at t = 20.01 s: accepted` (or `rejected
/// (Stale)`); `t` is the FSW's time, the frame boundary it was applied at.
fn describe(cmd: &GroundCommand, verdict: &GroundVerdict, t_s: f64) -> String {
    let code = GroundCommandCode::from_u8(cmd.code).map_or("unknown code", |c| c.name());
    let outcome = match verdict {
        Ok(_) => "accepted".to_string(),
        Err(why) => format!("rejected ({why:?})"),
    };
    format!(
        "fsw: ground command seq {} {code} ({}) at t = {t_s:.2} s: {outcome}",
        cmd.seq, cmd.code
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;

    /// An inbox the test fills.
    #[derive(Default)]
    struct Queue(VecDeque<GroundCommand>);

    impl GroundInbox for Queue {
        fn next_command(&mut self) -> Option<GroundCommand> {
            self.0.pop_front()
        }
    }

    fn queue(seqs: impl IntoIterator<Item = u64>) -> Queue {
        Queue(
            seqs.into_iter()
                .map(|seq| GroundCommand {
                    seq,
                    ..Default::default()
                })
                .collect(),
        )
    }

    /// Records what reaches it, in order, and which frame came after.
    #[derive(Default)]
    struct Recorder {
        events: Vec<String>,
    }

    impl FlightComputer for Recorder {
        fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
            self.events.push(format!("frame {}", frame.seq));
            ActuatorCommand::default()
        }
        fn telemetry(&self) -> FswTelemetry {
            FswTelemetry::default()
        }
        fn peer_lost(&mut self) {}
        fn ground_command(&mut self, cmd: &GroundCommand) -> Option<GroundVerdict> {
            self.events.push(format!("ground {}", cmd.seq));
            Some(if cmd.seq % 2 == 0 {
                Ok(GroundAction::EnterSafeMode)
            } else {
                Err(GroundRejection::Duplicate)
            })
        }
    }

    fn frame(seq: u64) -> SensorFrame {
        SensorFrame {
            seq,
            ..Default::default()
        }
    }

    #[test]
    fn queued_commands_reach_the_flight_computer_before_the_next_frame_in_order() {
        let mut fc = WithGroundCommands::new(Recorder::default(), Some(queue([]))).unwrap();
        fc.step(&frame(1));
        fc.inbox.as_mut().unwrap().0.extend(queue([10, 11]).0);
        fc.step_without_frame();
        fc.step(&frame(2));
        assert_eq!(
            fc.inner().events,
            ["frame 1", "ground 10", "ground 11", "frame 2"]
        );
        assert_eq!(fc.taken(), 2);
        fc.finish();
    }

    #[test]
    fn each_verdict_is_described_with_the_fsw_time() {
        let cmd = GroundCommand {
            seq: 10,
            code: 1,
            ..Default::default()
        };
        assert_eq!(
            describe(&cmd, &Ok(GroundAction::EnterSafeMode), 20.014),
            "fsw: ground command seq 10 SAFE_MODE_ENTER (1) at t = 20.01 s: accepted"
        );
        let odd = GroundCommand { code: 42, ..cmd };
        assert_eq!(
            describe(&odd, &Err(GroundRejection::UnknownCode), 3.0),
            "fsw: ground command seq 10 unknown code (42) at t = 3.00 s: rejected (UnknownCode)"
        );
    }

    #[test]
    fn a_flood_is_spread_over_frames_in_order() {
        let n = GROUND_QUEUE_CAPACITY as u64;
        let mut fc = WithGroundCommands::new(Recorder::default(), Some(queue(0..n))).unwrap();
        fc.step(&frame(1));
        assert_eq!(fc.taken(), GROUND_COMMANDS_PER_FRAME as u64);
        let frames_needed = GROUND_QUEUE_CAPACITY.div_ceil(GROUND_COMMANDS_PER_FRAME) as u64;
        for k in 2..=frames_needed {
            fc.step(&frame(k));
        }
        assert_eq!(fc.taken(), n);
        let events = &fc.inner().events;
        let grounds: Vec<&String> = events.iter().filter(|e| e.starts_with("ground")).collect();
        let expected: Vec<String> = (0..n).map(|s| format!("ground {s}")).collect();
        assert_eq!(grounds, expected.iter().collect::<Vec<_>>());
        // Eight commands, then the frame they precede.
        assert_eq!(events[GROUND_COMMANDS_PER_FRAME], "frame 1");
    }

    #[test]
    fn without_an_inbox_nothing_but_frames_reaches_the_flight_computer() {
        let mut fc = WithGroundCommands::<_, Queue>::new(Recorder::default(), None).unwrap();
        fc.step(&frame(1));
        fc.step(&frame(2));
        assert_eq!(fc.inner().events, ["frame 1", "frame 2"]);
        assert_eq!(fc.taken(), 0);
    }
}
