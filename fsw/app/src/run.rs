//! The FSW's cycle loop, lockstep or real time.

use std::path::Path;

use zulu_bus::{BusError, BusNode, PeerPin, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FswTelemetry, Health, NodeId, NodeState, SensorFrame};
use zulu_runtime::config::Mode;
use zulu_runtime::record::RecordSink;
pub use zulu_runtime::record_types::FswRecord;
use zulu_runtime::record_types::{record_path, stem, FswTiming};
use zulu_runtime::stats::{write_stats, FSW_STATS_FILE};
pub use zulu_runtime::stats::{ForeignFromPlant, FswStats};
use zulu_runtime::{
    current_nice, handshake, make_realtime, monotonic_ns, pin_current_thread, poll_lockstep,
    poll_rt, sleep_until_ns, stop_requested, EventLog, HealthReporter, LoopConfig, MonitorTap,
    PeerEvent, PeerStats, PeerWatch, PACED_FRAME_SPIN_NS, RT_PEER_NAP_NS,
};

use crate::{FlightComputer, Reoffers};

/// Lockstep: the plant's heartbeats are looked at on every this many empty polls of the sensor
/// frames, not on each: a poll is then one receive, so a frame is seen one receive after it
/// arrives (not two), and the plant's Finished, sent once after its last frame, is still seen
/// within a few microseconds (unpaced; a paced wait naps, and then within about 0.5 ms). The
/// count runs across frames, so the heartbeats (one every `health_period_frames`) are drained
/// as they come.
const PLANT_HEALTH_EVERY_POLLS: u64 = 64;

fn bus(e: BusError) -> String {
    e.to_string()
}

/// The FSW's publish failures. A refused publish of telemetry or a heartbeat loses that
/// sample only, so it is counted and said once, and the flight goes on. A refused real-time
/// command is counted too: the plant holds the previous command and counts the miss, as for
/// any late answer. In lockstep a refused command is fatal: the plant waits for every answer,
/// and a flight that lost one is no longer the deterministic flight lockstep promises.
#[derive(Default)]
struct Published {
    failures: u64,
    said: bool,
}

impl Published {
    /// Whether `r` went out; a failure is counted, and said the first time.
    fn check(&mut self, what: &str, r: Result<(), BusError>, log: &mut EventLog) -> bool {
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

// The frame travels by value: boxing it would allocate once per cycle in the loop.
#[allow(clippy::large_enum_variant)]
enum Wake {
    Frame(SensorFrame),
    PlantFinished,
}

/// Runs `fc` on `node` until the plant says the flight is over, or a signal; records into `out`.
pub fn run_fsw<N: BusNode, F: FlightComputer>(
    node: &mut N,
    fc: &mut F,
    lc: &LoopConfig,
    out: &Path,
) -> Result<FswStats, String> {
    run_fsw_tapped(node, fc, lc, out, None)
}

/// As [`run_fsw`], with telemetry and heartbeats also offered to `tap` (the process's ROS 2
/// side: it queues what is due at the `[ros2]` rates); a full tap drops and counts, into
/// `telemetry_dropped`.
pub fn run_fsw_tapped<N: BusNode, F: FlightComputer>(
    node: &mut N,
    fc: &mut F,
    lc: &LoopConfig,
    out: &Path,
    mut tap: Option<&mut MonitorTap>,
) -> Result<FswStats, String> {
    let mut stats = FswStats::default();
    let mut log = EventLog::spawn(256).map_err(|e| format!("fsw: event log: {e}"))?;
    pin_current_thread(lc.core, &mut stats.rt);
    if lc.mode == Mode::Realtime {
        make_realtime(lc.fifo_priority, lc.sched_fifo, lc.mlockall, &mut stats.rt);
    } else {
        stats.rt.sched_policy = "SCHED_OTHER".into();
    }
    stats.rt.nice = current_nice();
    for w in &stats.rt.warnings {
        log.say(format!("fsw: warning: {w}"));
    }
    let mut sensors = node
        .subscriber::<SensorFrame>(Topic::SensorFrame)
        .map_err(bus)?;
    let mut plant_health = node.subscriber::<Health>(Topic::PlantHealth).map_err(bus)?;
    let mut commands = node
        .publisher::<ActuatorCommand>(Topic::ActuatorCommand)
        .map_err(bus)?;
    // On a ROS 2 bus the ROS 2 side publishes telemetry (at its rate), not the loop.
    let mut telemetry = lc
        .bus_monitoring
        .then(|| node.publisher::<FswTelemetry>(Topic::FswTelemetry))
        .transpose()
        .map_err(bus)?;
    let mut health_pub = node.publisher::<Health>(Topic::FswHealth).map_err(bus)?;

    // Start-up handshake: the plant's subscriber is there and its two publishers are pinned
    // (the only ones obeyed from now on: "Peers" in the zulu_bus docs).
    let deadline = monotonic_ns() + lc.connect_timeout_ns;
    let mut pins = (
        PeerPin::Unpinned { candidates: 0 },
        PeerPin::Unpinned { candidates: 0 },
    );
    let connected = handshake(deadline, || {
        pins = (sensors.pin_peer(), plant_health.pin_peer());
        (commands.subscriber_count() > 0 && pins.0.is_ready() && pins.1.is_ready()).then_some(())
    });
    if connected.is_none() {
        return Err(format!(
            "fsw: the plant did not connect within {:.1} s{}",
            lc.connect_timeout_ns as f64 * 1e-9,
            unpinned_why(&[(Topic::SensorFrame, pins.0), (Topic::PlantHealth, pins.1)])
        ));
    }
    let lossless = lc.mode == Mode::Lockstep;
    let mut rec =
        RecordSink::<FswRecord>::spawn(&record_path(out, stem::FSW_RECORD), 4096, lossless)
            .map_err(|e| format!("fsw: cannot record into {}: {e}", out.display()))?;
    let mut health_rec =
        RecordSink::<Health>::spawn(&record_path(out, stem::FSW_HEALTH), 256, lossless)
            .map_err(|e| format!("fsw: cannot record health: {e}"))?;
    let mut timing_rec = match lc.mode {
        Mode::Realtime => Some(
            RecordSink::<FswTiming>::spawn(&record_path(out, stem::FSW_TIMING), 4096, false)
                .map_err(|e| format!("fsw: cannot record timing: {e}"))?,
        ),
        Mode::Lockstep => None,
    };

    let mut health = HealthReporter::new(NodeId::Fsw, lc.health_period_frames);
    let mut watch = PeerWatch::new(lc.watchdog_frame_ns, lc.peer_timeout_frames, monotonic_ns());
    let mut last_seq = 0u64;
    let mut last_stamp = zulu_msgs::Time::default();
    let mut published = Published::default();
    let mut stall_pending = lc.inject_stall_at_s >= 0.0 && lc.inject_stall_ns > 0;
    let mut k: u64 = 0;
    let mut empty_polls: u64 = 0;
    // Lockstep: copies of a frame answered late, offered again by the plant's watchdog.
    let mut reoffers = Reoffers::default();

    let plant_finished = |h: &mut N::Sub<Health>| -> bool {
        let mut done = false;
        while let Ok(Some(m)) = h.try_recv() {
            done |= m.state == NodeState::Finished as u8;
        }
        done
    };

    let end_reason = loop {
        if stop_requested() {
            break zulu_runtime::stop_reason();
        }
        let release_ns = lc.fsw_release_ns(k);
        let woke_ns;
        let wake = match lc.mode {
            Mode::Lockstep => {
                let deadline = monotonic_ns() + lc.watchdog_frame_ns;
                let mut bus_err = None;
                let w = poll_lockstep(lc, deadline, PACED_FRAME_SPIN_NS, || {
                    match sensors.try_recv() {
                        Ok(Some(f)) => match reoffers.answer_again(&f) {
                            Some(cmd) => {
                                stats.frames_reoffered += 1;
                                if stats.frames_reoffered == 1 {
                                    log.say(format!(
                                    "fsw: frame {} offered again (the plant's watchdog: the answer was late): answered again, not stepped again",
                                    f.seq
                                ));
                                }
                                // The plant is talking; a refused repeat loses nothing the plant
                                // has not had (or will not be offered again): counted, not fatal.
                                if watch.heard(monotonic_ns()) == Some(PeerEvent::Recovered) {
                                    log.say(format!(
                                        "fsw: plant back at t = {:.2} s",
                                        last_stamp.as_secs_f64()
                                    ));
                                }
                                published.check(
                                    "command (answered again)",
                                    commands.publish(&cmd),
                                    &mut log,
                                );
                                None
                            }
                            None => Some(Wake::Frame(f)),
                        },
                        Ok(None) => {
                            empty_polls += 1;
                            (empty_polls.is_multiple_of(PLANT_HEALTH_EVERY_POLLS)
                                && plant_finished(&mut plant_health))
                            .then_some(Wake::PlantFinished)
                        }
                        Err(e) => {
                            bus_err = Some(e.to_string());
                            Some(Wake::PlantFinished)
                        }
                    }
                });
                if let Some(e) = bus_err {
                    return Err(format!("fsw: {e}"));
                }
                // Lockstep keeps no timing record: no clock reads it would not use.
                woke_ns = 0;
                w
            }
            Mode::Realtime => {
                // Released a lead before the plant's frame, then waiting on the frame itself
                // (spin, then naps), up to the time its command is due back at the plant:
                // the answer leaves within microseconds of the publish.
                sleep_until_ns(release_ns, stop_requested);
                woke_ns = monotonic_ns();
                let spin_until = lc.frame_release_ns(k) + lc.poll_spin_ns;
                let got = poll_rt(spin_until, lc.command_due_ns(k), RT_PEER_NAP_NS, || {
                    // Frame k or newer, the newest; older ones are skipped and counted: a
                    // frame before k was due back at the plant before this release, so
                    // answering it would only be a late command. Each seq is first checked
                    // against the clock (frame_slot): one the plant cannot have sent yet is
                    // refused and counted, never chosen, never scheduled by.
                    let now_ns = monotonic_ns();
                    let mut latest = None;
                    loop {
                        match sensors.try_recv() {
                            Ok(Some(f)) => {
                                match frame_slot(f.seq, k, now_ns, lc.epoch_ns, lc.frame_ns) {
                                    FrameSlot::Late => stats.frames_skipped += 1,
                                    FrameSlot::AheadOfClock => stats.frames_ahead_of_clock += 1,
                                    FrameSlot::Due => {
                                        if latest.is_some() {
                                            stats.frames_skipped += 1;
                                        }
                                        latest = Some(f);
                                    }
                                }
                            }
                            Ok(None) => return latest.map(Ok),
                            Err(e) => return Some(Err(e.to_string())),
                        }
                    }
                });
                match got {
                    Some(Ok(f)) => Some(Wake::Frame(f)),
                    Some(Err(e)) => return Err(format!("fsw: {e}")),
                    None => plant_finished(&mut plant_health).then_some(Wake::PlantFinished),
                }
            }
        };
        stats.cycles += 1;
        let mut compute_ns = 0;
        let mut step_ns = 0;
        let mut deadline_miss = false;
        let mut had_frame = false;
        let mut answered_seq = last_seq;
        match wake {
            Some(Wake::PlantFinished) => break "plant finished the flight".to_string(),
            Some(Wake::Frame(frame)) => {
                had_frame = true;
                let taken_ns = monotonic_ns();
                let heard = watch.heard(taken_ns);
                let timed = lc.mode == Mode::Realtime;
                let step_start_ns = if timed { monotonic_ns() } else { 0 };
                let accepted_before = fc.telemetry().frames_accepted;
                let cmd = fc.step(&frame);
                reoffers.stepped(frame, cmd);
                if timed {
                    step_ns = monotonic_ns() - step_start_ns;
                }
                // The frame's seq and stamp are used from here on only as the flight
                // software validated them: the last accepted frame's, from its telemetry.
                let validated = fc.telemetry();
                if validated.frames_accepted != accepted_before {
                    last_seq = validated.seq;
                    last_stamp = validated.stamp;
                }
                if heard == Some(PeerEvent::Recovered) {
                    log.say(format!(
                        "fsw: plant back at t = {:.2} s",
                        last_stamp.as_secs_f64()
                    ));
                }
                if stall_pending && last_stamp.as_secs_f64() >= lc.inject_stall_at_s {
                    stall_pending = false;
                    log.say(format!(
                        "fsw: injecting a {:.1} ms stall (test key timing.inject_stall_ms)",
                        lc.inject_stall_ns as f64 * 1e-6
                    ));
                    let until = monotonic_ns() + lc.inject_stall_ns;
                    while monotonic_ns() < until {
                        std::hint::spin_loop();
                    }
                }
                let sent = commands.publish(&cmd);
                let sent_ns = monotonic_ns();
                // Real time: the frame answered is frame k or a newer one the clock says was
                // released (frame_slot checked it when it was taken).
                answered_seq = frame.seq;
                if lc.mode == Mode::Lockstep {
                    sent.map_err(bus)?;
                } else if !published.check("command", sent, &mut log)
                    || sent_ns > lc.command_due_ns(answered_seq)
                {
                    deadline_miss = true;
                    stats.deadline_misses += 1;
                }
                compute_ns = sent_ns - taken_ns;
                stats.frames_stepped += 1;
                stats.max_cycle_time_ns = stats.max_cycle_time_ns.max(compute_ns);
                let mut tlm = fc.telemetry();
                tlm.cycle_time_ns = compute_ns;
                tlm.max_cycle_time_ns = stats.max_cycle_time_ns;
                tlm.overruns = stats.overruns;
                tlm.frames_skipped = stats.frames_skipped;
                tlm.deadline_misses = stats.deadline_misses;
                tlm.missed_releases = stats.missed_releases;
                tlm.publish_failures = published.failures;
                tlm.telemetry_dropped = rec.dropped() + tap.as_ref().map_or(0, |t| t.dropped());
                if let Some(t) = tap.as_mut() {
                    t.telemetry(&tlm);
                }
                // Lockstep publishes telemetry from the loop; in real time the loop only
                // queues it (records), never calling a transport it does not need for control.
                if let (Mode::Lockstep, Some(p)) = (lc.mode, telemetry.as_mut()) {
                    published.check("telemetry", p.publish(&tlm), &mut log);
                }
                rec.push(FswRecord {
                    telemetry: tlm,
                    command: cmd,
                });
            }
            None => {
                if lc.mode == Mode::Realtime {
                    fc.step_without_frame();
                }
                if let Some(PeerEvent::Lost { frames }) = watch.check(monotonic_ns()) {
                    stats.safe_mode_entries += 1;
                    log.say(format!(
                        "fsw: plant silent for {frames} frames after t = {:.2} s (seq {last_seq}): entering SAFE MODE",
                        last_stamp.as_secs_f64()
                    ));
                    fc.peer_lost();
                }
                // A restarted plant: its publishers are pinned once the gone ones' places are
                // free (the re-pin rule, "Peers" in the zulu_bus docs), looked at while the
                // plant is lost: lockstep after each empty wait (a watchdog frame), real time
                // every peer_timeout_frames cycles (it reads iceoryx2's node registry).
                let repin_due = lc.mode == Mode::Lockstep
                    || k.is_multiple_of(u64::from(lc.peer_timeout_frames.max(1)));
                if watch.is_lost() && repin_due {
                    stats.peer_repins += repin(&mut sensors, Topic::SensorFrame, &mut log)
                        + repin(&mut plant_health, Topic::PlantHealth, &mut log);
                }
            }
        }
        let foreign = ForeignFromPlant {
            sensor_frame: sensors.foreign(),
            plant_health: plant_health.foreign(),
        };
        if foreign != stats.foreign_samples {
            say_first_foreign(
                &mut log,
                Topic::SensorFrame,
                stats.foreign_samples.sensor_frame,
                foreign.sensor_frame,
            );
            say_first_foreign(
                &mut log,
                Topic::PlantHealth,
                stats.foreign_samples.plant_health,
                foreign.plant_health,
            );
            stats.foreign_samples = foreign;
        }
        let state = if watch.is_lost() {
            NodeState::Safe
        } else {
            NodeState::Nominal
        };
        let peer = PeerStats {
            peer_last_seq: last_seq,
            frames_received: stats.frames_stepped,
            frames_rejected: rejected_total(&fc.telemetry()),
            peer_timeouts: watch.timeouts,
            peer_recoveries: watch.recoveries,
        };
        if let Some(h) = health.tick(k, last_stamp, state, peer) {
            // A refused heartbeat was never on the bus: not recorded either.
            if published.check("heartbeat", health_pub.publish(&h), &mut log) {
                health_rec.push(h);
            }
            if let Some(t) = tap.as_mut() {
                t.health(&h);
            }
        }
        let mut overrun = false;
        let mut next_k = k + 1;
        if lc.mode == Mode::Realtime {
            let end_ns = monotonic_ns();
            let next_release = release_ns + lc.frame_ns;
            if end_ns > next_release {
                overrun = true;
                stats.overruns += 1;
                // Releases that already passed are skipped (the next cycle starts at once).
                next_k = k + ((end_ns - release_ns) / lc.frame_ns).max(1);
            }
            // A cycle that answered a newer frame than its own (it woke late) has done that
            // frame's cycle too: the next one waits for the frame after it. That frame was
            // released by the clock (frame_slot), so the schedule never runs ahead of it.
            if had_frame {
                next_k = next_k.max(answered_seq.saturating_add(1));
            }
            // Every release that gets no cycle of its own is counted, never silent.
            stats.missed_releases += next_k - k - 1;
        }
        if let Some(t) = timing_rec.as_mut() {
            t.push(FswTiming {
                seq: answered_seq,
                release_jitter_ns: woke_ns.saturating_sub(release_ns),
                compute_ns,
                step_ns,
                overrun,
                had_frame,
                deadline_miss,
            });
        }
        k = next_k;
    };
    stats.end_reason = end_reason;
    stats.last_frame_t_s = last_stamp.as_secs_f64();
    stats.foreign_samples = ForeignFromPlant {
        sensor_frame: sensors.foreign(),
        plant_health: plant_health.foreign(),
    };
    stats.peer_timeouts = watch.timeouts;
    stats.peer_recoveries = watch.recoveries;
    stats.records_dropped = rec.dropped();
    let bye = health.tick(k, last_stamp, NodeState::Finished, PeerStats::default());
    if let Some(h) = bye {
        if published.check("heartbeat", health_pub.publish(&h), &mut log) {
            health_rec.push(h);
        }
        if let Some(t) = tap.as_mut() {
            t.health(&h);
        }
    }
    stats.health_records_dropped = health_rec.dropped();
    stats.ground_records_dropped = fc.ground_records_dropped();
    stats.publish_failures = published.failures;
    stats.monitor_dropped = tap.as_ref().map_or(0, |t| t.dropped());
    log.finish();
    rec.finish().map_err(|e| {
        format!(
            "fsw: record: {e} (flight stopped at t = {:.2} s)",
            last_stamp.as_secs_f64()
        )
    })?;
    health_rec.finish().map_err(|e| {
        format!(
            "fsw: health record: {e} (flight stopped at t = {:.2} s)",
            last_stamp.as_secs_f64()
        )
    })?;
    if let Some(t) = timing_rec {
        t.finish().map_err(|e| {
            format!(
                "fsw: timing record: {e} (flight stopped at t = {:.2} s)",
                last_stamp.as_secs_f64()
            )
        })?;
    }
    write_stats(out, FSW_STATS_FILE, &stats).map_err(|e| format!("fsw: {e}"))?;
    Ok(stats)
}

/// Applies the re-pin rule to `sub` (see [`Subscriber::pin_peer`]); says a new pin. Returns
/// 1 for a new pin, else 0.
fn repin<M: zulu_bus::BusMessage>(
    sub: &mut impl Subscriber<M>,
    topic: Topic,
    log: &mut EventLog,
) -> u64 {
    if sub.pin_peer() != (PeerPin::Pinned { new: true }) {
        return 0;
    }
    log.say(format!(
        "fsw: {}: the plant's publisher pinned before is gone; its one successor is pinned (a restarted plant)",
        topic.name()
    ));
    1
}

/// Says, once per topic, that samples of a foreign publisher were dropped.
fn say_first_foreign(log: &mut EventLog, topic: Topic, before: u64, now: u64) {
    if before == 0 && now > 0 {
        log.say(format!(
            "fsw: warning: a sample on {} from a publisher other than the plant's pinned one was dropped (counted in foreign_samples; said once per topic)",
            topic.name()
        ));
    }
}

/// Why a handshake could not pin its peer, for the connect-timeout error: empty unless some
/// topic had two or more publishers (none pinned: the process cannot tell which is its peer).
pub(crate) fn unpinned_why(pins: &[(Topic, PeerPin)]) -> String {
    let mut why = String::new();
    for (topic, pin) in pins {
        if let PeerPin::Unpinned { candidates } = pin {
            if *candidates > 1 {
                why.push_str(&format!(
                    "; {} had {candidates} publishers, so none was pinned (which is the peer cannot be told)",
                    topic.name()
                ));
            }
        }
    }
    why
}

/// Where a real-time sensor frame's `seq` stands, checked before the seq is used for
/// anything (choosing the frame, its deadline, the next release): the plant publishes frame
/// `j` at its release `epoch + j frame` on the shared CLOCK_MONOTONIC, never before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameSlot {
    /// Before cycle `k`'s frame: its command was due before this release (skipped).
    Late,
    /// Frame `k`, or a newer one already released (a cycle that woke late answers it).
    Due,
    /// A frame whose release is still to come: no plant can have sent it (refused). A seq
    /// far ahead would otherwise move the FSW's schedule that far.
    AheadOfClock,
}

/// The [`FrameSlot`] of a frame numbered `seq` seen at `now_ns` by cycle `k`, with frame 0
/// released at `epoch_ns` and frames `frame_ns` apart. Pure; never overflows.
///
/// ```
/// use zulu_fsw_app::{frame_slot, FrameSlot};
/// let (epoch, frame) = (1_000, 10);
/// assert_eq!(frame_slot(5, 5, 1_055, epoch, frame), FrameSlot::Due);
/// assert_eq!(frame_slot(6, 5, 1_055, epoch, frame), FrameSlot::AheadOfClock);
/// assert_eq!(frame_slot(u64::MAX, 5, 1_055, epoch, frame), FrameSlot::AheadOfClock);
/// assert_eq!(frame_slot(4, 5, 1_055, epoch, frame), FrameSlot::Late);
/// ```
pub fn frame_slot(seq: u64, k: u64, now_ns: u64, epoch_ns: u64, frame_ns: u64) -> FrameSlot {
    if seq < k {
        return FrameSlot::Late;
    }
    // The newest frame released by now; none before the epoch.
    let released = now_ns
        .checked_sub(epoch_ns)
        .map(|since| since / frame_ns.max(1));
    match released {
        Some(newest) if seq <= newest => FrameSlot::Due,
        _ => FrameSlot::AheadOfClock,
    }
}

fn rejected_total(t: &FswTelemetry) -> u64 {
    t.rejected_non_finite
        + t.rejected_out_of_range
        + t.rejected_duplicate
        + t.rejected_out_of_order
        + t.rejected_stale
}

#[cfg(test)]
mod tests {
    use super::{frame_slot, FrameSlot};

    const EPOCH_NS: u64 = 5_000_000_000;
    const FRAME_NS: u64 = 10_000_000;

    #[test]
    fn a_frame_is_due_from_its_release_and_ahead_of_the_clock_before() {
        let release = |j: u64| EPOCH_NS + j * FRAME_NS;
        assert_eq!(
            frame_slot(7, 7, release(7), EPOCH_NS, FRAME_NS),
            FrameSlot::Due
        );
        assert_eq!(
            frame_slot(7, 7, release(7) - 1, EPOCH_NS, FRAME_NS),
            FrameSlot::AheadOfClock,
            "one ns before its release no plant has sent it"
        );
        // Cycle 7 woke late: frame 9 is released and due, frame 10 not yet.
        let now = release(9) + 1;
        assert_eq!(frame_slot(9, 7, now, EPOCH_NS, FRAME_NS), FrameSlot::Due);
        assert_eq!(
            frame_slot(10, 7, now, EPOCH_NS, FRAME_NS),
            FrameSlot::AheadOfClock
        );
        assert_eq!(frame_slot(6, 7, now, EPOCH_NS, FRAME_NS), FrameSlot::Late);
    }

    #[test]
    fn far_ahead_and_before_the_epoch_nothing_is_due_and_nothing_overflows() {
        let now = EPOCH_NS + 100 * FRAME_NS;
        for seq in [u64::MAX, u64::MAX / FRAME_NS + 1, 1 << 40, 101] {
            assert_eq!(
                frame_slot(seq, 3, now, EPOCH_NS, FRAME_NS),
                FrameSlot::AheadOfClock,
                "{seq}"
            );
        }
        // At the end of time (u64 ns) the newest frame released is still finite.
        assert_eq!(
            frame_slot(u64::MAX, 3, u64::MAX, EPOCH_NS, FRAME_NS),
            FrameSlot::AheadOfClock
        );
        assert_eq!(
            frame_slot(0, 0, EPOCH_NS - 1, EPOCH_NS, FRAME_NS),
            FrameSlot::AheadOfClock,
            "before frame 0's release"
        );
        assert_eq!(frame_slot(0, 0, EPOCH_NS, EPOCH_NS, 0), FrameSlot::Due);
    }
}
