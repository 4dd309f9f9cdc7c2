//! The FSW process loop, thin: set up and handshake, then `loop { wait; cycle.step }` with
//! the mode's wait strategy, then teardown. What a cycle does is in [`crate::cycle`], how it
//! waits in [`crate::wait`].

use std::path::Path;

use zulu_bus::{BusNode, BusRejects};
use zulu_msgs::{NodeId, NodeState};
use zulu_runtime::config::Mode;
use zulu_runtime::stats::{write_stats, FSW_STATS_FILE};
pub use zulu_runtime::stats::{ForeignFromPlant, FswStats};
use zulu_runtime::{
    by_topic, current_nice, handshake, make_realtime, pin_current_thread, stop_requested, Clock,
    EventLog, HealthReporter, LoopConfig, MonitorTap, MonotonicClock, PeerStats, PeerWatch,
};

use crate::cycle::{FswCycle, FswEndpoints, FswRecorders, Published};
use crate::wait::{FswWait, LockstepWait, RealtimeWait};
use crate::{FlightComputer, FswAppError, Reoffers};

/// Runs `fc` on `node` until the plant says the flight is over, or a signal; records into `out`.
pub fn run_fsw<N: BusNode, F: FlightComputer>(
    node: &mut N,
    fc: &mut F,
    lc: &LoopConfig,
    out: &Path,
) -> Result<FswStats, FswAppError> {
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
    tap: Option<&mut MonitorTap>,
) -> Result<FswStats, FswAppError> {
    run_fsw_clocked(node, fc, lc, out, tap, &MonotonicClock)
}

/// As [`run_fsw_tapped`], on `clock` (tests: a [`zulu_runtime::ManualClock`]; `lc`'s epoch
/// is on that clock's time line).
pub fn run_fsw_clocked<N: BusNode, F: FlightComputer, C: Clock>(
    node: &mut N,
    fc: &mut F,
    lc: &LoopConfig,
    out: &Path,
    tap: Option<&mut MonitorTap>,
    clock: &C,
) -> Result<FswStats, FswAppError> {
    let mut cycle = set_up(node, fc, lc, out, tap, clock)?;
    let end_reason = match lc.mode {
        Mode::Lockstep => fly(&mut cycle, LockstepWait, clock)?,
        Mode::Realtime => fly(&mut cycle, RealtimeWait, clock)?,
    };
    tear_down(cycle, end_reason, out, clock)
}

/// The loop: wait, step, until the flight is over or a signal; the end reason.
fn fly<N: BusNode, F: FlightComputer>(
    cycle: &mut FswCycle<'_, N, F>,
    mut wait: impl FswWait,
    clock: &impl Clock,
) -> Result<String, FswAppError> {
    loop {
        if stop_requested() {
            return Ok(zulu_runtime::stop_reason());
        }
        let woken = wait.wait(cycle, clock)?;
        if let Some(reason) = cycle.step(woken, clock)? {
            return Ok(reason);
        }
    }
}

/// Scheduler set-up, endpoints, the start-up handshake with the plant, the recorders.
pub(crate) fn set_up<'a, N: BusNode, F: FlightComputer>(
    node: &mut N,
    fc: &'a mut F,
    lc: &'a LoopConfig,
    out: &Path,
    tap: Option<&'a mut MonitorTap>,
    clock: &impl Clock,
) -> Result<FswCycle<'a, N, F>, FswAppError> {
    if crate::cycle::stall_requested(lc) && !cfg!(feature = "fault-injection") {
        return Err(FswAppError::FaultInjectionNotBuilt);
    }
    let mut stats = FswStats::default();
    let mut log = EventLog::spawn(256).map_err(FswAppError::EventLog)?;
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
    let mut ep = FswEndpoints::<N>::open(node, lc)?;
    // Start-up handshake: the plant's subscriber is there and its two publishers are pinned
    // (the only ones obeyed from now on: "Peers" in the zulu_bus docs).
    let deadline = clock.now_ns() + lc.connect_timeout_ns;
    if handshake(clock, deadline, || ep.connect().then_some(())).is_none() {
        if zulu_runtime::stop_requested() {
            return Err(FswAppError::StoppedBeforeConnect {
                reason: zulu_runtime::stop_reason(),
            });
        }
        return Err(FswAppError::NotConnected {
            timeout_s: lc.connect_timeout_ns as f64 * 1e-9,
            why: ep.unpinned_why(),
        });
    }
    let records = FswRecorders::spawn(out, lc.mode)?;
    Ok(FswCycle {
        lc,
        fc,
        ep,
        records,
        tap,
        log,
        stats,
        health: HealthReporter::new(NodeId::Fsw, lc.health_period_frames),
        watch: PeerWatch::new(lc.watchdog_frame_ns, lc.peer_timeout_frames, clock.now_ns()),
        published: Published::default(),
        #[cfg(feature = "fault-injection")]
        stall: crate::cycle::Stall::new(lc),
        k: 0,
        last_seq: 0,
        last_stamp: zulu_msgs::Time::default(),
        empty_polls: 0,
        reoffers: Reoffers::default(),
    })
}

/// The last heartbeat (Finished), the stats, the records closed and `fsw_stats.json`.
pub(crate) fn tear_down<N: BusNode, F: FlightComputer>(
    mut cycle: FswCycle<'_, N, F>,
    end_reason: String,
    out: &Path,
    clock: &impl Clock,
) -> Result<FswStats, FswAppError> {
    cycle.stats.end_reason = end_reason;
    cycle.stats.stop_signal = zulu_runtime::stop_signal();
    cycle.stats.last_frame_t_s = cycle.last_stamp.as_secs_f64();
    cycle.stats.peer_timeouts = cycle.watch.timeouts;
    cycle.stats.peer_recoveries = cycle.watch.recoveries;
    cycle.stats.records_dropped = cycle.records.rec.dropped();
    cycle.stats.foreign_samples = cycle.ep.foreign();
    let bye = cycle.health.tick(
        clock,
        cycle.k,
        cycle.last_stamp,
        NodeState::Finished,
        PeerStats::default(),
    );
    if let Some(h) = bye {
        cycle.send_heartbeat(&h);
    }
    let FswCycle {
        fc,
        ep,
        records,
        log,
        mut stats,
        published,
        tap,
        ..
    } = cycle;
    stats.health_records_dropped = records.health.dropped();
    stats.ground_records_dropped = fc.ground_records_dropped();
    stats.publish_failures = published.failures;
    stats.monitor_dropped = tap.as_ref().map_or(0, |t| t.dropped());
    stats.bus_rejected = by_topic(
        [&ep.sensor_rejects, &ep.health_rejects]
            .map(|r| (r.topic(), r.counts()))
            .into_iter()
            .chain(fc.inbound_rejected()),
    );
    stats.bus_rejected_total = stats.bus_rejected.values().map(BusRejects::total).sum();
    log.finish();
    // The error names the file (a dead writer ends the flight) and how far the flight got.
    let stopped_at_t_s = stats.last_frame_t_s;
    let finish = |what: &'static str| {
        move |source| FswAppError::RecordFinish {
            what,
            stopped_at_t_s,
            source,
        }
    };
    records.rec.finish().map_err(finish("flight"))?;
    records.health.finish().map_err(finish("health"))?;
    if let Some(t) = records.timing {
        t.finish().map_err(finish("timing"))?;
    }
    write_stats(out, FSW_STATS_FILE, &stats)?;
    Ok(stats)
}
