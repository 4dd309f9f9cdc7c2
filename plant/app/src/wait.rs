//! The plant's wait strategies, one per mode, chosen at set-up: when frame k is released and
//! how the plant waits for the FSW's answer to it. Both read time only from the injected
//! clock.

use zulu_bus::BusNode;
use zulu_msgs::ActuatorCommand;
use zulu_runtime::stats::PlantStats;
use zulu_runtime::{
    poll_lockstep, poll_rt, stop_requested, Clock, LockstepPace, PACED_ANSWER_SPIN_NS,
    RT_PEER_NAP_NS,
};

use crate::cycle::{PlantCycle, Sent};
use crate::{PlantAppError, PlantModel};

/// How the plant releases its frames and waits for the answers.
pub trait PlantWait {
    /// Waits for frame k's release; its release time.
    fn release<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &PlantCycle<'_, N, M>,
        clock: &impl Clock,
    ) -> u64;
    /// Waits for the FSW's answer to `sent`; `None`: none by the wait's deadline (or a stop).
    fn answer<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &mut PlantCycle<'_, N, M>,
        sent: &Sent,
        clock: &impl Clock,
    ) -> Result<Option<ActuatorCommand>, PlantAppError>;
    /// What the strategy has to say in the stats at the end.
    fn report(&self, _stats: &mut PlantStats) {}
}

/// Lockstep: frame k is released as soon as frame k-1 is integrated (paced: no sooner than
/// one paced frame after it, `run.lockstep_speedup_max`), and the plant waits as long as the
/// FSW takes: it never integrates a frame without its answer.
#[derive(Debug)]
pub struct LockstepWait {
    pace: Option<LockstepPace>,
}

impl LockstepWait {
    pub fn new(pace: Option<LockstepPace>) -> Self {
        Self { pace }
    }
}

impl PlantWait for LockstepWait {
    fn release<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &PlantCycle<'_, N, M>,
        clock: &impl Clock,
    ) -> u64 {
        if let Some(p) = self.pace.as_mut() {
            clock.sleep_until_ns(p.release_ns(clock.now_ns()), stop_requested);
        }
        cycle.lc.frame_release_ns(cycle.k)
    }

    fn answer<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &mut PlantCycle<'_, N, M>,
        sent: &Sent,
        clock: &impl Clock,
    ) -> Result<Option<ActuatorCommand>, PlantAppError> {
        let lc = cycle.lc;
        loop {
            let deadline = clock.now_ns() + lc.watchdog_frame_ns;
            let got = poll_lockstep(clock, lc, deadline, PACED_ANSWER_SPIN_NS, || {
                cycle.poll_command(&sent.frame).transpose()
            });
            if let Some(c) = got {
                return c.map(Some);
            }
            if stop_requested() {
                return Ok(None);
            }
            cycle.check_peer(&sent.frame, clock);
            if cycle.watch.is_lost() {
                // Integrating a frame without its answer would make the flight depend on
                // wall-clock stalls: the plant says the FSW is lost and offers frame k again,
                // so a restarted FSW, which never saw it, picks up (its publishers pinned
                // first, once the dead one's are gone).
                cycle.repin_if_lost();
                cycle.offer_again(&sent.frame)?;
            }
        }
    }

    fn report(&self, stats: &mut PlantStats) {
        if let Some(p) = &self.pace {
            stats.pace_period_ns = p.period_ns();
            stats.pace_reanchors = p.reanchors;
        }
    }
}

/// Real time: frame k is released at `epoch + k dt` (absolute sleep); the FSW is already
/// waiting on it, so the plant polls for the answer right away (spin, then naps) up to the
/// time the command is due, and holds the last command past it.
#[derive(Debug, Default)]
pub struct RealtimeWait;

impl PlantWait for RealtimeWait {
    fn release<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &PlantCycle<'_, N, M>,
        clock: &impl Clock,
    ) -> u64 {
        let release_ns = cycle.lc.frame_release_ns(cycle.k);
        clock.sleep_until_ns(release_ns, stop_requested);
        release_ns
    }

    fn answer<N: BusNode, M: PlantModel>(
        &mut self,
        cycle: &mut PlantCycle<'_, N, M>,
        sent: &Sent,
        clock: &impl Clock,
    ) -> Result<Option<ActuatorCommand>, PlantAppError> {
        let lc = cycle.lc;
        let spin_until = sent.published_ns + lc.poll_spin_ns;
        let due = lc.command_due_ns(cycle.k);
        match poll_rt(clock, spin_until, due, RT_PEER_NAP_NS, || {
            cycle.poll_command(&sent.frame).transpose()
        }) {
            Some(c) => c.map(Some),
            None => {
                cycle.check_peer(&sent.frame, clock);
                // A restarted FSW, looked at every peer_timeout_frames frames while it is
                // lost (the re-pin reads iceoryx2's node registry).
                if cycle
                    .k
                    .is_multiple_of(u64::from(lc.peer_timeout_frames.max(1)))
                {
                    cycle.repin_if_lost();
                }
                Ok(None)
            }
        }
    }
}
