//! `Plant`: the API the plant process calls. One FSW frame per [`Plant::step_frame`]: the
//! command is validated (a bad one is an `Err` and nothing changes), its events are applied,
//! then the frame is integrated as `ceil(frame / substep)` equal RK4 substeps.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use zulu_msgs::{ActuatorCommand, PlantTruth, SensorFrame, ENGINE_SLOTS, RCS_JETS};

use crate::config::PlantConfig;
use crate::dynamics::{self, StepInput};
use crate::env::earth::{self, Geodetic};
use crate::env::wind::Turbulence;
use crate::error::PlantError;
use crate::events::{apply_events, engines_at_mount};
use crate::model::Model;
use crate::rng::Rng;
use crate::sensors;
use crate::state::{Events, PlantState, RigidBody, SensorErrors};
use crate::vehicle_model::VehicleModel;

/// Tolerance on a gimbal command beyond the actuator travel (rad): the FSW clips to the
/// travel, this only absorbs its rounding.
const GIMBAL_CMD_TOLERANCE_RAD: f64 = 1e-6;

/// The simulated vehicle, stepped one FSW frame at a time.
#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    state: PlantState,
    frame_dt_s: f64,
    substeps: u32,
}

/// The release state of a model (t = 0): the release point and velocity of the vehicle data,
/// stage-1 engines unlit at their mounts, sensor biases drawn from the sensor seed.
pub fn initial_state(model: &Model) -> PlantState {
    let rel = &dispersed_release(model);
    let r_ecef = earth::geodetic_to_ecef(Geodetic {
        lat_rad: rel.lat_rad,
        lon_rad: rel.lon_rad,
        alt_ft: rel.alt_ft,
    });
    let c_ned_ecef = earth::dcm_ned_from_ecef(rel.lat_rad, rel.lon_rad);
    let (sg, cg) = rel.gamma_rad.sin_cos();
    let (sh, ch) = rel.heading_rad.sin_cos();
    let v_ned = Vector3::new(cg * ch, cg * sh, -sg) * rel.speed_ft_s;
    let w_e = Vector3::new(0.0, 0.0, model.omega_earth_rad_s);
    // ECI = ECEF at t = 0.
    let v_eci = c_ned_ecef.transpose() * v_ned + w_e.cross(&r_ecef);
    let c_body_ecef = sensors::dcm_body_from_ned(&rel.euler_rad) * c_ned_ecef;
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        c_body_ecef.transpose(),
    ));
    let mut sensor_rng = Rng::new(model.config.sensors.seed);
    let mut errors = SensorErrors::default();
    let sc = &model.config.sensors;
    if sc.enabled {
        for k in 0..3 {
            errors.gyro_bias_rad_s[k] = sc.gyro_bias_rad_s * sensor_rng.gaussian();
            errors.accel_bias_ft_s2[k] = sc.accel_bias_ft_s2 * sensor_rng.gaussian();
        }
    }
    let mut s = PlantState {
        t_s: 0.0,
        frame: 0,
        stage: 0,
        body: RigidBody {
            r_eci_ft: r_ecef,
            v_eci_ft_s: v_eci,
            q_body_to_eci: *q.quaternion(),
            omega_body_rad_s: Vector3::from(rel.omega_body_rad_s),
            mass_slug: rel.mass_slug,
        },
        engines: engines_at_mount(model, 0),
        rcs_throttle: [0.0; RCS_JETS],
        events: Events::default(),
        turbulence: Turbulence::default(),
        wind_rng: Rng::new(model.config.wind.turbulence.seed),
        sensor_rng,
        sensor_errors: errors,
        faults: crate::faults::FaultState::new(model.config.sensors.seed),
    };
    draw_sensor_noise(model, &mut s);
    advance_faults(model, &mut s);
    s
}

/// The vehicle data's release state with `dispersions.release` added, each offset only when
/// non-zero (an undispersed release is bit for bit the data's). Heading and gamma turn the
/// body with the velocity (the angle of attack kept), `alpha_offset_deg` pitches the body.
fn dispersed_release(model: &Model) -> crate::vehicle_model::ReleaseModel {
    let mut rel = model.vehicle.release;
    let d = &model.config.dispersions.release;
    if d.alt_offset_ft != 0.0 {
        rel.alt_ft += d.alt_offset_ft;
    }
    if d.speed_offset_ft_s != 0.0 {
        rel.speed_ft_s += d.speed_offset_ft_s;
    }
    if d.lat_offset_deg != 0.0 {
        rel.lat_rad += d.lat_offset_deg.to_radians();
    }
    if d.gamma_offset_deg != 0.0 {
        rel.gamma_rad += d.gamma_offset_deg.to_radians();
        rel.euler_rad[1] += d.gamma_offset_deg.to_radians();
    }
    if d.alpha_offset_deg != 0.0 {
        rel.euler_rad[1] += d.alpha_offset_deg.to_radians();
    }
    if d.heading_offset_deg != 0.0 {
        rel.heading_rad += d.heading_offset_deg.to_radians();
        rel.euler_rad[2] += d.heading_offset_deg.to_radians();
    }
    for k in 0..3 {
        if d.rates_offset_rad_s[k] != 0.0 {
            rel.omega_body_rad_s[k] += d.rates_offset_rad_s[k];
        }
    }
    rel
}

/// The faults' state at the state's time: what a fault starting now holds, the bursts'
/// noise. Nothing happens without faults.
fn advance_faults(model: &Model, s: &mut PlantState) {
    let faults = &model.config.faults;
    if faults.is_empty() {
        return;
    }
    let clean = crate::faults::needs_capture(faults, &s.faults, s.t_s)
        .then(|| sensors::sensors_without_faults(model, s));
    let mut fs = s.faults;
    crate::faults::advance(faults, &mut fs, s.t_s, clean.as_ref());
    s.faults = fs;
}

/// Fresh white-noise samples for the next sensor frame (no draw when noise is off).
fn draw_sensor_noise(model: &Model, s: &mut PlantState) {
    let c = &model.config.sensors;
    if !c.enabled {
        return;
    }
    let e = &mut s.sensor_errors;
    let r = &mut s.sensor_rng;
    for k in 0..3 {
        e.gyro_noise_rad_s[k] = c.gyro_noise_rad_s * r.gaussian();
        e.accel_noise_ft_s2[k] = c.accel_noise_ft_s2 * r.gaussian();
        e.nav_euler_noise_rad[k] = c.nav_attitude_noise_rad * r.gaussian();
        e.nav_vel_noise_ft_s[k] = c.nav_velocity_noise_ft_s * r.gaussian();
    }
    e.nav_alt_noise_ft = c.nav_altitude_noise_ft * r.gaussian();
}

/// Checks every number of a command: finite, RCS within -1..1, gimbals within the travel of
/// the engines on their slots in the flying configuration (a slot without an engine: within
/// +/- 90 deg).
pub fn validate_command(
    model: &Model,
    stage: usize,
    cmd: &ActuatorCommand,
) -> Result<(), PlantError> {
    let fields: [(&'static str, &[f64]); 3] = [
        ("gimbal_pitch_cmd_rad", &cmd.gimbal_pitch_cmd_rad),
        ("gimbal_yaw_cmd_rad", &cmd.gimbal_yaw_cmd_rad),
        ("rcs_throttle", &cmd.rcs_throttle),
    ];
    for (field, values) in fields {
        for (index, &value) in values.iter().enumerate() {
            if !value.is_finite() {
                return Err(PlantError::NonFiniteCommand {
                    field,
                    index,
                    value,
                });
            }
        }
    }
    for (index, &value) in cmd.rcs_throttle.iter().enumerate() {
        if !(-1.0..=1.0).contains(&value) {
            return Err(PlantError::CommandOutOfRange {
                field: "rcs_throttle",
                index,
                value,
                min: -1.0,
                max: 1.0,
            });
        }
    }
    for slot in 0..ENGINE_SLOTS {
        let (pitch_range, yaw_range) = match model.engine(stage, slot) {
            Some((_, e)) => {
                let d = e.max_deflection_rad + GIMBAL_CMD_TOLERANCE_RAD;
                (
                    (e.mount_pitch_rad - d, e.mount_pitch_rad + d),
                    (e.mount_yaw_rad - d, e.mount_yaw_rad + d),
                )
            }
            None => {
                let d = std::f64::consts::FRAC_PI_2;
                ((-d, d), (-d, d))
            }
        };
        for (field, value, (min, max)) in [
            (
                "gimbal_pitch_cmd_rad",
                cmd.gimbal_pitch_cmd_rad[slot],
                pitch_range,
            ),
            (
                "gimbal_yaw_cmd_rad",
                cmd.gimbal_yaw_cmd_rad[slot],
                yaw_range,
            ),
        ] {
            if !(min..=max).contains(&value) {
                return Err(PlantError::CommandOutOfRange {
                    field,
                    index: slot,
                    value,
                    min,
                    max,
                });
            }
        }
    }
    Ok(())
}

impl Plant {
    /// A plant flying the `zulu_vehicle` data set, stepped in frames of `frame_dt_s`.
    ///
    /// ```
    /// let v = zulu_vehicle::VehicleData::embedded().unwrap();
    /// let p = zulu_plant::Plant::new(v, zulu_plant::PlantConfig::default(), 0.01).unwrap();
    /// assert_eq!(p.sensors().stage, 1);
    /// assert!((p.sensors().nav_alt_ft - 43_031.0).abs() < 1e-6);
    /// ```
    pub fn new(
        vehicle: zulu_vehicle::VehicleData,
        config: PlantConfig,
        frame_dt_s: f64,
    ) -> Result<Plant, PlantError> {
        Self::from_model(
            crate::from_vehicle_data::vehicle_model(&vehicle)?,
            config,
            frame_dt_s,
        )
    }

    /// A plant flying any [`VehicleModel`] (the unit tests' analytic vehicles, for one).
    pub fn from_model(
        vehicle: VehicleModel,
        config: PlantConfig,
        frame_dt_s: f64,
    ) -> Result<Plant, PlantError> {
        if !(frame_dt_s > 0.0 && frame_dt_s <= 1.0) {
            return Err(PlantError::FrameDt(frame_dt_s));
        }
        let model = Model::new(vehicle, config)?;
        let n = (frame_dt_s / model.config.substep_s - 1e-9).ceil().max(1.0);
        // Bounded work per frame, whatever the frame and substep lengths.
        if n > crate::config::MAX_SUBSTEPS_PER_FRAME as f64 {
            return Err(PlantError::Substeps {
                substeps: n,
                max: crate::config::MAX_SUBSTEPS_PER_FRAME,
            });
        }
        let substeps = n as u32;
        let state = initial_state(&model);
        Ok(Plant {
            model,
            state,
            frame_dt_s,
            substeps,
        })
    }

    /// Simulation time since release (s).
    pub fn time_s(&self) -> f64 {
        self.state.t_s
    }

    /// Frames stepped so far (= the `seq` of [`Plant::sensors`]).
    pub fn frame(&self) -> u64 {
        self.state.frame
    }

    /// The sensor frame of the current state.
    pub fn sensors(&self) -> SensorFrame {
        sensors::sensors(&self.model, &self.state)
    }

    /// The truth record of the current state.
    pub fn truth(&self) -> PlantTruth {
        sensors::truth(&self.model, &self.state)
    }

    /// [`Plant::sensors`] and [`Plant::truth`] together, for the cost of one (what the plant
    /// process publishes every frame).
    pub fn sensors_and_truth(&self) -> (SensorFrame, PlantTruth) {
        sensors::sensors_and_truth(&self.model, &self.state)
    }

    /// The full current state (for logs, tests and golden runs).
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// The model being flown.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// RK4 substeps per frame and their length (s).
    pub fn substeps(&self) -> (u32, f64) {
        (self.substeps, self.frame_dt_s / self.substeps as f64)
    }

    /// Whether [`Plant::step_frame`] would take `cmd` now: the very check it makes first (the
    /// engines' travel in the flying configuration, RCS within -1..1, all finite), for a
    /// process that must refuse a command before acting on it, never after.
    pub fn check_command(&self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        validate_command(&self.model, self.state.stage, cmd)
    }

    /// Advances one FSW frame under `cmd`. A non-finite or out-of-range command, or a step
    /// that would make the state non-finite, is an `Err` and leaves the state untouched.
    pub fn step_frame(&mut self, cmd: &ActuatorCommand) -> Result<(), PlantError> {
        self.check_command(cmd)?;
        let next = step_frame_pure(
            &self.model,
            &self.state,
            cmd,
            self.frame_dt_s,
            self.substeps,
        );
        if !next.is_finite() {
            return Err(PlantError::NonFiniteState {
                t_s: self.state.t_s,
                what: "rigid-body, actuator or wind state",
            });
        }
        self.state = next;
        Ok(())
    }
}

/// One frame of the pure core: events, `substeps` RK4 substeps, new sensor noise.
/// The command must have passed [`validate_command`].
pub fn step_frame_pure(
    model: &Model,
    state: &PlantState,
    cmd: &ActuatorCommand,
    frame_dt_s: f64,
    substeps: u32,
) -> PlantState {
    let mut s = apply_events(model, state, cmd);
    let input = StepInput {
        gimbal_pitch_cmd_rad: cmd.gimbal_pitch_cmd_rad,
        gimbal_yaw_cmd_rad: cmd.gimbal_yaw_cmd_rad,
        rcs_throttle: cmd.rcs_throttle,
    };
    let h = frame_dt_s / substeps as f64;
    for _ in 0..substeps {
        dynamics::step_in_place(model, &mut s, &input, h);
    }
    s.frame = state.frame + 1;
    // Time from the frame count, not accumulated substeps: stamps stay exact multiples.
    s.t_s = s.frame as f64 * frame_dt_s;
    draw_sensor_noise(model, &mut s);
    advance_faults(model, &mut s);
    s
}
