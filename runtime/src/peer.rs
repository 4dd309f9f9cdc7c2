//! Detects a peer that went silent (killed, hung) and one that came back.

/// What changed about the peer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerEvent {
    /// Silent for `frames` frame lengths.
    Lost { frames: u32 },
    /// Heard again after having been lost.
    Recovered,
}

/// Silence watchdog: a peer is lost after `timeout_frames` frame lengths without a valid
/// frame from it.
#[derive(Debug, Clone)]
pub struct PeerWatch {
    frame_ns: u64,
    timeout_frames: u32,
    last_heard_ns: u64,
    lost: bool,
    pub timeouts: u64,
    pub recoveries: u64,
}

impl PeerWatch {
    /// `frame_ns`: wall-clock length of one frame (the frame period in real time, the
    /// lockstep frame timeout in lockstep).
    pub fn new(frame_ns: u64, timeout_frames: u32, now_ns: u64) -> Self {
        Self {
            frame_ns: frame_ns.max(1),
            timeout_frames,
            last_heard_ns: now_ns,
            lost: false,
            timeouts: 0,
            recoveries: 0,
        }
    }

    /// A valid frame arrived from the peer.
    pub fn heard(&mut self, now_ns: u64) -> Option<PeerEvent> {
        self.last_heard_ns = now_ns;
        if self.lost {
            self.lost = false;
            self.recoveries += 1;
            return Some(PeerEvent::Recovered);
        }
        None
    }

    /// Frame lengths since the peer was last heard.
    pub fn silent_frames(&self, now_ns: u64) -> u64 {
        now_ns.saturating_sub(self.last_heard_ns) / self.frame_ns
    }

    /// Checks the silence; reports the loss once.
    pub fn check(&mut self, now_ns: u64) -> Option<PeerEvent> {
        let frames = self.silent_frames(now_ns);
        if !self.lost && frames >= self.timeout_frames as u64 {
            self.lost = true;
            self.timeouts += 1;
            return Some(PeerEvent::Lost {
                frames: frames as u32,
            });
        }
        None
    }

    pub fn is_lost(&self) -> bool {
        self.lost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lost_after_timeout_frames_then_recovered() {
        let mut w = PeerWatch::new(10, 3, 0);
        assert_eq!(w.check(29), None);
        assert_eq!(w.check(30), Some(PeerEvent::Lost { frames: 3 }));
        assert_eq!(w.check(50), None, "a loss is reported once");
        assert_eq!(w.heard(60), Some(PeerEvent::Recovered));
        assert_eq!(w.heard(61), None);
        assert_eq!((w.timeouts, w.recoveries), (1, 1));
    }
}
