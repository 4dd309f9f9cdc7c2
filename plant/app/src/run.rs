//! The plant process loop, thin: set up and handshake, then `loop { release; publish; wait
//! for the answer; step }` with the mode's wait strategy, then teardown. What a frame does is
//! in [`crate::cycle`], how it waits in [`crate::wait`].

use std::path::Path;

use zulu_bus::{BusNode, BusRejects};
use zulu_msgs::{ActuatorCommand, NodeId, NodeState};
use zulu_runtime::config::Mode;
use zulu_runtime::stats::{write_stats, PLANT_STATS_FILE};
pub use zulu_runtime::stats::{ForeignFromFsw, PlantStats};
use zulu_runtime::{
    by_topic, current_nice, handshake, make_realtime, next_message, pin_current_thread,
    stop_requested, Clock, EventLog, HealthReporter, LockstepPace, LoopConfig, MonitorTap,
    MonotonicClock, PeerWatch,
};

use crate::cycle::{PlantCycle, PlantEndpoints, PlantRecorders};
use crate::wait::{LockstepWait, PlantWait, RealtimeWait};
use crate::{PlantAppError, PlantModel};

/// How long the plant waits at the end for the FSW's Finished (ns).
const FSW_FINISHED_WAIT_NS: u64 = 1_000_000_000;

/// Flies `model` on `node` until the configured end; records into `out`.
pub fn run_plant<N: BusNode, M: PlantModel>(
    node: &mut N,
    model: &mut M,
    lc: &LoopConfig,
    out: &Path,
) -> Result<PlantStats, PlantAppError> {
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
    tap: Option<&mut MonitorTap>,
) -> Result<PlantStats, PlantAppError> {
    run_plant_clocked(node, model, lc, out, tap, &MonotonicClock)
}

/// As [`run_plant_tapped`], on `clock` (tests: a [`zulu_runtime::ManualClock`]; `lc`'s
/// epoch is on that clock's time line).
pub fn run_plant_clocked<N: BusNode, M: PlantModel, C: Clock>(
    node: &mut N,
    model: &mut M,
    lc: &LoopConfig,
    out: &Path,
    tap: Option<&mut MonitorTap>,
    clock: &C,
) -> Result<PlantStats, PlantAppError> {
    let mut cycle = set_up(node, model, lc, out, tap, clock)?;
    let end_reason = match lc.mode {
        Mode::Lockstep => {
            let mut wait =
                LockstepWait::new(LockstepPace::new(lc.frame_ns, lc.lockstep_speedup_max));
            let r = fly(&mut cycle, &mut wait, clock)?;
            wait.report(&mut cycle.stats);
            r
        }
        Mode::Realtime => {
            let mut wait = RealtimeWait;
            let r = fly(&mut cycle, &mut wait, clock)?;
            wait.report(&mut cycle.stats);
            r
        }
    };
    tear_down(cycle, end_reason, out, clock)
}

/// The loop: release, publish, wait for the answer, step, until the configured end or a
/// signal; the end reason.
fn fly<N: BusNode, M: PlantModel>(
    cycle: &mut PlantCycle<'_, N, M>,
    wait: &mut impl PlantWait,
    clock: &impl Clock,
) -> Result<String, PlantAppError> {
    loop {
        let release_ns = wait.release(cycle, clock);
        // After the release sleep (none unpaced), so a stop during it sends no frame.
        if stop_requested() {
            return Ok(zulu_runtime::stop_reason());
        }
        let sent = cycle.publish_frame(release_ns, clock)?;
        let answer: Option<ActuatorCommand> = wait.answer(cycle, &sent, clock)?;
        if let Some(reason) = cycle.step(&sent, answer, clock)? {
            return Ok(reason);
        }
    }
}

/// Scheduler set-up, endpoints, the start-up handshake with the FSW, the recorders.
pub(crate) fn set_up<'a, N: BusNode, M: PlantModel>(
    node: &mut N,
    model: &'a mut M,
    lc: &'a LoopConfig,
    out: &Path,
    tap: Option<&'a mut MonitorTap>,
    clock: &impl Clock,
) -> Result<PlantCycle<'a, N, M>, PlantAppError> {
    let mut stats = PlantStats::default();
    let mut log = EventLog::spawn(256).map_err(PlantAppError::EventLog)?;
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
    let mut ep = PlantEndpoints::<N>::open(node, lc)?;
    // Start-up handshake: a frame sent before the FSW subscribes would be lost, and the FSW's
    // two publishers are pinned (the only ones obeyed from now on: "Peers" in the zulu_bus
    // docs).
    let deadline = clock.now_ns() + lc.connect_timeout_ns;
    if handshake(clock, deadline, || ep.connect().then_some(())).is_none() {
        if zulu_runtime::stop_requested() {
            return Err(PlantAppError::StoppedBeforeConnect {
                reason: zulu_runtime::stop_reason(),
            });
        }
        return Err(PlantAppError::NotConnected {
            timeout_s: lc.connect_timeout_ns as f64 * 1e-9,
            why: ep.unpinned_why(),
        });
    }
    let records = PlantRecorders::spawn(out, lc.mode)?;
    Ok(PlantCycle {
        lc,
        model,
        ep,
        records,
        tap,
        log,
        stats,
        health: HealthReporter::new(NodeId::Plant, lc.health_period_frames),
        watch: PeerWatch::new(lc.watchdog_frame_ns, lc.peer_timeout_frames, clock.now_ns()),
        last_cmd: ActuatorCommand::default(),
        last_stepped: ActuatorCommand::default(),
        last_accepted: None,
        last_taken: None,
        next_progress_s: 0.0,
        k: 0,
    })
}

/// Tells the FSW the flight is over (and gives it a moment to read it), the stats, the
/// records closed and `plant_stats.json`.
pub(crate) fn tear_down<N: BusNode, M: PlantModel>(
    mut cycle: PlantCycle<'_, N, M>,
    end_reason: String,
    out: &Path,
    clock: &impl Clock,
) -> Result<PlantStats, PlantAppError> {
    let stats = &mut cycle.stats;
    stats.end_time_s = cycle.model.time_s();
    stats.end_reason = end_reason;
    stats.stop_signal = zulu_runtime::stop_signal();
    stats.rejected_total = stats.rejected.total();
    stats.peer_timeouts = cycle.watch.timeouts;
    stats.peer_recoveries = cycle.watch.recoveries;
    stats.truth_records_dropped = cycle.records.truth.dropped();
    stats.sensor_records_dropped = cycle.records.sensors.dropped();
    stats.monitor_dropped = cycle.tap.as_ref().map_or(0, |t| t.dropped());

    // A state change, so the reporter always sends it, numbered and stamped after the last
    // heartbeat.
    let peer = cycle.peer_stats(cycle.stats.rejected_total);
    let stamp = cycle.model.truth().stamp;
    if let Some(h) = cycle
        .health
        .tick(clock, cycle.k, stamp, NodeState::Finished, peer)
    {
        cycle.send_heartbeat(&h)?;
    }
    let PlantCycle {
        mut ep,
        records,
        mut log,
        mut stats,
        ..
    } = cycle;
    stats.health_records_dropped = records.health.dropped();
    let deadline = clock.now_ns() + FSW_FINISHED_WAIT_NS;
    let _ = handshake(clock, deadline, || {
        next_message(&mut ep.fsw_health, &mut ep.health_rejects, Some(&mut log))
            .filter(|h| h.state == NodeState::Finished as u8)
            .map(|_| ())
    });
    stats.bus_rejected =
        by_topic([&ep.command_rejects, &ep.health_rejects].map(|r| (r.topic(), r.counts())));
    stats.bus_rejected_total = stats.bus_rejected.values().map(BusRejects::total).sum();
    stats.foreign_samples = ep.foreign();

    log.finish();
    // The error names the file (a dead writer ends the flight) and how far the flight got.
    let stopped_at_t_s = stats.end_time_s;
    let finish = |what: &'static str| {
        move |source| PlantAppError::RecordFinish {
            what,
            stopped_at_t_s,
            source,
        }
    };
    records.truth.finish().map_err(finish("truth"))?;
    records.sensors.finish().map_err(finish("sensor"))?;
    records.health.finish().map_err(finish("health"))?;
    if let Some(t) = records.timing {
        t.finish().map_err(finish("timing"))?;
    }
    write_stats(out, PLANT_STATS_FILE, &stats)?;
    Ok(stats)
}
