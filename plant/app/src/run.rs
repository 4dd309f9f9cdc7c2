//! The plant's frame loop, lockstep or real time.

use std::path::Path;

use zulu_bus::{BusError, BusNode, PeerPin, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FlightPhase, Health, NodeId, NodeState, PlantTruth, SensorFrame};
use zulu_runtime::config::Mode;
use zulu_runtime::record::RecordSink;
use zulu_runtime::record_types::{record_path, stem, PlantTiming};
use zulu_runtime::stats::{write_stats, PLANT_STATS_FILE};
pub use zulu_runtime::stats::{ForeignFromFsw, PlantStats};
use zulu_runtime::{
    current_nice, handshake, make_realtime, monotonic_ns, pin_current_thread, poll_lockstep,
    poll_rt, sleep_until_ns, stop_requested, EventLog, HealthReporter, LockstepPace, LoopConfig,
    MonitorTap, PeerEvent, PeerStats, PeerWatch, PACED_ANSWER_SPIN_NS, RT_PEER_NAP_NS,
};

use crate::command_check::{check_command, Rejection};
use crate::PlantModel;

struct Endpoints<N: BusNode> {
    sensors: N::Pub<SensorFrame>,
    /// `None` on a ROS 2 bus: the ROS 2 side publishes truth there, at its rate.
    truth: Option<N::Pub<PlantTruth>>,
    health: N::Pub<Health>,
    commands: N::Sub<ActuatorCommand>,
    fsw_health: N::Sub<Health>,
}

impl<N: BusNode> Endpoints<N> {
    fn foreign(&self) -> ForeignFromFsw {
        ForeignFromFsw {
            actuator_command: self.commands.foreign(),
            fsw_health: self.fsw_health.foreign(),
        }
    }

    /// The re-pin rule on both subscriptions (see [`Subscriber::pin_peer`]), for a restarted
    /// FSW; says each new pin and returns how many there were.
    fn repin(&mut self, log: &mut EventLog) -> u64 {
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

/// Says, once per topic, that samples of a foreign publisher were dropped.
fn say_first_foreign(log: &mut EventLog, before: ForeignFromFsw, now: ForeignFromFsw) {
    for (topic, b, n) in [
        (
            Topic::ActuatorCommand,
            before.actuator_command,
            now.actuator_command,
        ),
        (Topic::FswHealth, before.fsw_health, now.fsw_health),
    ] {
        if b == 0 && n > 0 {
            log.say(format!(
                "plant: warning: a sample on {} from a publisher other than the FSW's pinned one was dropped (counted in foreign_samples; said once per topic)",
                topic.name()
            ));
        }
    }
}

/// Why a handshake could not pin its peer, for the connect-timeout error: empty unless some
/// topic had two or more publishers (none pinned: the plant cannot tell which is the FSW).
fn unpinned_why(pins: &[(Topic, PeerPin)]) -> String {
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

fn bus(e: BusError) -> String {
    e.to_string()
}

/// Flies `model` on `node` until the configured end; records into `out`.
pub fn run_plant<N: BusNode, M: PlantModel>(
    node: &mut N,
    model: &mut M,
    lc: &LoopConfig,
    out: &Path,
) -> Result<PlantStats, String> {
    run_plant_tapped(node, model, lc, out, None)
}

/// As [`run_plant`], with sensor frames, truth and heartbeats also offered to `tap` (the
/// process's ROS 2 side: it queues what is due at the `[ros2]` rates); a full tap drops and
/// counts (`PlantStats::monitor_dropped`).
pub fn run_plant_tapped<N: BusNode, M: PlantModel>(
    node: &mut N,
    model: &mut M,
    lc: &LoopConfig,
    out: &Path,
    mut tap: Option<&mut MonitorTap>,
) -> Result<PlantStats, String> {
    let mut stats = PlantStats::default();
    let mut log = EventLog::spawn(256).map_err(|e| format!("plant: event log: {e}"))?;
    pin_current_thread(lc.core, &mut stats.rt);
    if lc.mode == Mode::Realtime {
        // One step below the FSW: the plant is the other half of the hardware loop.
        make_realtime(
            (lc.fifo_priority - 1).max(1),
            lc.sched_fifo,
            lc.mlockall,
            &mut stats.rt,
        );
    } else {
        stats.rt.sched_policy = "SCHED_OTHER".into();
    }
    stats.rt.nice = current_nice();
    for w in &stats.rt.warnings {
        log.say(format!("plant: warning: {w}"));
    }
    let mut ep = Endpoints::<N> {
        commands: node.subscriber(Topic::ActuatorCommand).map_err(bus)?,
        fsw_health: node.subscriber(Topic::FswHealth).map_err(bus)?,
        sensors: node.publisher(Topic::SensorFrame).map_err(bus)?,
        truth: lc
            .bus_monitoring
            .then(|| node.publisher(Topic::PlantTruth))
            .transpose()
            .map_err(bus)?,
        health: node.publisher(Topic::PlantHealth).map_err(bus)?,
    };
    // Start-up handshake: a frame sent before the FSW subscribes would be lost, and the FSW's
    // two publishers are pinned (the only ones obeyed from now on: "Peers" in the zulu_bus
    // docs).
    let deadline = monotonic_ns() + lc.connect_timeout_ns;
    let mut pins = (
        PeerPin::Unpinned { candidates: 0 },
        PeerPin::Unpinned { candidates: 0 },
    );
    let connected = handshake(deadline, || {
        pins = (ep.commands.pin_peer(), ep.fsw_health.pin_peer());
        (ep.sensors.subscriber_count() > 0 && pins.0.is_ready() && pins.1.is_ready()).then_some(())
    });
    if connected.is_none() {
        return Err(format!(
            "plant: the FSW did not connect within {:.1} s{}",
            lc.connect_timeout_ns as f64 * 1e-9,
            unpinned_why(&[(Topic::ActuatorCommand, pins.0), (Topic::FswHealth, pins.1)])
        ));
    }
    let lossless = lc.mode == Mode::Lockstep;
    let mut truth_rec =
        RecordSink::<PlantTruth>::spawn(&record_path(out, stem::PLANT_TRUTH), 4096, lossless)
            .map_err(|e| format!("plant: cannot record into {}: {e}", out.display()))?;
    // Every other message the plant sends, for flight.mcap (one record file per topic).
    let mut sensor_rec =
        RecordSink::<SensorFrame>::spawn(&record_path(out, stem::PLANT_SENSORS), 4096, lossless)
            .map_err(|e| format!("plant: cannot record sensors: {e}"))?;
    let mut health_rec =
        RecordSink::<Health>::spawn(&record_path(out, stem::PLANT_HEALTH), 256, lossless)
            .map_err(|e| format!("plant: cannot record health: {e}"))?;
    let mut timing_rec = match lc.mode {
        Mode::Realtime => Some(
            RecordSink::<PlantTiming>::spawn(&record_path(out, stem::PLANT_TIMING), 4096, false)
                .map_err(|e| format!("plant: cannot record timing: {e}"))?,
        ),
        Mode::Lockstep => None,
    };

    let mut health = HealthReporter::new(NodeId::Plant, lc.health_period_frames);
    let mut watch = PeerWatch::new(lc.watchdog_frame_ns, lc.peer_timeout_frames, monotonic_ns());
    let mut last_cmd = ActuatorCommand::default();
    // The last command the model integrated (the held one when a step refuses).
    let mut last_stepped = ActuatorCommand::default();
    let mut last_accepted: Option<u64> = None;
    let mut last_taken: Option<ActuatorCommand> = None;
    let mut next_progress_s = 0.0;
    let mut pace = LockstepPace::new(lc.frame_ns, lc.lockstep_speedup_max);
    let mut k: u64 = 0;
    let end_reason = loop {
        let release_ns = lc.frame_release_ns(k);
        if lc.mode == Mode::Realtime {
            sleep_until_ns(release_ns, stop_requested);
        } else if let Some(p) = pace.as_mut() {
            sleep_until_ns(p.release_ns(monotonic_ns()), stop_requested);
        }
        // After the release sleep (none unpaced), so a stop during it sends no frame.
        if stop_requested() {
            break zulu_runtime::stop_reason();
        }
        let (frame, truth) = model.sensors_and_truth();
        ep.sensors.publish(&frame).map_err(bus)?;
        let published_ns = monotonic_ns();
        if let Some(p) = ep.truth.as_mut() {
            p.publish(&truth).map_err(bus)?;
        }
        sensor_rec.push(frame);
        truth_rec.push(truth);
        if let Some(t) = tap.as_mut() {
            t.sensor_frame(&frame);
            t.truth(&truth);
        }
        // Drain the FSW's heartbeats (they carry nothing the plant acts on in flight) while
        // the FSW computes its answer, not between the answer and the next frame.
        while let Ok(Some(_)) = ep.fsw_health.try_recv() {}
        if frame.stamp.as_secs_f64() >= next_progress_s {
            let phase = FlightPhase::from_u8(last_cmd.phase)
                .map(|p| p.name())
                .unwrap_or("?");
            log.say(format!(
                "zulu: t = {:7.2} s  alt = {:9.0} ft  speed = {:7.0} ft/s  phase = {phase}",
                frame.stamp.as_secs_f64(),
                truth.alt_ft,
                truth.vel_inertial_ft_s
            ));
            next_progress_s += lc.progress_period_s;
        }

        // Wait for the answer to frame k.
        let bus_err = std::cell::RefCell::new(None::<String>);
        let take = |stats: &mut PlantStats,
                    commands: &mut N::Sub<ActuatorCommand>|
         -> Option<ActuatorCommand> {
            loop {
                let cmd = match commands.try_recv() {
                    Ok(Some(c)) => c,
                    Ok(None) => return None,
                    Err(e) => {
                        *bus_err.borrow_mut() = Some(e.to_string());
                        return None;
                    }
                };
                // Lockstep: the FSW's answer to a frame the watchdog offered again (in real
                // time the FSW never answers twice: a repeat there is a rejected duplicate).
                if lc.mode == Mode::Lockstep && last_taken == Some(cmd) {
                    stats.answers_repeated += 1;
                    continue;
                }
                let verdict = check_command(&cmd, frame.seq, frame.stamp, last_accepted)
                    .and_then(|()| model.refuses(&cmd).map_or(Ok(()), Err));
                match verdict {
                    Ok(()) => return Some(cmd),
                    Err(Rejection::OutOfOrder)
                        if lc.mode == Mode::Realtime && cmd.seq < frame.seq =>
                    {
                        stats.late_commands += 1
                    }
                    Err(r) => r.count_in(&mut stats.rejected),
                }
            }
        };
        let answer = match lc.mode {
            Mode::Lockstep => loop {
                let deadline = monotonic_ns() + lc.watchdog_frame_ns;
                if let Some(c) = poll_lockstep(lc, deadline, PACED_ANSWER_SPIN_NS, || {
                    take(&mut stats, &mut ep.commands)
                }) {
                    break Some(c);
                }
                if stop_requested() || bus_err.borrow().is_some() {
                    break None;
                }
                if let Some(PeerEvent::Lost { frames }) = watch.check(monotonic_ns()) {
                    log.say(format!(
                        "plant: FSW silent for {frames} frames at t = {:.2} s: holding the last command",
                        frame.stamp.as_secs_f64()
                    ));
                }
                if watch.is_lost() {
                    // Lockstep never integrates a frame without its answer (that would make
                    // the flight depend on wall-clock stalls): it says the FSW is lost and
                    // offers frame k again, so a restarted FSW, which never saw it, picks up
                    // (its publishers pinned first, once the dead one's are gone).
                    stats.peer_repins += ep.repin(&mut log);
                    ep.sensors.publish(&frame).map_err(bus)?;
                    sensor_rec.push(frame);
                }
            },
            Mode::Realtime => {
                // The FSW is already waiting on this frame: poll for its answer right away
                // (spin, then naps), up to the time the command is due.
                let spin_until = published_ns + lc.poll_spin_ns;
                let got = poll_rt(spin_until, lc.command_due_ns(k), RT_PEER_NAP_NS, || {
                    take(&mut stats, &mut ep.commands)
                });
                if got.is_none() {
                    if let Some(PeerEvent::Lost { frames }) = watch.check(monotonic_ns()) {
                        log.say(format!(
                            "plant: FSW silent for {frames} frames at t = {:.2} s: holding the last command",
                            frame.stamp.as_secs_f64()
                        ));
                    }
                    // A restarted FSW, looked at every peer_timeout_frames frames while the
                    // FSW is lost (the re-pin reads iceoryx2's node registry).
                    let every = u64::from(lc.peer_timeout_frames.max(1));
                    if watch.is_lost() && k.is_multiple_of(every) {
                        stats.peer_repins += ep.repin(&mut log);
                    }
                }
                got
            }
        };
        if let Some(e) = bus_err.take() {
            return Err(format!("plant: {e}"));
        }
        let received_ns = monotonic_ns();
        if answer.is_some() && watch.heard(received_ns) == Some(PeerEvent::Recovered) {
            log.say(format!(
                "plant: FSW back at t = {:.2} s",
                frame.stamp.as_secs_f64()
            ));
        }
        // Real time: an answer first seen after its due time (the plant itself looked late,
        // descheduled) is too late for this frame all the same: held and counted, as a miss
        // and as a late command, so a miss never depends on when the plant got to look.
        let answer = match answer {
            Some(_) if lc.mode == Mode::Realtime && received_ns > lc.command_due_ns(k) => {
                stats.late_commands += 1;
                None
            }
            a => a,
        };
        let cmd = match answer {
            Some(c) => {
                last_accepted = Some(c.seq);
                last_taken = Some(c);
                last_cmd = c;
                stats.commands_accepted += 1;
                c
            }
            None if stop_requested() => break zulu_runtime::stop_reason(),
            None => {
                stats.held_frames += 1;
                if lc.mode == Mode::Realtime {
                    stats.deadline_misses += 1;
                }
                last_cmd
            }
        };
        if let Some(t) = timing_rec.as_mut() {
            t.push(PlantTiming {
                seq: frame.seq,
                publish_late_ns: published_ns.saturating_sub(release_ns),
                sensor_to_command_ns: if answer.is_some() {
                    (received_ns - published_ns) as i64
                } else {
                    -1
                },
                deadline_miss: answer.is_none(),
            });
        }
        let state = if watch.is_lost() {
            NodeState::PeerLost
        } else {
            NodeState::Nominal
        };
        let peer = PeerStats {
            peer_last_seq: last_accepted.unwrap_or(0),
            frames_received: stats.commands_accepted,
            frames_rejected: stats.rejected.total(),
            peer_timeouts: watch.timeouts,
            peer_recoveries: watch.recoveries,
        };
        if let Some(h) = health.tick(k, frame.stamp, state, peer) {
            ep.health.publish(&h).map_err(bus)?;
            health_rec.push(h);
            if let Some(t) = tap.as_mut() {
                t.health(&h);
            }
        }

        let foreign = ep.foreign();
        if foreign != stats.foreign_samples {
            say_first_foreign(&mut log, stats.foreign_samples, foreign);
            stats.foreign_samples = foreign;
        }

        // Never integrated below ground: the frame is answered and recorded, the flight ends.
        if truth.alt_ft < 0.0 {
            break format!("below ground (alt {:.0} ft, ground impact)", truth.alt_ft);
        }
        // The command passed the model's own check (`refuses`), so the step refuses it only
        // if the model changed its mind (or the state would stop being finite): counted, and
        // the frame flown with the command the model last took, as a held command.
        if let Err(e) = model.step_frame(&cmd) {
            stats.step_refusals += 1;
            if stats.step_refusals == 1 {
                log.say(format!(
                    "plant: frame {k}: the model refused the command ({e}): holding the last one it took"
                ));
            }
            last_cmd = last_stepped;
            model
                .step_frame(&last_stepped)
                .map_err(|e| format!("plant: frame {k}: even the held command: {e}"))?;
        } else {
            last_stepped = cmd;
        }
        stats.frames += 1;
        k += 1;
        if cmd.cutoff && stats.insertion_time_s.is_none() {
            stats.insertion_time_s = Some(frame.stamp.as_secs_f64());
        }
        let t = model.time_s();
        if t >= lc.duration_s - 1e-9 {
            break format!("duration {:.2} s reached", lc.duration_s);
        }
        if let Some(t_ins) = stats.insertion_time_s {
            if t >= t_ins + lc.coast_after_insertion_s - 1e-9 {
                break format!("orbit insertion at {t_ins:.2} s");
            }
        }
    };
    stats.end_time_s = model.time_s();
    stats.end_reason = end_reason;
    stats.rejected_total = stats.rejected.total();
    stats.peer_timeouts = watch.timeouts;
    stats.peer_recoveries = watch.recoveries;
    if let Some(p) = &pace {
        stats.pace_period_ns = p.period_ns();
        stats.pace_reanchors = p.reanchors;
    }
    stats.truth_records_dropped = truth_rec.dropped();
    stats.sensor_records_dropped = sensor_rec.dropped();
    stats.monitor_dropped = tap.as_ref().map_or(0, |t| t.dropped());

    // Tell the FSW the flight is over and give it a moment to read it. A state change, so
    // the reporter always sends it, numbered and stamped after the last heartbeat.
    let peer = PeerStats {
        peer_last_seq: last_accepted.unwrap_or(0),
        frames_received: stats.commands_accepted,
        frames_rejected: stats.rejected_total,
        peer_timeouts: watch.timeouts,
        peer_recoveries: watch.recoveries,
    };
    let finished = health.tick(k, model.truth().stamp, NodeState::Finished, peer);
    if let Some(h) = finished {
        ep.health.publish(&h).map_err(bus)?;
        health_rec.push(h);
        if let Some(t) = tap.as_mut() {
            t.health(&h);
        }
    }
    stats.health_records_dropped = health_rec.dropped();
    let deadline = monotonic_ns() + 1_000_000_000;
    let _ = handshake(deadline, || match ep.fsw_health.try_recv() {
        Ok(Some(h)) if h.state == NodeState::Finished as u8 => Some(()),
        Ok(_) => None,
        Err(_) => Some(()),
    });
    stats.foreign_samples = ep.foreign();

    log.finish();
    truth_rec.finish().map_err(|e| {
        format!(
            "plant: truth record: {e} (flight stopped at t = {:.2} s)",
            stats.end_time_s
        )
    })?;
    sensor_rec.finish().map_err(|e| {
        format!(
            "plant: sensor record: {e} (flight stopped at t = {:.2} s)",
            stats.end_time_s
        )
    })?;
    health_rec.finish().map_err(|e| {
        format!(
            "plant: health record: {e} (flight stopped at t = {:.2} s)",
            stats.end_time_s
        )
    })?;
    if let Some(t) = timing_rec {
        t.finish().map_err(|e| {
            format!(
                "plant: timing record: {e} (flight stopped at t = {:.2} s)",
                stats.end_time_s
            )
        })?;
    }
    write_stats(out, PLANT_STATS_FILE, &stats).map_err(|e| format!("plant: {e}"))?;
    Ok(stats)
}
