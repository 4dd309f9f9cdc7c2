use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_flags, check_padding, WireCheck, WireFault};
use crate::{Flag, Padding, Time, ENGINE_SLOTS};

/// Plant to FSW, once per FSW frame: what the flight computer's sensors read.
///
/// Body axes are the seed's: x forward along the vehicle axis, y right, z down. The
/// navigation solution is relative to the local NED frame at the vehicle's geodetic position.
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
    type_name("zulu_msgs::SensorFrame")
)]
pub struct SensorFrame {
    /// Frame counter k, strictly increasing by one per FSW frame; the command answers it.
    pub seq: u64,
    /// Simulation time of the sample (since release).
    pub stamp: Time,
    /// Rate gyros, body p, q, r (rad/s).
    pub gyro_rate_rad_s: [f64; 3],
    /// Accelerometer specific force at its location (-225, 0, 0) ft, body axes (ft/s^2);
    /// includes the lever-arm terms (seed Fig. 3.4).
    pub accel_specific_force_ft_s2: [f64; 3],
    /// Navigation attitude: Euler angles phi, theta, psi of body w.r.t. local NED (rad).
    pub nav_euler_rad: [f64; 3],
    /// Navigation earth-relative velocity in local NED (ft/s).
    pub nav_vel_ned_ft_s: [f64; 3],
    /// Geodetic latitude (rad).
    pub nav_lat_rad: f64,
    /// Longitude (rad).
    pub nav_lon_rad: f64,
    /// Altitude above the reference ellipsoid/sphere (ft).
    pub nav_alt_ft: f64,
    /// Flight-path angle gamma of the earth-relative velocity (rad).
    pub nav_gamma_rad: f64,
    /// Flight direction (heading of the earth-relative velocity, from north) (rad).
    pub nav_heading_rad: f64,
    /// Gimbal position feedback, pitch deflection of each engine slot w.r.t. body (rad).
    pub gimbal_pitch_rad: [f64; ENGINE_SLOTS],
    /// Gimbal position feedback, yaw deflection of each engine slot w.r.t. body (rad).
    pub gimbal_yaw_rad: [f64; ENGINE_SLOTS],
    /// Engine running (thrust above the ignition threshold), per slot.
    pub engine_on: [Flag; ENGINE_SLOTS],
    /// Stage currently flying: 1, 2 or 3.
    pub stage: u8,
    /// Alignment gap to the 8-byte size (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<4>,
}

impl WireCheck for SensorFrame {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_flags(&self.engine_on)?;
        check_padding(self._pad0.is_zero())
    }
}
