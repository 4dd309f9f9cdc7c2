//! Where a real-time sensor frame stands against the clock, decided from its `seq` before
//! the seq is used for anything (choosing the frame, its deadline, the next release). Pure.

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
