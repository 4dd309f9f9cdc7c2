//! One plant frame (F Prime's rate-group cycle, copper-rs's task step): publish sensor frame
//! k and its truth, take the FSW's answer the wait strategy found (or hold the last command),
//! record, send the heartbeat, integrate. The cycle owns the loop's state and reads time only
//! from the clock it is handed, so a [`zulu_runtime::ManualClock`] drives it deterministically.

use std::path::Path;

use zulu_bus::{BusError, BusNode, PeerPin, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FlightPhase, Health, NodeState, PlantTruth, SensorFrame};
use zulu_runtime::config::Mode;
use zulu_runtime::record::RecordSink;
use zulu_runtime::record_types::{record_path, stem, PlantTiming};
use zulu_runtime::stats::{ForeignFromFsw, PlantStats};
use zulu_runtime::{
    next_message, stop_requested, Clock, EventLog, HealthReporter, InboundRejects, LoopConfig,
    MonitorTap, PeerEvent, PeerStats, PeerWatch,
};

use crate::command_check::{check_command, Rejection};
use crate::{PlantAppError, PlantModel};

/// The plant's bus endpoints.
pub(crate) struct PlantEndpoints<N: BusNode> {
    pub(crate) sensors: N::Pub<SensorFrame>,
    /// `None` on a ROS 2 bus: the ROS 2 side publishes truth there, at its rate.
    pub(crate) truth: Option<N::Pub<PlantTruth>>,
    pub(crate) health: N::Pub<Health>,
    pub(crate) commands: N::Sub<ActuatorCommand>,
    pub(crate) fsw_health: N::Sub<Health>,
    /// What the bus refuses on each subscription: counted by cause, said once, never fatal.
    pub(crate) command_rejects: InboundRejects,
    pub(crate) health_rejects: InboundRejects,
    /// The last pin of (actuator commands, FSW health), from the start-up handshake.
    pins: (PeerPin, PeerPin),
}

impl<N: BusNode> PlantEndpoints<N> {
    pub(crate) fn open(node: &mut N, lc: &LoopConfig) -> Result<Self, BusError> {
        Ok(Self {
            commands: node.subscriber(Topic::ActuatorCommand)?,
            fsw_health: node.subscriber(Topic::FswHealth)?,
            sensors: node.publisher(Topic::SensorFrame)?,
            truth: lc
                .bus_monitoring
                .then(|| node.publisher(Topic::PlantTruth))
                .transpose()?,
            health: node.publisher(Topic::PlantHealth)?,
            command_rejects: InboundRejects::new("plant", Topic::ActuatorCommand),
            health_rejects: InboundRejects::new("plant", Topic::FswHealth),
            pins: (
                PeerPin::Unpinned { candidates: 0 },
                PeerPin::Unpinned { candidates: 0 },
            ),
        })
    }

    /// The start-up handshake, one try: the FSW takes the frames, and its two publishers are
    /// pinned (the pin rule applied now).
    pub(crate) fn connect(&mut self) -> bool {
        self.pins = (self.commands.pin_peer(), self.fsw_health.pin_peer());
        self.sensors.subscriber_count() > 0 && self.pins.0.is_ready() && self.pins.1.is_ready()
    }

    /// Why the handshake pinned no peer (empty unless a topic had several candidates).
    pub(crate) fn unpinned_why(&self) -> String {
        zulu_bus::unpinned_why(&[
            (Topic::ActuatorCommand, self.pins.0),
            (Topic::FswHealth, self.pins.1),
        ])
    }

    /// Samples dropped so far because a publisher other than the FSW's pinned one sent them.
    pub(crate) fn foreign(&self) -> ForeignFromFsw {
        ForeignFromFsw {
            actuator_command: self.commands.foreign(),
            fsw_health: self.fsw_health.foreign(),
        }
    }

    /// The re-pin rule on both subscriptions, for a restarted FSW (once the dead one's
    /// publishers are gone); says each new pin and returns how many there were.
    pub(crate) fn repin(&mut self, log: &mut EventLog) -> u64 {
        let pins = [
            (Topic::ActuatorCommand, self.commands.pin_peer()),
            (Topic::FswHealth, self.fsw_health.pin_peer()),
        ];
        let mut new = 0;
        for (topic, pin) in pins {
            if pin == (PeerPin::Pinned { new: true }) {
                new += 1;
                log.say(format!(
                    "plant: {}: the FSW's publisher pinned before is gone; its one successor is pinned (a restarted FSW)",
                    topic.name()
                ));
            }
        }
        new
    }
}

/// The plant's record files.
pub(crate) struct PlantRecorders {
    pub(crate) truth: RecordSink<PlantTruth>,
    /// Every other message the plant sends, for flight.mcap (one record file per topic).
    pub(crate) sensors: RecordSink<SensorFrame>,
    pub(crate) health: RecordSink<Health>,
    /// Real time only: lockstep keeps no timing record.
    pub(crate) timing: Option<RecordSink<PlantTiming>>,
}

impl PlantRecorders {
    /// Lossless in lockstep (a full queue waits), dropping and counting in real time.
    pub(crate) fn spawn(out: &Path, mode: Mode) -> Result<Self, PlantAppError> {
        let lossless = mode == Mode::Lockstep;
        let open = |what: &'static str| {
            move |source| PlantAppError::RecordOpen {
                what,
                dir: out.to_path_buf(),
                source,
            }
        };
        Ok(Self {
            truth: RecordSink::spawn(&record_path(out, stem::PLANT_TRUTH), 4096, lossless)
                .map_err(open("truth"))?,
            sensors: RecordSink::spawn(&record_path(out, stem::PLANT_SENSORS), 4096, lossless)
                .map_err(open("sensors"))?,
            health: RecordSink::spawn(&record_path(out, stem::PLANT_HEALTH), 256, lossless)
                .map_err(open("health"))?,
            timing: match mode {
                Mode::Realtime => Some(
                    RecordSink::spawn(&record_path(out, stem::PLANT_TIMING), 4096, false)
                        .map_err(open("timing"))?,
                ),
                Mode::Lockstep => None,
            },
        })
    }
}

/// Frame k as it went out.
#[derive(Debug, Clone, Copy)]
pub struct Sent {
    pub frame: SensorFrame,
    /// The truth's altitude at frame k (ft): below 0 the frame is never integrated.
    pub alt_ft: f64,
    /// Frame k's release (ns on the loop's clock; real time: `epoch + k dt`).
    pub release_ns: u64,
    /// When its publish returned.
    pub published_ns: u64,
}

/// The plant loop's state between frames, and the frame itself.
pub struct PlantCycle<'a, N: BusNode, M: PlantModel> {
    pub(crate) lc: &'a LoopConfig,
    pub(crate) model: &'a mut M,
    pub(crate) ep: PlantEndpoints<N>,
    pub(crate) records: PlantRecorders,
    pub(crate) tap: Option<&'a mut MonitorTap>,
    pub(crate) log: EventLog,
    pub(crate) stats: PlantStats,
    pub(crate) health: HealthReporter,
    pub(crate) watch: PeerWatch,
    pub(crate) last_cmd: ActuatorCommand,
    /// The last command the model integrated (the held one when a step refuses).
    pub(crate) last_stepped: ActuatorCommand,
    pub(crate) last_accepted: Option<u64>,
    pub(crate) last_taken: Option<ActuatorCommand>,
    pub(crate) next_progress_s: f64,
    /// The frame number.
    pub(crate) k: u64,
}

impl<'a, N: BusNode, M: PlantModel> PlantCycle<'a, N, M> {
    /// Publishes sensor frame k and its truth, records and taps them; drains the FSW's
    /// heartbeats (they carry nothing the plant acts on in flight) while the FSW computes its
    /// answer, not between the answer and the next frame; says the progress line when due.
    pub fn publish_frame(
        &mut self,
        release_ns: u64,
        clock: &impl Clock,
    ) -> Result<Sent, PlantAppError> {
        let (frame, truth) = self.model.sensors_and_truth();
        self.ep.sensors.publish(&frame)?;
        let published_ns = clock.now_ns();
        if let Some(p) = self.ep.truth.as_mut() {
            p.publish(&truth)?;
        }
        self.records.sensors.push(frame);
        self.records.truth.push(truth);
        if let Some(t) = self.tap.as_mut() {
            t.sensor_frame(&frame);
            t.truth(&truth);
        }
        while next_message(
            &mut self.ep.fsw_health,
            &mut self.ep.health_rejects,
            Some(&mut self.log),
        )
        .is_some()
        {}
        if frame.stamp.as_secs_f64() >= self.next_progress_s {
            let phase = FlightPhase::from_u8(self.last_cmd.phase)
                .map(|p| p.name())
                .unwrap_or("?");
            self.log.say(format!(
                "zulu: t = {:7.2} s  alt = {:9.0} ft  speed = {:7.0} ft/s  phase = {phase}",
                frame.stamp.as_secs_f64(),
                truth.alt_ft,
                truth.vel_inertial_ft_s
            ));
            self.next_progress_s += self.lc.progress_period_s;
        }
        Ok(Sent {
            frame,
            alt_ft: truth.alt_ft,
            release_ns,
            published_ns,
        })
    }

    /// One poll for the answer to `frame`: the first command that passes the checks, or
    /// `None` for now. Refused ones are counted by cause; lockstep passes over the FSW's
    /// answer to a frame the watchdog offered again (in real time the FSW never answers
    /// twice: a repeat there is a rejected duplicate).
    pub(crate) fn poll_command(
        &mut self,
        frame: &SensorFrame,
    ) -> Result<Option<ActuatorCommand>, PlantAppError> {
        let mode = self.lc.mode;
        while let Some(cmd) = next_message(
            &mut self.ep.commands,
            &mut self.ep.command_rejects,
            Some(&mut self.log),
        ) {
            if mode == Mode::Lockstep && self.last_taken == Some(cmd) {
                self.stats.answers_repeated += 1;
                continue;
            }
            // The bus checks, then the model's own limits (the check its step makes), so a
            // command taken is one the step takes.
            let verdict = check_command(&cmd, frame.seq, frame.stamp, self.last_accepted)
                .and_then(|()| self.model.refuses(&cmd).map_or(Ok(()), Err));
            match verdict {
                Ok(()) => return Ok(Some(cmd)),
                Err(Rejection::OutOfOrder) if mode == Mode::Realtime && cmd.seq < frame.seq => {
                    self.stats.late_commands += 1
                }
                Err(r) => r.count_in(&mut self.stats.rejected),
            }
        }
        Ok(None)
    }

    /// The peer watch, after a wait for the answer that ended without one.
    pub(crate) fn check_peer(&mut self, frame: &SensorFrame, clock: &impl Clock) {
        if let Some(PeerEvent::Lost { frames }) = self.watch.check(clock.now_ns()) {
            self.log.say(format!(
                "plant: FSW silent for {frames} frames at t = {:.2} s: holding the last command",
                frame.stamp.as_secs_f64()
            ));
        }
    }

    /// Lockstep, the FSW lost: frame k offered again (a restarted FSW never saw it).
    pub(crate) fn offer_again(&mut self, frame: &SensorFrame) -> Result<(), PlantAppError> {
        self.ep.sensors.publish(frame)?;
        self.records.sensors.push(*frame);
        Ok(())
    }

    /// The rest of frame k with the `answer` its wait found (`None`: none by its deadline):
    /// take it or hold the last command, record, heartbeat, integrate. `Some(reason)` when
    /// the flight is over.
    pub fn step(
        &mut self,
        sent: &Sent,
        answer: Option<ActuatorCommand>,
        clock: &impl Clock,
    ) -> Result<Option<String>, PlantAppError> {
        let lc = self.lc;
        let k = self.k;
        let frame = sent.frame;
        let received_ns = clock.now_ns();
        if answer.is_some() && self.watch.heard(received_ns) == Some(PeerEvent::Recovered) {
            self.log.say(format!(
                "plant: FSW back at t = {:.2} s",
                frame.stamp.as_secs_f64()
            ));
        }
        // Real time: an answer first seen after its due time (the plant itself looked late,
        // descheduled) is too late for this frame all the same: held and counted, as a miss
        // and as a late command, so a miss never depends on when the plant got to look.
        let answer = match answer {
            Some(_) if lc.mode == Mode::Realtime && received_ns > lc.command_due_ns(k) => {
                self.stats.late_commands += 1;
                None
            }
            a => a,
        };
        let cmd = match answer {
            Some(c) => {
                self.last_accepted = Some(c.seq);
                self.last_taken = Some(c);
                self.last_cmd = c;
                self.stats.commands_accepted += 1;
                c
            }
            None if stop_requested() => return Ok(Some(zulu_runtime::stop_reason())),
            None => {
                self.stats.held_frames += 1;
                if lc.mode == Mode::Realtime {
                    self.stats.deadline_misses += 1;
                }
                self.last_cmd
            }
        };
        if let Some(t) = self.records.timing.as_mut() {
            t.push(PlantTiming {
                seq: frame.seq,
                publish_late_ns: sent.published_ns.saturating_sub(sent.release_ns),
                sensor_to_command_ns: if answer.is_some() {
                    (received_ns - sent.published_ns) as i64
                } else {
                    -1
                },
                deadline_miss: answer.is_none(),
            });
        }
        let state = if self.watch.is_lost() {
            NodeState::PeerLost
        } else {
            NodeState::Nominal
        };
        let peer = self.peer_stats(self.stats.rejected.total());
        if let Some(h) = self.health.tick(clock, k, frame.stamp, state, peer) {
            self.send_heartbeat(&h)?;
        }

        self.note_foreign();

        // Never integrated below ground: the frame is answered and recorded, the flight ends.
        if sent.alt_ft < 0.0 {
            return Ok(Some(format!(
                "below ground (alt {:.0} ft, ground impact)",
                sent.alt_ft
            )));
        }
        // The command passed the model's own check (`refuses`), so the step refuses it only
        // if the model changed its mind (or the state would stop being finite): counted, and
        // the frame flown with the command the model last took, as a held command.
        if let Err(e) = self.model.step_frame(&cmd) {
            self.stats.step_refusals += 1;
            if self.stats.step_refusals == 1 {
                self.log.say(format!(
                    "plant: frame {k}: the model refused the command ({e}): holding the last one it took"
                ));
            }
            self.last_cmd = self.last_stepped;
            self.model
                .step_frame(&self.last_stepped)
                .map_err(|source| PlantAppError::Step { frame: k, source })?;
        } else {
            self.last_stepped = cmd;
        }
        self.stats.frames += 1;
        self.k += 1;
        if cmd.cutoff.is_set() && self.stats.insertion_time_s.is_none() {
            self.stats.insertion_time_s = Some(frame.stamp.as_secs_f64());
        }
        let t = self.model.time_s();
        if t >= lc.duration_s - 1e-9 {
            return Ok(Some(format!("duration {:.2} s reached", lc.duration_s)));
        }
        if let Some(t_ins) = self.stats.insertion_time_s {
            if t >= t_ins + lc.coast_after_insertion_s - 1e-9 {
                // The FSW commanded cutoff; whether that is an orbit is the launcher's call
                // (its outcome, from the state at cutoff), not the plant's.
                return Ok(Some(format!("cutoff commanded at {t_ins:.2} s")));
            }
        }
        Ok(None)
    }

    /// Counts the samples of foreign publishers dropped so far; says the first per topic.
    fn note_foreign(&mut self) {
        let now = self.ep.foreign();
        let before = self.stats.foreign_samples;
        if now == before {
            return;
        }
        for (topic, b, n) in [
            (
                Topic::ActuatorCommand,
                before.actuator_command,
                now.actuator_command,
            ),
            (Topic::FswHealth, before.fsw_health, now.fsw_health),
        ] {
            if b == 0 && n > 0 {
                self.log.say(format!(
                    "plant: warning: a sample on {} from a publisher other than the FSW's pinned one was dropped (counted in foreign_samples; said once per topic)",
                    topic.name()
                ));
            }
        }
        self.stats.foreign_samples = now;
    }

    /// A restarted FSW, while the FSW is lost: the re-pin rule (it reads iceoryx2's node
    /// registry), counted in `peer_repins`.
    pub(crate) fn repin_if_lost(&mut self) {
        if self.watch.is_lost() {
            self.stats.peer_repins += self.ep.repin(&mut self.log);
        }
    }

    /// What the plant's heartbeat says about the FSW: `frames_rejected` by the checks, plus
    /// the samples the bus refused.
    pub(crate) fn peer_stats(&self, frames_rejected: u64) -> PeerStats {
        PeerStats {
            peer_last_seq: self.last_accepted.unwrap_or(0),
            frames_received: self.stats.commands_accepted,
            frames_rejected: frames_rejected + self.ep.command_rejects.counts().rejected(),
            peer_timeouts: self.watch.timeouts,
            peer_recoveries: self.watch.recoveries,
        }
    }

    /// Publishes, records and taps `h`.
    pub(crate) fn send_heartbeat(&mut self, h: &Health) -> Result<(), PlantAppError> {
        self.ep.health.publish(h)?;
        self.records.health.push(*h);
        if let Some(t) = self.tap.as_mut() {
            t.health(h);
        }
        Ok(())
    }
}
