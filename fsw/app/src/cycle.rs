//! One FSW cycle (F Prime's rate-group cycle, copper-rs's task step): take the frame the
//! wait strategy woke on, step the flight computer, publish the command and telemetry,
//! record, and send the heartbeat. The cycle owns the loop's state; it reads time only from
//! the clock it is handed, so a [`zulu_runtime::ManualClock`] drives it deterministically.
//!
//! Its methods take the injected clock rather than one `now_ns`: a real-time cycle stamps
//! several points of itself (frame taken, step start and end, command sent, cycle end) for
//! its timing record; lockstep reads the clock only where the peer watch needs it.

use std::path::Path;

use zulu_bus::{BusError, BusNode, PeerPin, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FswTelemetry, Health, NodeState, SensorFrame, Time};
use zulu_runtime::config::Mode;
use zulu_runtime::record::RecordSink;
use zulu_runtime::record_types::{record_path, stem, FswRecord, FswTiming};
use zulu_runtime::stats::{ForeignFromPlant, FswStats};
use zulu_runtime::{
    next_message, Clock, EventLog, HealthReporter, InboundRejects, LoopConfig, MonitorTap,
    PeerEvent, PeerStats, PeerWatch,
};

use crate::{frame_slot, FlightComputer, FrameSlot, FswAppError, Reoffers};

/// Lockstep: the plant's heartbeats are looked at on every this many empty polls of the sensor
/// frames, not on each: a poll is then one receive, so a frame is seen one receive after it
/// arrives (not two), and the plant's Finished, sent once after its last frame, is still seen
/// within a few microseconds (unpaced; a paced wait naps, and then within about 0.5 ms). The
/// count runs across frames, so the heartbeats (one every `health_period_frames`) are drained
/// as they come.
pub(crate) const PLANT_HEALTH_EVERY_POLLS: u64 = 64;

/// The FSW's publish failures. A refused publish of telemetry or a heartbeat loses that
/// sample only, so it is counted and said once, and the flight goes on. A refused real-time
/// command is counted too: the plant holds the previous command and counts the miss, as for
/// any late answer. In lockstep a refused command is fatal: the plant waits for every answer,
/// and a flight that lost one is no longer the deterministic flight lockstep promises.
#[derive(Default)]
pub(crate) struct Published {
    pub(crate) failures: u64,
    said: bool,
}

impl Published {
    /// Whether `r` went out; a failure is counted, and said the first time.
    pub(crate) fn check(
        &mut self,
        what: &str,
        r: Result<(), BusError>,
        log: &mut EventLog,
    ) -> bool {
        let Err(e) = r else { return true };
        self.failures += 1;
        if !self.said {
            self.said = true;
            log.say(format!(
                "fsw: warning: {what} publish refused: {e} (counted in publish_failures; said once)"
            ));
        }
        false
    }
}

/// What a wait strategy woke the cycle with.
// The frame travels by value: boxing it would allocate once per cycle in the loop.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Wake {
    /// A sensor frame to step.
    Frame(SensorFrame),
    /// The plant said the flight is over.
    PlantFinished,
    /// Nothing by the wait's deadline (lockstep: the frame timeout; real time: the command's
    /// due time).
    Timeout,
}

/// One wake of the cycle: what came, and (real time) when the cycle was released and woke.
#[derive(Debug, Clone, Copy)]
pub struct Woken {
    pub wake: Wake,
    /// The cycle's release time (ns on the loop's clock).
    pub release_ns: u64,
    /// When the release sleep returned (real time; 0 in lockstep, which keeps no timing).
    pub woke_ns: u64,
}

/// The FSW's bus endpoints.
pub(crate) struct FswEndpoints<N: BusNode> {
    pub(crate) sensors: N::Sub<SensorFrame>,
    pub(crate) plant_health: N::Sub<Health>,
    pub(crate) commands: N::Pub<ActuatorCommand>,
    /// `None` on a ROS 2 bus: the ROS 2 side publishes telemetry there, at its rate.
    pub(crate) telemetry: Option<N::Pub<FswTelemetry>>,
    pub(crate) health: N::Pub<Health>,
    /// What the bus refuses on each subscription: counted by cause, said once, never fatal.
    pub(crate) sensor_rejects: InboundRejects,
    pub(crate) health_rejects: InboundRejects,
    /// The last pin of (sensor frames, plant health), from the start-up handshake.
    pins: (PeerPin, PeerPin),
}

impl<N: BusNode> FswEndpoints<N> {
    pub(crate) fn open(node: &mut N, lc: &LoopConfig) -> Result<Self, BusError> {
        Ok(Self {
            sensors: node.subscriber(Topic::SensorFrame)?,
            plant_health: node.subscriber(Topic::PlantHealth)?,
            commands: node.publisher(Topic::ActuatorCommand)?,
            telemetry: lc
                .bus_monitoring
                .then(|| node.publisher(Topic::FswTelemetry))
                .transpose()?,
            health: node.publisher(Topic::FswHealth)?,
            sensor_rejects: InboundRejects::new("fsw", Topic::SensorFrame),
            health_rejects: InboundRejects::new("fsw", Topic::PlantHealth),
            pins: (
                PeerPin::Unpinned { candidates: 0 },
                PeerPin::Unpinned { candidates: 0 },
            ),
        })
    }

    /// The start-up handshake, one try: the plant takes the commands, and its two publishers
    /// are pinned (the pin rule applied now).
    pub(crate) fn connect(&mut self) -> bool {
        self.pins = (self.sensors.pin_peer(), self.plant_health.pin_peer());
        self.commands.subscriber_count() > 0 && self.pins.0.is_ready() && self.pins.1.is_ready()
    }

    /// Why the handshake pinned no peer (empty unless a topic had several candidates).
    pub(crate) fn unpinned_why(&self) -> String {
        zulu_bus::unpinned_why(&[
            (Topic::SensorFrame, self.pins.0),
            (Topic::PlantHealth, self.pins.1),
        ])
    }

    /// Samples dropped so far because a publisher other than the plant's pinned one sent them.
    pub(crate) fn foreign(&self) -> ForeignFromPlant {
        ForeignFromPlant {
            sensor_frame: self.sensors.foreign(),
            plant_health: self.plant_health.foreign(),
        }
    }

    /// The re-pin rule on both subscriptions, for a restarted plant (once the gone one's
    /// publishers are gone); says each new pin and returns how many there were.
    pub(crate) fn repin(&mut self, log: &mut EventLog) -> u64 {
        let pins = [
            (Topic::SensorFrame, self.sensors.pin_peer()),
            (Topic::PlantHealth, self.plant_health.pin_peer()),
        ];
        let mut new = 0;
        for (topic, pin) in pins {
            if pin == (PeerPin::Pinned { new: true }) {
                new += 1;
                log.say(format!(
                    "fsw: {}: the plant's publisher pinned before is gone; its one successor is pinned (a restarted plant)",
                    topic.name()
                ));
            }
        }
        new
    }

    /// Drains the plant's heartbeats; whether one of them says Finished. A refused sample is
    /// counted and passed over.
    pub(crate) fn plant_finished(&mut self, log: &mut EventLog) -> bool {
        let mut done = false;
        while let Some(m) =
            next_message(&mut self.plant_health, &mut self.health_rejects, Some(log))
        {
            done |= m.state == NodeState::Finished as u8;
        }
        done
    }
}

/// The FSW's record files.
pub(crate) struct FswRecorders {
    pub(crate) rec: RecordSink<FswRecord>,
    pub(crate) health: RecordSink<Health>,
    /// Real time only: lockstep keeps no timing record.
    pub(crate) timing: Option<RecordSink<FswTiming>>,
}

impl FswRecorders {
    /// Lossless in lockstep (a full queue waits), dropping and counting in real time.
    pub(crate) fn spawn(out: &Path, mode: Mode) -> Result<Self, FswAppError> {
        let lossless = mode == Mode::Lockstep;
        let open = |what: &'static str| {
            move |source| FswAppError::RecordOpen {
                what,
                dir: out.to_path_buf(),
                source,
            }
        };
        Ok(Self {
            rec: RecordSink::spawn(&record_path(out, stem::FSW_RECORD), 4096, lossless)
                .map_err(open("the flight record"))?,
            health: RecordSink::spawn(&record_path(out, stem::FSW_HEALTH), 256, lossless)
                .map_err(open("health"))?,
            timing: match mode {
                Mode::Realtime => Some(
                    RecordSink::spawn(&record_path(out, stem::FSW_TIMING), 4096, false)
                        .map_err(open("timing"))?,
                ),
                Mode::Lockstep => None,
            },
        })
    }
}

/// The stall a test asks for (`timing.inject_stall_at_s` / `_ms`): once, at the first frame
/// stamped at or after `at_s`, the cycle holds the CPU for `ns` before stepping. Compiled in
/// with the `fault-injection` feature only; a build without it refuses a config that asks.
#[cfg(feature = "fault-injection")]
pub(crate) struct Stall {
    at_s: f64,
    ns: u64,
    pending: bool,
}

#[cfg(feature = "fault-injection")]
impl Stall {
    pub(crate) fn new(lc: &LoopConfig) -> Self {
        Self {
            at_s: lc.inject_stall_at_s,
            ns: lc.inject_stall_ns,
            pending: stall_requested(lc),
        }
    }

    fn maybe_inject(&mut self, stamp: Time, clock: &impl Clock, log: &mut EventLog) {
        if self.pending && stamp.as_secs_f64() >= self.at_s {
            self.pending = false;
            log.say(format!(
                "fsw: injecting a {:.1} ms stall (test key timing.inject_stall_ms)",
                self.ns as f64 * 1e-6
            ));
            clock.spin_until_ns(clock.now_ns() + self.ns);
        }
    }
}

/// Whether the config asks for the test stall.
pub(crate) fn stall_requested(lc: &LoopConfig) -> bool {
    lc.inject_stall_at_s >= 0.0 && lc.inject_stall_ns > 0
}

/// The FSW loop's state between cycles, and the cycle itself.
pub struct FswCycle<'a, N: BusNode, F: FlightComputer> {
    pub(crate) lc: &'a LoopConfig,
    pub(crate) fc: &'a mut F,
    pub(crate) ep: FswEndpoints<N>,
    pub(crate) records: FswRecorders,
    pub(crate) tap: Option<&'a mut MonitorTap>,
    pub(crate) log: EventLog,
    pub(crate) stats: FswStats,
    pub(crate) health: HealthReporter,
    pub(crate) watch: PeerWatch,
    pub(crate) published: Published,
    #[cfg(feature = "fault-injection")]
    pub(crate) stall: Stall,
    /// The cycle's release number (real time: frame k's release; lockstep: cycles so far).
    pub(crate) k: u64,
    pub(crate) last_seq: u64,
    pub(crate) last_stamp: Time,
    /// Lockstep: empty polls of the sensor frames so far ([`PLANT_HEALTH_EVERY_POLLS`]).
    pub(crate) empty_polls: u64,
    /// Lockstep: copies of a frame answered late, offered again by the plant's watchdog.
    pub(crate) reoffers: Reoffers,
}

impl<'a, N: BusNode, F: FlightComputer> FswCycle<'a, N, F> {
    /// Lockstep, one poll of the sensor frames: a frame to step, or `None`. A copy of the
    /// frame last stepped (the plant's watchdog offered it again) is answered again here,
    /// not stepped; every [`PLANT_HEALTH_EVERY_POLLS`]th empty poll looks for the plant's
    /// Finished.
    pub(crate) fn poll_lockstep_frame(
        &mut self,
        clock: &impl Clock,
    ) -> Result<Option<Wake>, FswAppError> {
        match next_message(
            &mut self.ep.sensors,
            &mut self.ep.sensor_rejects,
            Some(&mut self.log),
        ) {
            Some(f) => match self.reoffers.answer_again(&f) {
                Some(cmd) => {
                    self.stats.frames_reoffered += 1;
                    if self.stats.frames_reoffered == 1 {
                        self.log.say(format!(
                            "fsw: frame {} offered again (the plant's watchdog: the answer was late): answered again, not stepped again",
                            f.seq
                        ));
                    }
                    // The plant is talking; a refused repeat loses nothing the plant has not
                    // had (or will not be offered again): counted, not fatal.
                    if self.watch.heard(clock.now_ns()) == Some(PeerEvent::Recovered) {
                        self.log.say(format!(
                            "fsw: plant back at t = {:.2} s",
                            self.last_stamp.as_secs_f64()
                        ));
                    }
                    self.published.check(
                        "command (answered again)",
                        self.ep.commands.publish(&cmd),
                        &mut self.log,
                    );
                    Ok(None)
                }
                None => Ok(Some(Wake::Frame(f))),
            },
            None => {
                self.empty_polls += 1;
                Ok((self.empty_polls.is_multiple_of(PLANT_HEALTH_EVERY_POLLS)
                    && self.ep.plant_finished(&mut self.log))
                .then_some(Wake::PlantFinished))
            }
        }
    }

    /// Real time, one poll of the sensor frames: frame k or newer, the newest; older ones
    /// are skipped and counted (a frame before k was due back at the plant before this
    /// release, so answering it would only be a late command). Refused samples are no
    /// frames: counted apart, never as skipped frames. Each seq is first checked against the
    /// clock ([`frame_slot`]): one the plant cannot have sent yet is refused and counted,
    /// never chosen, never scheduled by.
    pub(crate) fn poll_realtime_frame(
        &mut self,
        clock: &impl Clock,
    ) -> Result<Option<SensorFrame>, FswAppError> {
        // The clock bound is taken at the end of the FSW's lead: the FSW is released
        // `fsw_lead` before the plant's frame k and waits for that frame from then, so a frame
        // is never refused for being seen within that lead of its release; one numbered
        // beyond it is still one the plant cannot have sent.
        let released_by_ns = clock.now_ns().saturating_add(self.lc.fsw_lead_ns);
        let mut latest = None;
        while let Some(f) = next_message(
            &mut self.ep.sensors,
            &mut self.ep.sensor_rejects,
            Some(&mut self.log),
        ) {
            match frame_slot(
                f.seq,
                self.k,
                released_by_ns,
                self.lc.epoch_ns,
                self.lc.frame_ns,
            ) {
                FrameSlot::Late => self.stats.frames_skipped += 1,
                FrameSlot::AheadOfClock => self.stats.frames_ahead_of_clock += 1,
                FrameSlot::Due => {
                    if latest.is_some() {
                        self.stats.frames_skipped += 1;
                    }
                    latest = Some(f);
                }
            }
        }
        Ok(latest)
    }

    /// The cycle on what the wait woke it with; `Some(reason)` when the flight is over.
    pub fn step(
        &mut self,
        woken: Woken,
        clock: &impl Clock,
    ) -> Result<Option<String>, FswAppError> {
        self.stats.cycles += 1;
        let mut timing = FswTiming {
            seq: 0,
            release_jitter_ns: woken.woke_ns.saturating_sub(woken.release_ns),
            compute_ns: 0,
            step_ns: 0,
            overrun: false,
            had_frame: false,
            deadline_miss: false,
        };
        // The frame this cycle answered (real time: frame k, or a newer one the clock says
        // was released, checked when it was taken), else the last one.
        let mut answered_seq = self.last_seq;
        match woken.wake {
            Wake::PlantFinished => return Ok(Some("plant finished the flight".to_string())),
            Wake::Frame(frame) => {
                timing.had_frame = true;
                answered_seq = frame.seq;
                self.step_frame(frame, clock, &mut timing)?;
            }
            Wake::Timeout => self.without_frame(clock),
        }
        self.note_foreign();
        self.heartbeat(clock);
        let next_k = self.next_release(
            woken.release_ns,
            timing.had_frame,
            answered_seq,
            clock,
            &mut timing,
        );
        timing.seq = answered_seq;
        if let Some(t) = self.records.timing.as_mut() {
            t.push(timing);
        }
        self.k = next_k;
        Ok(None)
    }

    /// Takes, steps, answers and records one frame.
    fn step_frame(
        &mut self,
        frame: SensorFrame,
        clock: &impl Clock,
        timing: &mut FswTiming,
    ) -> Result<(), FswAppError> {
        let lc = self.lc;
        let taken_ns = clock.now_ns();
        let heard = self.watch.heard(taken_ns);
        let timed = lc.mode == Mode::Realtime;
        let step_start_ns = if timed { clock.now_ns() } else { 0 };
        let accepted_before = self.fc.telemetry().frames_accepted;
        let cmd = self.fc.step(&frame);
        self.reoffers.stepped(frame, cmd);
        if timed {
            timing.step_ns = clock.now_ns() - step_start_ns;
        }
        // The frame's seq and stamp are used from here on only as the flight software
        // validated them: the last accepted frame's, from its telemetry.
        let validated = self.fc.telemetry();
        if validated.frames_accepted != accepted_before {
            self.last_seq = validated.seq;
            self.last_stamp = validated.stamp;
        }
        if heard == Some(PeerEvent::Recovered) {
            self.log.say(format!(
                "fsw: plant back at t = {:.2} s",
                self.last_stamp.as_secs_f64()
            ));
        }
        #[cfg(feature = "fault-injection")]
        self.stall
            .maybe_inject(self.last_stamp, clock, &mut self.log);
        let sent = self.ep.commands.publish(&cmd);
        let sent_ns = clock.now_ns();
        if lc.mode == Mode::Lockstep {
            sent?;
        } else if !self.published.check("command", sent, &mut self.log)
            || sent_ns > lc.command_due_ns(frame.seq)
        {
            timing.deadline_miss = true;
            self.stats.deadline_misses += 1;
        }
        let compute_ns = sent_ns - taken_ns;
        timing.compute_ns = compute_ns;
        let stats = &mut self.stats;
        stats.frames_stepped += 1;
        stats.max_cycle_time_ns = stats.max_cycle_time_ns.max(compute_ns);
        let mut tlm = self.fc.telemetry();
        tlm.cycle_time_ns = compute_ns;
        tlm.max_cycle_time_ns = stats.max_cycle_time_ns;
        tlm.overruns = stats.overruns;
        tlm.frames_skipped = stats.frames_skipped;
        tlm.deadline_misses = stats.deadline_misses;
        tlm.missed_releases = stats.missed_releases;
        tlm.publish_failures = self.published.failures;
        tlm.telemetry_dropped =
            self.records.rec.dropped() + self.tap.as_ref().map_or(0, |t| t.dropped());
        if let Some(t) = self.tap.as_mut() {
            t.telemetry(&tlm);
        }
        // Lockstep publishes telemetry from the loop; in real time the loop only queues it
        // (records), never calling a transport it does not need for control.
        if let (Mode::Lockstep, Some(p)) = (lc.mode, self.ep.telemetry.as_mut()) {
            self.published
                .check("telemetry", p.publish(&tlm), &mut self.log);
        }
        self.records.rec.push(FswRecord {
            telemetry: tlm,
            command: cmd,
        });
        Ok(())
    }

    /// No frame by the wait's deadline: a frameless real-time cycle, and the peer watch.
    fn without_frame(&mut self, clock: &impl Clock) {
        if self.lc.mode == Mode::Realtime {
            self.fc.step_without_frame();
        }
        if let Some(PeerEvent::Lost { frames }) = self.watch.check(clock.now_ns()) {
            self.stats.safe_mode_entries += 1;
            self.log.say(format!(
                "fsw: plant silent for {frames} frames after t = {:.2} s (seq {}): entering SAFE MODE",
                self.last_stamp.as_secs_f64(),
                self.last_seq
            ));
            self.fc.peer_lost();
        }
        // A restarted plant: its publishers are pinned once the gone ones' places are free
        // (the re-pin rule, "Peers" in the zulu_bus docs), looked at while the plant is lost:
        // lockstep after each empty wait (a watchdog frame), real time every
        // peer_timeout_frames cycles (it reads iceoryx2's node registry).
        let repin_due = self.lc.mode == Mode::Lockstep
            || self
                .k
                .is_multiple_of(u64::from(self.lc.peer_timeout_frames.max(1)));
        if self.watch.is_lost() && repin_due {
            self.stats.peer_repins += self.ep.repin(&mut self.log);
        }
    }

    /// Counts the samples of foreign publishers dropped so far; says the first per topic.
    fn note_foreign(&mut self) {
        let now = self.ep.foreign();
        let before = self.stats.foreign_samples;
        if now == before {
            return;
        }
        for (topic, b, n) in [
            (Topic::SensorFrame, before.sensor_frame, now.sensor_frame),
            (Topic::PlantHealth, before.plant_health, now.plant_health),
        ] {
            if b == 0 && n > 0 {
                self.log.say(format!(
                    "fsw: warning: a sample on {} from a publisher other than the plant's pinned one was dropped (counted in foreign_samples; said once per topic)",
                    topic.name()
                ));
            }
        }
        self.stats.foreign_samples = now;
    }

    /// The heartbeat, when due (every `health_period_frames` cycles and on a state change).
    fn heartbeat(&mut self, clock: &impl Clock) {
        let state = if self.watch.is_lost() {
            NodeState::Safe
        } else {
            NodeState::Nominal
        };
        let peer = PeerStats {
            peer_last_seq: self.last_seq,
            frames_received: self.stats.frames_stepped,
            frames_rejected: rejected_total(&self.fc.telemetry())
                + self.ep.sensor_rejects.counts().rejected(),
            peer_timeouts: self.watch.timeouts,
            peer_recoveries: self.watch.recoveries,
        };
        if let Some(h) = self
            .health
            .tick(clock, self.k, self.last_stamp, state, peer)
        {
            self.send_heartbeat(&h);
        }
    }

    /// Publishes, records and taps `h`. A refused heartbeat was never on the bus: not
    /// recorded either.
    pub(crate) fn send_heartbeat(&mut self, h: &Health) {
        if self
            .published
            .check("heartbeat", self.ep.health.publish(h), &mut self.log)
        {
            self.records.health.push(*h);
        }
        if let Some(t) = self.tap.as_mut() {
            t.health(h);
        }
    }

    /// The next cycle's release number. Real time: a cycle that ended past the next release
    /// overran, and the releases that already passed are skipped (the next cycle starts at
    /// once), each counted; lockstep: the next cycle.
    fn next_release(
        &mut self,
        release_ns: u64,
        had_frame: bool,
        answered_seq: u64,
        clock: &impl Clock,
        timing: &mut FswTiming,
    ) -> u64 {
        let k = self.k;
        if self.lc.mode != Mode::Realtime {
            return k + 1;
        }
        let frame_ns = self.lc.frame_ns;
        let mut next_k = k + 1;
        let end_ns = clock.now_ns();
        let next_release = release_ns + frame_ns;
        if end_ns > next_release {
            timing.overrun = true;
            self.stats.overruns += 1;
            next_k = k + ((end_ns - release_ns) / frame_ns).max(1);
        }
        // A cycle that answered a newer frame than its own (it woke late) has done that
        // frame's cycle too: the next one waits for the frame after it. That frame was
        // released by the clock (frame_slot), so the schedule never runs ahead of it.
        if had_frame {
            next_k = next_k.max(answered_seq.saturating_add(1));
        }
        // Every release that gets no cycle of its own is counted, never silent.
        self.stats.missed_releases += next_k - k - 1;
        next_k
    }
}

fn rejected_total(t: &FswTelemetry) -> u64 {
    t.rejected_non_finite
        + t.rejected_out_of_range
        + t.rejected_duplicate
        + t.rejected_out_of_order
        + t.rejected_stale
}
