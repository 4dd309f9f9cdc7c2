//! Heartbeats: every `period` frames and on every state change.

use zulu_msgs::{Health, NodeId, NodeState, Time};

/// Builds the `Health` messages of one process.
#[derive(Debug, Clone)]
pub struct HealthReporter {
    node: NodeId,
    period_frames: u64,
    seq: u64,
    state: NodeState,
    last_frame: Option<u64>,
}

/// The peer statistics a heartbeat carries.
#[derive(Debug, Clone, Copy, Default)]
pub struct PeerStats {
    pub peer_last_seq: u64,
    pub frames_received: u64,
    pub frames_rejected: u64,
    pub peer_timeouts: u64,
    pub peer_recoveries: u64,
}

impl HealthReporter {
    pub fn new(node: NodeId, period_frames: u32) -> Self {
        Self {
            node,
            period_frames: period_frames.max(1) as u64,
            seq: 0,
            state: NodeState::Starting,
            last_frame: None,
        }
    }

    pub fn state(&self) -> NodeState {
        self.state
    }

    /// The heartbeat to send at `frame`, if one is due (period elapsed or state changed),
    /// stamped with `clock` (read only when one is due).
    pub fn tick(
        &mut self,
        clock: &impl crate::Clock,
        frame: u64,
        stamp: Time,
        state: NodeState,
        stats: PeerStats,
    ) -> Option<Health> {
        let changed = state != self.state;
        let due = match self.last_frame {
            None => true,
            Some(f) => frame >= f + self.period_frames,
        };
        if !changed && !due {
            return None;
        }
        self.state = state;
        self.last_frame = Some(frame);
        self.seq += 1;
        Some(Health {
            seq: self.seq,
            stamp,
            monotonic_ns: clock.now_ns(),
            node: self.node as u8,
            state: state as u8,
            _pad0: zulu_msgs::Padding::ZERO,
            peer_last_seq: stats.peer_last_seq,
            frames_received: stats.frames_received,
            frames_rejected: stats.frames_rejected,
            peer_timeouts: stats.peer_timeouts,
            peer_recoveries: stats.peer_recoveries,
        })
    }
}
