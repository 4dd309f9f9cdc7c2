//! Ground commands into the FSW loop (`[ros2] ground_commands = true`): the process's ROS 2
//! side thread (`zulu_runtime::Ros2Side`) takes them off DDS into a bounded lock-free inbox (a
//! full inbox drops and counts). The loop never touches DDS for them: [`WithGroundCommands`]
//! drains the inbox at each frame boundary, just before the flight computer steps the frame,
//! so an accepted command shows in the very command that answers that frame. The flight
//! software validates and counts each one; each verdict is also said on stderr through a
//! bounded lock-free queue to a printer thread (the ground operator's confirmation), and
//! recorded with the command as received (`fsw_ground_commands.rec`, a `RecordSink` like the
//! loop's records: lossless in lockstep, dropped and counted in real time).

use std::path::Path;

use zulu_bus::{BusRejects, Topic};
use zulu_fsw::ground_command::{GroundAction, GroundRejection};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandCode, GroundCommandVerdict,
    GroundVerdictCode, SensorFrame,
};
use zulu_runtime::record::RecordSink;
use zulu_runtime::record_types::GroundCommandRecord;
use zulu_runtime::record_types::{record_path, stem};
use zulu_runtime::{EventLog, Inbox};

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

/// Ground-command rows queued for their recorder: the inbox's capacity, so a full inbox
/// drained over several frames never waits on (lockstep) or loses (real time) a record while
/// the recorder thread (1 ms naps) keeps up.
const GROUND_RECORD_CAPACITY: usize = GROUND_QUEUE_CAPACITY;

/// The wire value of `verdict` (`GroundCommandVerdict.code`).
pub fn verdict_code(verdict: &GroundVerdict) -> GroundVerdictCode {
    match verdict {
        Ok(_) => GroundVerdictCode::Accepted,
        Err(GroundRejection::NonFinite) => GroundVerdictCode::NonFinite,
        Err(GroundRejection::UnknownCode) => GroundVerdictCode::UnknownCode,
        Err(GroundRejection::OutOfRange) => GroundVerdictCode::OutOfRange,
        Err(GroundRejection::Duplicate) => GroundVerdictCode::Duplicate,
        Err(GroundRejection::OutOfOrder) => GroundVerdictCode::OutOfOrder,
        Err(GroundRejection::SeqJump) => GroundVerdictCode::SeqJump,
        Err(GroundRejection::Stale) => GroundVerdictCode::Stale,
    }
}

/// The record file of the ground commands in the run directory `out`.
fn ground_record_path(out: &Path) -> std::path::PathBuf {
    record_path(out, stem::GROUND_COMMANDS)
}

/// Where the loop finds its ground commands: never blocks, never calls DDS.
pub trait GroundInbox {
    fn next_command(&mut self) -> Option<GroundCommand>;
    /// Samples refused before they reached the inbox (malformed), by cause; lock-free.
    fn rejected(&self) -> BusRejects {
        BusRejects::default()
    }
}

impl GroundInbox for Inbox<GroundCommand> {
    fn next_command(&mut self) -> Option<GroundCommand> {
        self.pop()
    }
    fn rejected(&self) -> BusRejects {
        Inbox::rejected(self)
    }
}

/// A flight computer fed the queued ground commands at each frame boundary. Without an inbox
/// (ground commands off) it is the flight computer itself, unchanged.
pub struct WithGroundCommands<F, I = Inbox<GroundCommand>> {
    inner: F,
    inbox: Option<I>,
    taken: u64,
    log: Option<EventLog>,
    record: Option<RecordSink<GroundCommandRecord>>,
}

impl<F: FlightComputer, I: GroundInbox> WithGroundCommands<F, I> {
    /// With an inbox, also starts the printer of the verdicts (`fsw: ground command ...`) and
    /// the recorder of the commands into `out/fsw_ground_commands.rec` (`lossless`: lockstep,
    /// a full queue waits; otherwise it drops and counts). Without an inbox neither exists and
    /// no record file is made.
    pub fn new(inner: F, inbox: Option<I>, out: &Path, lossless: bool) -> std::io::Result<Self> {
        let (log, record) = match inbox {
            Some(_) => (
                Some(EventLog::spawn(VERDICT_LOG_CAPACITY)?),
                Some(RecordSink::spawn(
                    &ground_record_path(out),
                    GROUND_RECORD_CAPACITY,
                    lossless,
                )?),
            ),
            None => (None, None),
        };
        Ok(Self {
            inner,
            inbox,
            taken: 0,
            log,
            record,
        })
    }

    /// Prints the verdicts still queued, stops the printer, closes the record (its writer
    /// drains the queue first). A record that could not be written fails the run.
    pub fn finish(self) -> Result<(), crate::FswAppError> {
        if let Some(log) = self.log {
            log.finish();
        }
        let Some(record) = self.record else {
            return Ok(());
        };
        let dropped = record.dropped();
        if dropped > 0 {
            zulu_runtime::say(&format!(
                "fsw: {dropped} ground-command record(s) dropped (recorder queue full)"
            ));
        }
        record
            .finish()
            .map(|_| ())
            .map_err(crate::FswAppError::GroundRecord)
    }

    /// Ground-command rows the recorder could not take (real time only; lockstep waits).
    pub fn records_dropped(&self) -> u64 {
        self.record.as_ref().map_or(0, RecordSink::dropped)
    }

    /// Ground commands taken from the inbox and handed to the flight computer so far.
    pub fn taken(&self) -> u64 {
        self.taken
    }

    pub fn inner(&self) -> &F {
        &self.inner
    }

    /// Hands at most [`GROUND_COMMANDS_PER_FRAME`] queued commands to the flight computer,
    /// and queues each with its verdict for the record. Lock-free; allocation-free but for
    /// the verdict lines.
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
            let Some(verdict) = verdict else {
                continue;
            };
            // The FSW's time the command was checked against and applied at: the stamp of
            // its last accepted frame (the frame boundary before the next step).
            let applied = self.inner.telemetry().stamp;
            if let Some(record) = self.record.as_mut() {
                record.push(GroundCommandRecord {
                    command: cmd,
                    verdict: GroundCommandVerdict {
                        seq: self.taken,
                        stamp: applied,
                        command_seq: cmd.seq,
                        command_code: cmd.code,
                        code: verdict_code(&verdict) as u8,
                        _pad0: zulu_msgs::Padding::ZERO,
                    },
                });
            }
            if let Some(log) = self.log.as_mut() {
                // A rare event (ground commands, at most a few per frame): the line is built
                // here and printed by the log's thread.
                log.say(describe(&cmd, &verdict, applied.as_secs_f64()));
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
    fn ground_records_dropped(&self) -> u64 {
        self.records_dropped() + self.inner.ground_records_dropped()
    }
    fn inbound_rejected(&self) -> Option<(&'static str, BusRejects)> {
        self.inbox
            .as_ref()
            .map(|i| (Topic::GroundCommand.name(), i.rejected()))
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

    /// Records what reaches it, in order, and which frame came after; its time is the
    /// stamp of the last frame it stepped, as the flight software's.
    #[derive(Default)]
    struct Recorder {
        events: Vec<String>,
        now: zulu_msgs::Time,
    }

    impl FlightComputer for Recorder {
        fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
            self.events.push(format!("frame {}", frame.seq));
            self.now = frame.stamp;
            ActuatorCommand::default()
        }
        fn telemetry(&self) -> FswTelemetry {
            FswTelemetry {
                stamp: self.now,
                ..Default::default()
            }
        }
        fn peer_lost(&mut self) {}
        fn ground_command(&mut self, cmd: &GroundCommand) -> Option<GroundVerdict> {
            self.events.push(format!("ground {}", cmd.seq));
            Some(if cmd.seq.is_multiple_of(2) {
                Ok(GroundAction::EnterSafeMode)
            } else {
                Err(GroundRejection::Duplicate)
            })
        }
    }

    fn frame(seq: u64) -> SensorFrame {
        SensorFrame {
            seq,
            stamp: zulu_msgs::Time::from_secs_f64(seq as f64 * 0.01),
            ..Default::default()
        }
    }

    /// A fresh run directory for one test.
    fn out_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("zulu_ground_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn with_inbox(q: Queue, out: &Path) -> WithGroundCommands<Recorder, Queue> {
        WithGroundCommands::new(Recorder::default(), Some(q), out, true).unwrap()
    }

    fn recorded(out: &Path) -> Vec<GroundCommandRecord> {
        let file = zulu_runtime::record_file::RecordFile::read(&ground_record_path(out)).unwrap();
        let (rows, cut) = file.decode_rows::<GroundCommandRecord>().unwrap();
        assert!(!cut);
        rows
    }

    #[test]
    fn queued_commands_reach_the_flight_computer_before_the_next_frame_in_order() {
        let out = out_dir("order");
        let mut fc = with_inbox(queue([]), &out);
        fc.step(&frame(1));
        fc.inbox.as_mut().unwrap().0.extend(queue([10, 11]).0);
        fc.step_without_frame();
        fc.step(&frame(2));
        assert_eq!(
            fc.inner().events,
            ["frame 1", "ground 10", "ground 11", "frame 2"]
        );
        assert_eq!(fc.taken(), 2);
        fc.finish().unwrap();
        std::fs::remove_dir_all(&out).unwrap();
    }

    /// Each command taken is recorded as received, with the FSW time of the frame boundary
    /// it was applied at (the last frame's stamp) and its verdict's code; the verdicts count
    /// from 1.
    #[test]
    fn each_command_is_recorded_as_received_with_its_verdict_and_frame_time() {
        let out = out_dir("record");
        let mut fc = with_inbox(queue([]), &out);
        fc.step(&frame(7));
        let sent: Vec<GroundCommand> = [(10, 1, 0.0), (11, 3, f64::NAN), (12, 3, -0.05)]
            .into_iter()
            .map(|(seq, code, change)| GroundCommand {
                seq,
                stamp: zulu_msgs::Time { sec: 0, nanosec: 7 },
                code,
                heading_change_rad: change,
                ..Default::default()
            })
            .collect();
        fc.inbox
            .as_mut()
            .unwrap()
            .0
            .extend(sent[..2].iter().copied());
        fc.step(&frame(8));
        fc.inbox.as_mut().unwrap().0.push_back(sent[2]);
        fc.step(&frame(9));
        fc.finish().unwrap();
        let rows = recorded(&out);
        assert_eq!(rows.len(), 3);
        let applied = [frame(7).stamp, frame(7).stamp, frame(8).stamp];
        // Recorder: even seq accepted, odd seq a duplicate.
        let codes = [
            GroundVerdictCode::Accepted,
            GroundVerdictCode::Duplicate,
            GroundVerdictCode::Accepted,
        ];
        for (i, r) in rows.iter().enumerate() {
            // Bit for bit as received (NaN included).
            assert_eq!(r.command.seq, sent[i].seq);
            assert_eq!(r.command.stamp, sent[i].stamp);
            assert_eq!(r.command.code, sent[i].code);
            assert_eq!(
                r.command.heading_change_rad.to_bits(),
                sent[i].heading_change_rad.to_bits()
            );
            assert_eq!(r.verdict.seq, i as u64 + 1);
            assert_eq!(r.verdict.stamp, applied[i], "row {i}");
            assert_eq!(r.verdict.command_seq, sent[i].seq);
            assert_eq!(r.verdict.command_code, sent[i].code);
            assert_eq!(r.verdict.code, codes[i] as u8, "row {i}");
        }
        std::fs::remove_dir_all(&out).unwrap();
    }

    /// One wire value per rejection cause, named as the cause (`OutOfOrder` is
    /// `OUT_OF_ORDER`), and accepted is 0.
    #[test]
    fn every_rejection_cause_has_its_own_verdict_code() {
        use GroundRejection::*;
        let causes = [
            NonFinite,
            UnknownCode,
            OutOfRange,
            Duplicate,
            OutOfOrder,
            Stale,
            SeqJump,
        ];
        let mut seen = vec![verdict_code(&Ok(GroundAction::EnterSafeMode)) as u8];
        assert_eq!(seen[0], 0);
        for why in causes {
            let code = verdict_code(&Err(why));
            let snake: String = format!("{why:?}")
                .chars()
                .enumerate()
                .flat_map(|(i, c)| {
                    let sep = (i > 0 && c.is_uppercase()).then_some('_');
                    sep.into_iter().chain(c.to_uppercase())
                })
                .collect();
            assert_eq!(code.name(), snake);
            assert!(!seen.contains(&(code as u8)), "{why:?}: code reused");
            seen.push(code as u8);
        }
        assert_eq!(seen.len(), GroundVerdictCode::ALL.len());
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
        let out = out_dir("flood");
        let mut fc = with_inbox(queue(0..n), &out);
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
        fc.finish().unwrap();
        // Every one recorded, in order, none lost in lockstep.
        let seqs: Vec<u64> = recorded(&out).iter().map(|r| r.command.seq).collect();
        assert_eq!(seqs, (0..n).collect::<Vec<_>>());
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn without_an_inbox_nothing_but_frames_reaches_the_flight_computer() {
        let out = out_dir("none");
        let mut fc =
            WithGroundCommands::<_, Queue>::new(Recorder::default(), None, &out, true).unwrap();
        fc.step(&frame(1));
        fc.step(&frame(2));
        assert_eq!(fc.inner().events, ["frame 1", "frame 2"]);
        assert_eq!(fc.taken(), 0);
        fc.finish().unwrap();
        // Ground commands off: no record file at all (the launcher then writes no CSV and
        // flight.mcap no ground-command channel).
        assert!(!ground_record_path(&out).exists());
        std::fs::remove_dir_all(&out).unwrap();
    }
}
