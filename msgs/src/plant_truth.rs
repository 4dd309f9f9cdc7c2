use serde::{Deserialize, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};

#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::{check_padding, WireCheck, WireFault};
use crate::{Padding, Time, ENGINE_SLOTS, RCS_JETS};

/// Plant to ground: the true vehicle state, for logging and monitoring. The FSW never
/// subscribes to it.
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
    type_name("zulu_msgs::PlantTruth")
)]
pub struct PlantTruth {
    /// Sequence number of the sensor frame published with this state.
    pub seq: u64,
    /// Simulation time since release.
    pub stamp: Time,
    /// Stage flying: 1, 2 or 3.
    pub stage: u8,
    /// Alignment gap before `pos_eci_ft` (shared memory only; not in CDR).
    #[serde(skip)]
    pub _pad0: Padding<7>,
    /// Inertial position, ECI (ft).
    pub pos_eci_ft: [f64; 3],
    /// Inertial velocity, ECI (ft/s).
    pub vel_eci_ft_s: [f64; 3],
    /// Attitude quaternion body to ECI, scalar first (w, x, y, z).
    pub quat_body_to_eci: [f64; 4],
    /// Body rates p, q, r (rad/s).
    pub omega_body_rad_s: [f64; 3],
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub alt_ft: f64,
    /// Earth-relative speed (ft/s).
    pub vel_ft_s: f64,
    /// Inertial speed (ft/s).
    pub vel_inertial_ft_s: f64,
    pub mach: f64,
    pub qbar_psf: f64,
    /// Q-alpha: qbar times total angle of attack (psf deg).
    pub qalpha_psf_deg: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub gamma_rad: f64,
    pub heading_rad: f64,
    /// Euler angles phi, theta, psi of body w.r.t. local NED (rad).
    pub euler_rad: [f64; 3],
    pub downrange_nmi: f64,
    pub crossrange_nmi: f64,
    pub mass_slug: f64,
    /// CG location in vehicle reference axes (ft).
    pub cg_ft: [f64; 3],
    /// Principal moments Ixx, Iyy, Izz (slug ft^2).
    pub inertia_slug_ft2: [f64; 3],
    /// Thrust per engine slot (lbf).
    pub thrust_lbf: [f64; ENGINE_SLOTS],
    /// Actual gimbal pitch deflection per slot (rad).
    pub gimbal_pitch_rad: [f64; ENGINE_SLOTS],
    /// Actual gimbal yaw deflection per slot (rad).
    pub gimbal_yaw_rad: [f64; ENGINE_SLOTS],
    /// RCS jet thrust along +z body (lbf).
    pub rcs_lbf: [f64; RCS_JETS],
    /// Accelerometer specific force, body (ft/s^2), noise-free.
    pub accel_ft_s2: [f64; 3],
    /// Wind velocity in local NED at the vehicle (ft/s).
    pub wind_ned_ft_s: [f64; 3],
}

impl WireCheck for PlantTruth {
    fn wire_check(&self) -> Result<(), WireFault> {
        check_padding(self._pad0.is_zero())
    }
}
