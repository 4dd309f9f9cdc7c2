//! The plant state: everything that evolves, in one `Copy` struct, so that the pure step is
//! `state -> state` and determinism is a property of this value alone.

use nalgebra::{Quaternion, Vector3};
use zulu_msgs::{ENGINE_SLOTS, RCS_JETS};

use crate::env::wind::Turbulence;
use crate::rng::Rng;

/// The continuous (integrated) part of the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// CG position, ECI (ft).
    pub r_eci_ft: Vector3<f64>,
    /// CG velocity, ECI (ft/s).
    pub v_eci_ft_s: Vector3<f64>,
    /// Attitude: the rotation from body to ECI (`v_eci = q v_body q*`), scalar first.
    pub q_body_to_eci: Quaternion<f64>,
    /// Inertial angular velocity, body axes (rad/s): what the rate gyros measure.
    pub omega_body_rad_s: Vector3<f64>,
    pub mass_slug: f64,
}

/// Engine state of one slot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EngineState {
    /// Time of the ignition command that lit this slot's engine in the flying stage.
    pub ignition_time_s: Option<f64>,
    /// Shut down by the cutoff command.
    pub cut_off: bool,
    /// Actual gimbal deflections w.r.t. body (rad) and their rates (rad/s).
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    pub pitch_rate_rad_s: f64,
    pub yaw_rate_rad_s: f64,
}

/// Which of the FSW's discrete commands the plant has acted on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Events {
    pub ignite_stage1: bool,
    pub separate_stage1: bool,
    pub ignite_stage2: bool,
    pub separate_stage2: bool,
    pub ignite_stage3: bool,
    pub cutoff: bool,
}

/// Sensor error samples held for the current frame (zero unless sensor noise is enabled).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SensorErrors {
    pub gyro_bias_rad_s: [f64; 3],
    pub accel_bias_ft_s2: [f64; 3],
    pub gyro_noise_rad_s: [f64; 3],
    pub accel_noise_ft_s2: [f64; 3],
    pub nav_euler_noise_rad: [f64; 3],
    pub nav_vel_noise_ft_s: [f64; 3],
    pub nav_alt_noise_ft: f64,
}

/// Complete plant state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Simulation time since release (s).
    pub t_s: f64,
    /// FSW frames stepped so far.
    pub frame: u64,
    /// Flying stage index: 0, 1, 2 (stage 1, 2, 3).
    pub stage: usize,
    pub body: RigidBody,
    pub engines: [EngineState; ENGINE_SLOTS],
    /// RCS throttles being applied, -1..1.
    pub rcs_throttle: [f64; RCS_JETS],
    pub events: Events,
    pub turbulence: Turbulence,
    pub wind_rng: Rng,
    pub sensor_rng: Rng,
    pub sensor_errors: SensorErrors,
    /// What the scripted faults hold between frames (`crate::faults`).
    pub faults: crate::faults::FaultState,
}

impl PlantState {
    /// True if every number that is integrated is finite.
    pub fn is_finite(&self) -> bool {
        let b = &self.body;
        b.r_eci_ft.iter().all(|x| x.is_finite())
            && b.v_eci_ft_s.iter().all(|x| x.is_finite())
            && b.q_body_to_eci.coords.iter().all(|x| x.is_finite())
            && b.omega_body_rad_s.iter().all(|x| x.is_finite())
            && b.mass_slug.is_finite()
            && b.mass_slug > 0.0
            && self
                .engines
                .iter()
                .all(|e| e.pitch_rad.is_finite() && e.yaw_rad.is_finite())
            && self.turbulence.vel_body_ft_s.iter().all(|x| x.is_finite())
            && self
                .turbulence
                .rates_body_rad_s
                .iter()
                .all(|x| x.is_finite())
    }
}
