//! `PlantConfig`: the `[plant]` table of the launch config. `Default` is the nominal run:
//! 5 ms RK4 substep (plant/README.md: its convergence table), J2 gravity, rotating Earth, no wind, no dispersions, perfect sensors.
//! Every table rejects unknown keys; [`PlantConfig::validate`] names the key and its range.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use zulu_vehicle::VehicleData;

use crate::error::{ConfigError, PlantError};

/// The plant's configuration (`[plant]` in the TOML launch config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// RK4 substep (s); the FSW frame is split into `ceil(frame / substep)` equal substeps.
    /// Allowed (0, 0.01]; default 0.005 (two per 10 ms frame; convergence in plant/README.md).
    pub substep_s: f64,
    /// J2 term of the gravity model (off only for Kepler checks). Default true.
    pub gravity_j2: bool,
    /// Earth rotation (off: the ECEF frame is inertial). Default true.
    pub earth_rotation: bool,
    /// Directory of a vehicle data set (`vehicle.toml`, `propulsion.toml` and the tables they
    /// name) that replaces the compiled-in `plant/data`; empty (default): the compiled-in one
    /// ([`PlantConfig::vehicle_data`]).
    pub vehicle_dir: PathBuf,
    pub wind: WindConfig,
    pub dispersions: DispersionConfig,
    pub sensors: SensorConfig,
    /// Scripted failures of the vehicle and its sensors (`crate::faults`); none by default.
    pub faults: Vec<crate::faults::Fault>,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            substep_s: 0.005,
            gravity_j2: true,
            earth_rotation: true,
            vehicle_dir: PathBuf::new(),
            wind: WindConfig::default(),
            dispersions: DispersionConfig::default(),
            sensors: SensorConfig::default(),
            faults: Vec::new(),
        }
    }
}

/// Winds: a steady shear profile, Dryden turbulence and discrete gust pulses; all off by
/// default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindConfig {
    pub shear: ShearConfig,
    pub turbulence: TurbulenceConfig,
    /// Discrete 1-cosine gust pulses.
    pub gusts: Vec<GustConfig>,
}

/// Steady wind vs altitude, linearly interpolated, held constant beyond the end points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShearConfig {
    pub enabled: bool,
    /// Profile points `[alt_ft, north_ft_s, east_ft_s]` (wind velocity *towards* north/east),
    /// altitudes strictly increasing. Default: [`ShearConfig::default_profile`].
    pub profile: Vec<[f64; 3]>,
}

impl ShearConfig {
    /// A synthetic jet-stream-like cross-wind (the seed gives no profile): a wind blowing
    /// towards the east (across the northbound flight) rising to 150 ft/s at 40,000 ft, 20 ft/s
    /// at 80,000 ft and calm above 150,000 ft.
    pub fn default_profile() -> Vec<[f64; 3]> {
        vec![
            [0.0, 0.0, 20.0],
            [20_000.0, 0.0, 80.0],
            [40_000.0, 0.0, 150.0],
            [50_000.0, 0.0, 120.0],
            [80_000.0, 0.0, 20.0],
            [150_000.0, 0.0, 0.0],
        ]
    }
}

impl Default for ShearConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            profile: Self::default_profile(),
        }
    }
}

/// Dryden turbulence (MIL-F-8785C, high-altitude form: scale lengths 1750 ft), translational
/// and angular, with a seeded generator so that runs repeat bit-exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbulenceConfig {
    pub enabled: bool,
    /// RMS turbulence velocity, each axis (ft/s). Allowed [0, 100]; default 10 (moderate).
    pub sigma_ft_s: f64,
    /// Scale length L_u = L_v = L_w (ft). Allowed [100, 10000]; default 1750.
    pub scale_length_ft: f64,
    /// Turbulence fades linearly to zero between `ceiling_ft - 20000` and this altitude.
    /// Allowed [20000, 500000]; default 80000.
    pub ceiling_ft: f64,
    /// Generator seed, 0..=9223372036854775807 (a TOML integer is 64-bit signed).
    pub seed: u64,
}

impl Default for TurbulenceConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            sigma_ft_s: 10.0,
            scale_length_ft: 1750.0,
            ceiling_ft: 80_000.0,
            seed: 1,
        }
    }
}

/// One 1-cosine gust: `v(t) = v_max (1 - cos(2 pi (t - start)/duration))/2` during the pulse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustConfig {
    /// Start time since release (s), >= 0.
    pub start_s: f64,
    /// Duration (s), (0, 100].
    pub duration_s: f64,
    /// Peak wind velocity, NED (ft/s), each component within +/-300.
    pub peak_ned_ft_s: [f64; 3],
}

/// Static dispersions and disturbances; the defaults are nominal (no dispersion).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DispersionConfig {
    /// CG offset added to the mass table's CG, per stage (ft). The seed's cases: stage 1
    /// `[0, 0.5, 0]` (line 166), stage 2 `[0, 0.5, 0]` (line 567). Each within +/-5 ft.
    pub cg_offset_ft: [[f64; 3]; 3],
    /// Thrust (and mass-flow) scale per engine slot. Allowed [0.5, 1.5].
    pub thrust_scale: [f64; 3],
    /// Scale of CA, CY, CZ, Cl, Cm, Cn. Allowed [0, 3].
    pub aero_scale: [f64; 6],
    /// Constant body disturbance torque per stage, about the CG, body axes (ft lbf). The
    /// seed's stage-1 case is `[0, 0, 1000]` (a 1000 ft-lb yaw torque, line 166). Each
    /// within +/-1e6.
    pub disturbance_torque_ft_lbf: [[f64; 3]; 3],
    /// Thrust scale per stage, on top of `thrust_scale` (slot 2 is the stage-2 and the
    /// stage-3 engine: this disperses them apart). Allowed [0.5, 1.5].
    pub stage_thrust_scale: [f64; 3],
    /// Specific-impulse scale per engine slot: the mass flow for a thrust is divided by it
    /// (Isp apart from thrust). Allowed [0.8, 1.2].
    pub isp_scale: [f64; 3],
    /// Delay between the FSW's ignition command and the start of the thrust curve, per stage
    /// (s). Allowed [0, 2].
    pub ignition_delay_s: [f64; 3],
    /// Thrust misalignment per engine slot, [pitch, yaw] about the gimballed axis (rad).
    /// Each within +/-0.02 (1.15 deg).
    pub thrust_misalignment_rad: [[f64; 2]; 3],
    /// Scale of every TVC servo's rate limit. Allowed [0.25, 2].
    pub actuator_rate_scale: f64,
    /// Scale of the air density (every altitude). Allowed [0.7, 1.3].
    pub density_scale: f64,
    /// Rotation of the steady wind-shear profile's direction (deg, + clockwise seen from
    /// above: north towards east). Allowed [-180, 180].
    pub wind_direction_offset_deg: f64,
    /// Release conditions added to the vehicle data's release state.
    pub release: ReleaseDispersion,
}

/// Offsets of the state at release from the carrier aircraft. Heading and gamma turn the
/// vehicle with its velocity (the angle of attack kept); `alpha_offset_deg` pitches the body
/// alone.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReleaseDispersion {
    /// Allowed [-10000, 10000] ft.
    pub alt_offset_ft: f64,
    /// Allowed [-200, 200] ft/s.
    pub speed_offset_ft_s: f64,
    /// Allowed [-10, 10] deg.
    pub gamma_offset_deg: f64,
    /// Allowed [-5, 5] deg.
    pub alpha_offset_deg: f64,
    /// Allowed [-30, 30] deg.
    pub heading_offset_deg: f64,
    /// Allowed [-10, 10] deg.
    pub lat_offset_deg: f64,
    /// Body rates added at release, each within +/-0.1 rad/s.
    pub rates_offset_rad_s: [f64; 3],
}

impl Default for DispersionConfig {
    fn default() -> Self {
        Self {
            cg_offset_ft: [[0.0; 3]; 3],
            thrust_scale: [1.0; 3],
            aero_scale: [1.0; 6],
            disturbance_torque_ft_lbf: [[0.0; 3]; 3],
            stage_thrust_scale: [1.0; 3],
            isp_scale: [1.0; 3],
            ignition_delay_s: [0.0; 3],
            thrust_misalignment_rad: [[0.0; 2]; 3],
            actuator_rate_scale: 1.0,
            density_scale: 1.0,
            wind_direction_offset_deg: 0.0,
            release: ReleaseDispersion::default(),
        }
    }
}

/// Sensor errors: white noise (1-sigma per sample) and constant biases drawn once from the
/// seed (1-sigma). All zero by default: perfect sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    pub enabled: bool,
    /// Generator seed, 0..=9223372036854775807 (a TOML integer is 64-bit signed).
    pub seed: u64,
    /// Deterministic per-axis errors, applied whenever non-zero (`enabled` turns on the
    /// random ones): gyro and accelerometer biases (rad/s within +/-0.01; ft/s^2 within
    /// +/-1), scale-factor errors (fraction of the reading, each within +/-0.01).
    pub gyro_bias_fixed_rad_s: [f64; 3],
    pub accel_bias_fixed_ft_s2: [f64; 3],
    pub gyro_scale_factor: [f64; 3],
    pub accel_scale_factor: [f64; 3],
    /// Rate-gyro noise and bias sigma (rad/s). Allowed [0, 0.1].
    pub gyro_noise_rad_s: f64,
    pub gyro_bias_rad_s: f64,
    /// Accelerometer noise and bias sigma (ft/s^2). Allowed [0, 10].
    pub accel_noise_ft_s2: f64,
    pub accel_bias_ft_s2: f64,
    /// Navigation attitude noise sigma (rad). Allowed [0, 0.1].
    pub nav_attitude_noise_rad: f64,
    /// Navigation velocity noise sigma (ft/s). Allowed [0, 100].
    pub nav_velocity_noise_ft_s: f64,
    /// Navigation altitude noise sigma (ft). Allowed [0, 10000].
    pub nav_altitude_noise_ft: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            seed: 2,
            gyro_noise_rad_s: 0.0,
            gyro_bias_rad_s: 0.0,
            accel_noise_ft_s2: 0.0,
            accel_bias_ft_s2: 0.0,
            nav_attitude_noise_rad: 0.0,
            nav_velocity_noise_ft_s: 0.0,
            nav_altitude_noise_ft: 0.0,
            gyro_bias_fixed_rad_s: [0.0; 3],
            accel_bias_fixed_ft_s2: [0.0; 3],
            gyro_scale_factor: [0.0; 3],
            accel_scale_factor: [0.0; 3],
        }
    }
}

/// `Err` naming `key` unless `min <= value <= max` (NaN fails).
fn check(key: impl Into<String>, value: f64, min: f64, max: f64) -> Result<(), ConfigError> {
    if value >= min && value <= max {
        Ok(())
    } else {
        Err(ConfigError {
            key: key.into(),
            value: value.to_string(),
            allowed: format!("[{min}, {max}]"),
        })
    }
}

/// Smallest `substep_s` (s): see [`PlantConfig::validate`].
pub const MIN_SUBSTEP_S: f64 = 1e-4;
/// Most RK4 substeps in one frame (the plant refuses a frame length / substep beyond it):
/// 1 s frames at [`MIN_SUBSTEP_S`] would be 10,000; the fastest allowed frame rate at the
/// floor is 200 (50 Hz).
pub const MAX_SUBSTEPS_PER_FRAME: u32 = 1000;
/// Most `wind.gusts` entries.
pub const MAX_GUSTS: usize = 64;
/// Largest sum of the peaks of the gusts blowing at once, per NED axis (ft/s): one gust's
/// own range.
pub const MAX_GUST_SUM_FT_S: f64 = 300.0;
/// Most `wind.shear.profile` points.
pub const MAX_SHEAR_POINTS: usize = 1000;

impl PlantConfig {
    /// The vehicle data set this config flies: the compiled-in `plant/data` when
    /// `vehicle_dir` is empty, else the data set in that directory. A directory that does not
    /// exist, lacks a file or holds a bad one is refused as the key `vehicle_dir`, the
    /// reason naming the file (an error of the embedded set is the data set's own).
    pub fn vehicle_data(&self) -> Result<VehicleData, PlantError> {
        if self.vehicle_dir.as_os_str().is_empty() {
            return VehicleData::embedded().map_err(|e| PlantError::Vehicle(e.to_string()));
        }
        VehicleData::load_dir(&self.vehicle_dir).map_err(|e| {
            PlantError::Config(ConfigError {
                key: "vehicle_dir".into(),
                value: format!("\"{}\"", self.vehicle_dir.display()),
                allowed: format!(
                    "a directory holding a vehicle data set (vehicle.toml, propulsion.toml \
                     and the tables they name): {e}"
                ),
            })
        })
    }

    /// Checks every key against its allowed range; the error names the first bad key.
    ///
    /// ```
    /// let mut c = zulu_plant::PlantConfig::default();
    /// assert!(c.validate().is_ok());
    /// c.dispersions.thrust_scale[2] = 3.0;
    /// let e = c.validate().unwrap_err();
    /// assert_eq!(e.key, "dispersions.thrust_scale[2]");
    /// ```
    pub fn validate(&self) -> Result<(), ConfigError> {
        // Floor: 0.1 ms is 20x finer than the 5 ms the convergence table shows converged, and
        // 100 substeps per 10 ms frame; below it a run only burns time (1e-300 s would be
        // ~1e298 substeps a frame: a run that never ends).
        if !(self.substep_s >= MIN_SUBSTEP_S && self.substep_s <= 0.01) {
            return Err(ConfigError {
                key: "substep_s".into(),
                value: self.substep_s.to_string(),
                allowed: format!("[{MIN_SUBSTEP_S}, 0.01] s"),
            });
        }
        let w = &self.wind;
        // The profile is searched on every substep: a bounded length keeps that bounded.
        if w.shear.profile.len() > MAX_SHEAR_POINTS {
            return Err(ConfigError {
                key: "wind.shear.profile".into(),
                value: format!("{} points", w.shear.profile.len()),
                allowed: format!("at most {MAX_SHEAR_POINTS} points"),
            });
        }
        let mut last_alt = f64::NEG_INFINITY;
        for (i, p) in w.shear.profile.iter().enumerate() {
            check(format!("wind.shear.profile[{i}][0]"), p[0], -5_000.0, 3.3e6)?;
            if p[0] <= last_alt {
                return Err(ConfigError {
                    key: format!("wind.shear.profile[{i}][0]"),
                    value: p[0].to_string(),
                    allowed: "altitudes strictly increasing".into(),
                });
            }
            last_alt = p[0];
            check(format!("wind.shear.profile[{i}][1]"), p[1], -500.0, 500.0)?;
            check(format!("wind.shear.profile[{i}][2]"), p[2], -500.0, 500.0)?;
        }
        if w.shear.enabled && w.shear.profile.is_empty() {
            return Err(ConfigError {
                key: "wind.shear.profile".into(),
                value: "[]".into(),
                allowed: "at least one point when wind.shear.enabled".into(),
            });
        }
        let t = &w.turbulence;
        check("wind.turbulence.sigma_ft_s", t.sigma_ft_s, 0.0, 100.0)?;
        check(
            "wind.turbulence.scale_length_ft",
            t.scale_length_ft,
            100.0,
            10_000.0,
        )?;
        check(
            "wind.turbulence.ceiling_ft",
            t.ceiling_ft,
            20_000.0,
            500_000.0,
        )?;
        // Every gust is evaluated on every substep, and gusts add: a bounded count, and a
        // bounded sum of the peaks that blow at once (below).
        if w.gusts.len() > MAX_GUSTS {
            return Err(ConfigError {
                key: "wind.gusts".into(),
                value: format!("{} gusts", w.gusts.len()),
                allowed: format!("at most {MAX_GUSTS} gusts"),
            });
        }
        for (i, g) in w.gusts.iter().enumerate() {
            check(format!("wind.gusts[{i}].start_s"), g.start_s, 0.0, 1.0e5)?;
            if !(g.duration_s > 0.0 && g.duration_s <= 100.0) {
                return Err(ConfigError {
                    key: format!("wind.gusts[{i}].duration_s"),
                    value: g.duration_s.to_string(),
                    allowed: "(0, 100] s".into(),
                });
            }
            for k in 0..3 {
                check(
                    format!("wind.gusts[{i}].peak_ned_ft_s[{k}]"),
                    g.peak_ned_ft_s[k],
                    -300.0,
                    300.0,
                )?;
            }
        }
        // Overlapping gusts add: the wind of those blowing at once stays within one gust's
        // range. The sum is largest at the start of one of them (an interval's sum of the
        // pulses' peaks is a bound of the sum of their values).
        for (i, g) in w.gusts.iter().enumerate() {
            let t = g.start_s;
            for k in 0..3 {
                let sum: f64 = w
                    .gusts
                    .iter()
                    .filter(|h| h.start_s <= t && t < h.start_s + h.duration_s)
                    .map(|h| h.peak_ned_ft_s[k].abs())
                    .sum();
                if sum > MAX_GUST_SUM_FT_S {
                    return Err(ConfigError {
                        key: format!("wind.gusts[{i}].peak_ned_ft_s[{k}]"),
                        value: format!("{sum} ft/s summed over the gusts blowing at {t} s"),
                        allowed: format!(
                            "overlapping gusts sum to at most {MAX_GUST_SUM_FT_S} ft/s per axis"
                        ),
                    });
                }
            }
        }
        let d = &self.dispersions;
        for s in 0..3 {
            for k in 0..3 {
                check(
                    format!("dispersions.cg_offset_ft[{s}][{k}]"),
                    d.cg_offset_ft[s][k],
                    -5.0,
                    5.0,
                )?;
                check(
                    format!("dispersions.disturbance_torque_ft_lbf[{s}][{k}]"),
                    d.disturbance_torque_ft_lbf[s][k],
                    -1.0e6,
                    1.0e6,
                )?;
            }
            check(
                format!("dispersions.thrust_scale[{s}]"),
                d.thrust_scale[s],
                0.5,
                1.5,
            )?;
        }
        for s in 0..3 {
            check(
                format!("dispersions.stage_thrust_scale[{s}]"),
                d.stage_thrust_scale[s],
                0.5,
                1.5,
            )?;
            check(
                format!("dispersions.isp_scale[{s}]"),
                d.isp_scale[s],
                0.8,
                1.2,
            )?;
            check(
                format!("dispersions.ignition_delay_s[{s}]"),
                d.ignition_delay_s[s],
                0.0,
                2.0,
            )?;
            for k in 0..2 {
                check(
                    format!("dispersions.thrust_misalignment_rad[{s}][{k}]"),
                    d.thrust_misalignment_rad[s][k],
                    -0.02,
                    0.02,
                )?;
            }
        }
        check(
            "dispersions.actuator_rate_scale",
            d.actuator_rate_scale,
            0.25,
            2.0,
        )?;
        check("dispersions.density_scale", d.density_scale, 0.7, 1.3)?;
        check(
            "dispersions.wind_direction_offset_deg",
            d.wind_direction_offset_deg,
            -180.0,
            180.0,
        )?;
        let r = &d.release;
        check(
            "dispersions.release.alt_offset_ft",
            r.alt_offset_ft,
            -1.0e4,
            1.0e4,
        )?;
        check(
            "dispersions.release.speed_offset_ft_s",
            r.speed_offset_ft_s,
            -200.0,
            200.0,
        )?;
        check(
            "dispersions.release.gamma_offset_deg",
            r.gamma_offset_deg,
            -10.0,
            10.0,
        )?;
        check(
            "dispersions.release.alpha_offset_deg",
            r.alpha_offset_deg,
            -5.0,
            5.0,
        )?;
        check(
            "dispersions.release.heading_offset_deg",
            r.heading_offset_deg,
            -30.0,
            30.0,
        )?;
        check(
            "dispersions.release.lat_offset_deg",
            r.lat_offset_deg,
            -10.0,
            10.0,
        )?;
        for k in 0..3 {
            check(
                format!("dispersions.release.rates_offset_rad_s[{k}]"),
                r.rates_offset_rad_s[k],
                -0.1,
                0.1,
            )?;
        }
        for k in 0..6 {
            check(
                format!("dispersions.aero_scale[{k}]"),
                d.aero_scale[k],
                0.0,
                3.0,
            )?;
        }
        if self.faults.len() > crate::faults::MAX_FAULTS {
            return Err(ConfigError {
                key: "faults".into(),
                value: format!("{} faults", self.faults.len()),
                allowed: format!("at most {}", crate::faults::MAX_FAULTS),
            });
        }
        for (i, f) in self.faults.iter().enumerate() {
            f.check(&format!("faults[{i}]"))?;
        }
        let n = &self.sensors;
        for k in 0..3 {
            check(
                format!("sensors.gyro_bias_fixed_rad_s[{k}]"),
                n.gyro_bias_fixed_rad_s[k],
                -0.01,
                0.01,
            )?;
            check(
                format!("sensors.accel_bias_fixed_ft_s2[{k}]"),
                n.accel_bias_fixed_ft_s2[k],
                -1.0,
                1.0,
            )?;
            check(
                format!("sensors.gyro_scale_factor[{k}]"),
                n.gyro_scale_factor[k],
                -0.01,
                0.01,
            )?;
            check(
                format!("sensors.accel_scale_factor[{k}]"),
                n.accel_scale_factor[k],
                -0.01,
                0.01,
            )?;
        }
        check("sensors.gyro_noise_rad_s", n.gyro_noise_rad_s, 0.0, 0.1)?;
        check("sensors.gyro_bias_rad_s", n.gyro_bias_rad_s, 0.0, 0.1)?;
        check("sensors.accel_noise_ft_s2", n.accel_noise_ft_s2, 0.0, 10.0)?;
        check("sensors.accel_bias_ft_s2", n.accel_bias_ft_s2, 0.0, 10.0)?;
        check(
            "sensors.nav_attitude_noise_rad",
            n.nav_attitude_noise_rad,
            0.0,
            0.1,
        )?;
        check(
            "sensors.nav_velocity_noise_ft_s",
            n.nav_velocity_noise_ft_s,
            0.0,
            100.0,
        )?;
        check(
            "sensors.nav_altitude_noise_ft",
            n.nav_altitude_noise_ft,
            0.0,
            10_000.0,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = PlantConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: PlantConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let e = toml::from_str::<PlantConfig>("substep_s = 0.001\nsubstep_ms = 1\n").unwrap_err();
        assert!(e.to_string().contains("substep_ms"), "{e}");
        let e = toml::from_str::<PlantConfig>("[wind.turbulence]\nsigma = 3\n").unwrap_err();
        assert!(e.to_string().contains("sigma"), "{e}");
    }

    #[test]
    fn out_of_range_keys_are_named() {
        let mut c = PlantConfig {
            substep_s: 0.0,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "substep_s");
        c.substep_s = f64::NAN;
        assert_eq!(c.validate().unwrap_err().key, "substep_s");
        c.substep_s = 0.001;
        c.wind.turbulence.sigma_ft_s = -1.0;
        let e = c.validate().unwrap_err();
        assert_eq!(e.key, "wind.turbulence.sigma_ft_s");
        assert!(e.to_string().contains("[0, 100]"), "{e}");
        c.wind.turbulence.sigma_ft_s = 10.0;
        c.dispersions.cg_offset_ft[1][1] = 9.0;
        assert_eq!(
            c.validate().unwrap_err().key,
            "dispersions.cg_offset_ft[1][1]"
        );
        c.dispersions.cg_offset_ft[1][1] = 0.5;
        c.wind.gusts.push(GustConfig {
            start_s: 10.0,
            duration_s: 0.0,
            peak_ned_ft_s: [0.0; 3],
        });
        assert_eq!(c.validate().unwrap_err().key, "wind.gusts[0].duration_s");
        // In range each, nonsense together: too many, or too much wind at once.
        let mut many = PlantConfig::default();
        many.wind.gusts = vec![
            GustConfig {
                start_s: 10.0,
                duration_s: 1.0,
                peak_ned_ft_s: [0.0, 10.0, 0.0],
            };
            20_000
        ];
        let e = many.validate().unwrap_err();
        assert_eq!(e.key, "wind.gusts", "{e}");
        many.wind.gusts.truncate(MAX_GUSTS);
        let e = many.validate().unwrap_err();
        assert_eq!(e.key, "wind.gusts[0].peak_ned_ft_s[1]", "{e}");
        many.wind.gusts.truncate(30);
        assert!(many.validate().is_ok());
        for (i, g) in many.wind.gusts.iter_mut().enumerate() {
            g.start_s = 10.0 + i as f64;
            g.peak_ned_ft_s = [300.0, -300.0, 300.0];
        }
        assert!(many.validate().is_ok(), "gusts one after the other");
        let mut fine = PlantConfig {
            substep_s: 1e-300,
            ..PlantConfig::default()
        };
        assert_eq!(fine.validate().unwrap_err().key, "substep_s");
        fine.substep_s = MIN_SUBSTEP_S;
        assert!(fine.validate().is_ok());
        fine.wind.shear.profile = (0..=MAX_SHEAR_POINTS)
            .map(|i| [i as f64, 0.0, 0.0])
            .collect();
        assert_eq!(fine.validate().unwrap_err().key, "wind.shear.profile");
        c.wind.gusts[0].duration_s = 2.0;
        c.wind.shear.profile = vec![[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]];
        assert_eq!(c.validate().unwrap_err().key, "wind.shear.profile[1][0]");
    }

    #[test]
    fn partial_table_keeps_defaults() {
        let c: PlantConfig =
            toml::from_str("[dispersions]\nthrust_scale = [1.02, 0.98, 1.0]\n").unwrap();
        assert_eq!(c.substep_s, 0.005);
        assert_eq!(c.dispersions.thrust_scale, [1.02, 0.98, 1.0]);
        assert_eq!(c.dispersions.aero_scale, [1.0; 6]);
    }
}
