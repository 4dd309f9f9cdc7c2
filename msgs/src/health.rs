use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_padding, WireCheck, WireFault};
use crate::{Padding, Time};

/// Which process a [`Health`] message comes from.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeId {
    Fsw = 1,
    Plant = 2,
}

/// What a process says of itself in [`Health::state`].
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeState {
    Starting = 0,
    Nominal = 1,
    /// Its peer has gone silent (no frame for the configured number of frames).
    PeerLost = 2,
    /// The FSW is in safe mode.
    Safe = 3,
    Finished = 4,
    Failed = 5,
}

/// Heartbeat of each process, at a low rate (and on every state change).
#[repr(C)]
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Serialize,
    Deserialize,
    FromBytes,
    IntoBytes,
    Immutable,
    KnownLayout,
)]
#[cfg_attr(
    feature = "iceoryx2",
    derive(ZeroCopySend),
    type_name("zulu_msgs::Health")
)]
pub struct Health {
    /// Heartbeat counter of this node.
    pub seq: u64,
    /// Simulation time the node has reached.
    pub stamp: Time,
    /// CLOCK_MONOTONIC at sending (ns); one clock for both processes on one machine.
    pub monotonic_ns: u64,
    /// [`NodeId`] as u8.
    pub node: u8,
    /// [`NodeState`] as u8.
    pub state: u8,
    /// Alignment gap before `peer_last_seq` (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<6>,
    /// Last sequence number received from the peer.
    pub peer_last_seq: u64,
    /// Frames received from the peer.
    pub frames_received: u64,
    /// Frames from the peer rejected by validation (all causes).
    pub frames_rejected: u64,
    /// Times the peer was declared lost.
    pub peer_timeouts: u64,
    /// Times a lost peer came back.
    pub peer_recoveries: u64,
}

impl WireCheck for Health {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_padding(self._pad0.is_zero())
    }
}
