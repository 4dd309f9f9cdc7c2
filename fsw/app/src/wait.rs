//! The FSW's wait strategies, one per mode, chosen at set-up: how a cycle is released and
//! what it wakes on. Both read time only from the injected clock.

use zulu_bus::BusNode;
use zulu_runtime::{
    poll_lockstep, poll_rt, stop_requested, Clock, PACED_FRAME_SPIN_NS, RT_PEER_NAP_NS,
};

use crate::cycle::{FswCycle, Wake, Woken};
use crate::{FlightComputer, FswAppError};

/// How the FSW waits for its next cycle.
pub trait FswWait {
    /// Waits for the next cycle's frame (or its deadline, or the plant's Finished).
    fn wait<N: BusNode, F: FlightComputer>(
        &mut self,
        cycle: &mut FswCycle<'_, N, F>,
        clock: &impl Clock,
    ) -> Result<Woken, FswAppError>;
}

/// Lockstep: the next frame as soon as it arrives (spin; naps when paced), up to the lockstep
/// frame timeout; nothing else paces the FSW.
#[derive(Debug, Default)]
pub struct LockstepWait;

impl FswWait for LockstepWait {
    fn wait<N: BusNode, F: FlightComputer>(
        &mut self,
        cycle: &mut FswCycle<'_, N, F>,
        clock: &impl Clock,
    ) -> Result<Woken, FswAppError> {
        let lc = cycle.lc;
        let deadline = clock.now_ns() + lc.watchdog_frame_ns;
        let mut failed = None;
        let wake = poll_lockstep(clock, lc, deadline, PACED_FRAME_SPIN_NS, || {
            match cycle.poll_lockstep_frame(clock) {
                Ok(w) => w,
                Err(e) => {
                    failed = Some(e);
                    Some(Wake::PlantFinished)
                }
            }
        });
        if let Some(e) = failed {
            return Err(e);
        }
        Ok(Woken {
            wake: wake.unwrap_or(Wake::Timeout),
            release_ns: lc.fsw_release_ns(cycle.k),
            // Lockstep keeps no timing record: no clock reads it would not use.
            woke_ns: 0,
        })
    }
}

/// Real time: released a lead before the plant's frame k (absolute sleep), then waiting on
/// the frame itself (spin, then naps) up to the time its command is due back at the plant:
/// the answer leaves within microseconds of the publish.
#[derive(Debug, Default)]
pub struct RealtimeWait;

impl FswWait for RealtimeWait {
    fn wait<N: BusNode, F: FlightComputer>(
        &mut self,
        cycle: &mut FswCycle<'_, N, F>,
        clock: &impl Clock,
    ) -> Result<Woken, FswAppError> {
        let lc = cycle.lc;
        let k = cycle.k;
        let release_ns = lc.fsw_release_ns(k);
        clock.sleep_until_ns(release_ns, stop_requested);
        let woke_ns = clock.now_ns();
        let spin_until = lc.frame_release_ns(k) + lc.poll_spin_ns;
        let got = poll_rt(
            clock,
            spin_until,
            lc.command_due_ns(k),
            RT_PEER_NAP_NS,
            || cycle.poll_realtime_frame(clock).transpose(),
        );
        let wake = match got {
            Some(f) => Wake::Frame(f?),
            None if cycle.ep.plant_finished(&mut cycle.log) => Wake::PlantFinished,
            None => Wake::Timeout,
        };
        Ok(Woken {
            wake,
            release_ns,
            woke_ns,
        })
    }
}
