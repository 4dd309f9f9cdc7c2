//! The FSW's tunable configuration: the `[fsw]` table of the launch config.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::FswError;

/// Physical ranges a sensor frame must respect; a value outside is `rejected_out_of_range`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorLimits {
    /// |p|, |q|, |r| (rad/s).
    pub gyro_max_rad_s: f64,
    /// |specific force| per axis (ft/s^2).
    pub accel_max_ft_s2: f64,
    /// |earth-relative velocity| per NED axis (ft/s).
    pub speed_max_ft_s: f64,
    pub alt_min_ft: f64,
    pub alt_max_ft: f64,
    /// |gimbal feedback| per axis (rad).
    pub gimbal_max_rad: f64,
    /// Largest stamp the FSW accepts (s since release).
    pub stamp_max_s: f64,
}

impl Default for SensorLimits {
    fn default() -> Self {
        Self {
            gyro_max_rad_s: 3.0,
            accel_max_ft_s2: 1000.0,
            speed_max_ft_s: 40_000.0,
            alt_min_ft: -5_000.0,
            alt_max_ft: 3.0e6,
            gimbal_max_rad: 0.35,
            stamp_max_s: 10_000.0,
        }
    }
}

/// What a GNC team tunes between runs. Defaults are the nominal mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FswConfig {
    /// Control rate (Hz); the filters are discretized for it.
    pub rate_hz: u32,
    /// Consecutive rejected frames before safe mode.
    pub max_bad_cycles: u32,
    /// Consecutive accepted frames in safe mode before the FSW resumes control.
    pub recovery_good_cycles: u32,
    /// Never leave safe mode once entered.
    pub safe_mode_latching: bool,
    /// Allowed difference between a frame's stamp step and `seq` step / `rate_hz` (s).
    pub stamp_tolerance_s: f64,
    /// Largest stamp step between accepted frames before the data count as stale (s).
    pub max_frame_gap_s: f64,
    /// Heading change of the lateral maneuver (deg, + = right).
    pub heading_change_deg: f64,
    /// When the heading change is commanded (s).
    pub heading_change_time_s: f64,
    /// Rate at which the heading command moves to the new direction (deg/s).
    pub heading_change_rate_deg_s: f64,
    /// Reference flight direction (deg from north); `None`: the heading of the first frame.
    pub heading_ref_deg: Option<f64>,
    /// Nose-down offset of the drift pitch-hold command from the release attitude (deg).
    pub drift_nose_down_deg: f64,
    /// Magnitude limit of the gamma-error integral (deg s).
    pub gamma_integral_limit_deg_s: f64,
    /// Rate c of the lateral attitude trim integrator (1/s); 0 = the seed's pure 2x5 law.
    pub lateral_trim_rate_per_s: f64,
    /// Largest roll or yaw demand the lateral trim adds (rad/s^2).
    pub lateral_trim_limit_rad_s2: f64,
    /// Largest |FSW time - stamp| of a ground command it accepts (s); older (or further
    /// ahead) commands are rejected as stale.
    pub ground_command_max_age_s: f64,
    /// Directory of the parameter files (`fcs_gains.csv`, `commands.csv`,
    /// `estimator_gains.csv`, `fsw_params.toml`) that replace the ones compiled in; empty:
    /// the compiled-in `fsw/data` ([`crate::FswParams::for_config`]).
    pub params_dir: PathBuf,
    pub limits: SensorLimits,
}

impl Default for FswConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100,
            max_bad_cycles: 5,
            recovery_good_cycles: 10,
            safe_mode_latching: false,
            stamp_tolerance_s: 0.002,
            max_frame_gap_s: 0.2,
            heading_change_deg: 2.0,
            heading_change_time_s: 40.0,
            heading_change_rate_deg_s: 0.1,
            heading_ref_deg: None,
            drift_nose_down_deg: 1.0,
            gamma_integral_limit_deg_s: 150.0,
            lateral_trim_rate_per_s: 0.1,
            lateral_trim_limit_rad_s2: 0.5,
            ground_command_max_age_s: 5.0,
            params_dir: PathBuf::new(),
            limits: SensorLimits::default(),
        }
    }
}

impl FswConfig {
    /// The control period (s).
    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz as f64
    }

    /// Every key inside its allowed range; the error names the key and the range.
    ///
    /// ```
    /// let mut c = zulu_fsw::FswConfig::default();
    /// assert!(c.validate().is_ok());
    /// c.rate_hz = 1000;
    /// let e = c.validate().unwrap_err().to_string();
    /// assert!(e.contains("rate_hz") && e.contains("50..=400"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<(), FswError> {
        fn range(
            key: &'static str,
            v: f64,
            lo: f64,
            hi: f64,
            allowed: &'static str,
        ) -> Result<(), FswError> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(FswError::Config {
                    key,
                    value: v.to_string(),
                    allowed,
                })
            }
        }
        fn positive(
            key: &'static str,
            v: f64,
            hi: f64,
            allowed: &'static str,
        ) -> Result<(), FswError> {
            if v.is_finite() && v > 0.0 && v <= hi {
                Ok(())
            } else {
                Err(FswError::Config {
                    key,
                    value: v.to_string(),
                    allowed,
                })
            }
        }
        range("rate_hz", self.rate_hz as f64, 50.0, 400.0, "50..=400")?;
        range(
            "max_bad_cycles",
            self.max_bad_cycles as f64,
            1.0,
            1000.0,
            "1..=1000",
        )?;
        range(
            "recovery_good_cycles",
            self.recovery_good_cycles as f64,
            1.0,
            100_000.0,
            "1..=100000",
        )?;
        range(
            "stamp_tolerance_s",
            self.stamp_tolerance_s,
            0.0,
            0.05,
            "0.0..=0.05",
        )?;
        let p = self.period_s();
        if !(self.max_frame_gap_s.is_finite()
            && self.max_frame_gap_s >= p
            && self.max_frame_gap_s <= 10.0)
        {
            return Err(FswError::Config {
                key: "max_frame_gap_s",
                value: self.max_frame_gap_s.to_string(),
                allowed: "1/rate_hz..=10.0",
            });
        }
        // One range for the planned maneuver and the ground's heading command.
        let hmax = crate::ground_command::HEADING_CHANGE_MAX_DEG;
        range(
            "heading_change_deg",
            self.heading_change_deg,
            -hmax,
            hmax,
            "-10.0..=10.0",
        )?;
        range(
            "heading_change_time_s",
            self.heading_change_time_s,
            0.0,
            400.0,
            "0.0..=400.0",
        )?;
        // Zero would never complete the maneuver; 10 deg/s is far beyond what the lateral
        // loop follows (its attitude steps rise in 1.5-1.9 s).
        positive(
            "heading_change_rate_deg_s",
            self.heading_change_rate_deg_s,
            10.0,
            "(0.0, 10.0]",
        )?;
        if let Some(h) = self.heading_ref_deg {
            range("heading_ref_deg", h, -360.0, 360.0, "-360.0..=360.0")?;
        }
        range(
            "drift_nose_down_deg",
            self.drift_nose_down_deg,
            0.0,
            10.0,
            "0.0..=10.0",
        )?;
        positive(
            "gamma_integral_limit_deg_s",
            self.gamma_integral_limit_deg_s,
            1000.0,
            "(0.0, 1000.0]",
        )?;
        range(
            "lateral_trim_rate_per_s",
            self.lateral_trim_rate_per_s,
            0.0,
            1.0,
            "0.0..=1.0",
        )?;
        positive(
            "lateral_trim_limit_rad_s2",
            self.lateral_trim_limit_rad_s2,
            5.0,
            "(0.0, 5.0]",
        )?;
        positive(
            "ground_command_max_age_s",
            self.ground_command_max_age_s,
            600.0,
            "(0.0, 600.0]",
        )?;
        let l = &self.limits;
        positive(
            "limits.gyro_max_rad_s",
            l.gyro_max_rad_s,
            20.0,
            "(0.0, 20.0]",
        )?;
        positive(
            "limits.accel_max_ft_s2",
            l.accel_max_ft_s2,
            10_000.0,
            "(0.0, 10000.0]",
        )?;
        positive(
            "limits.speed_max_ft_s",
            l.speed_max_ft_s,
            100_000.0,
            "(0.0, 100000.0]",
        )?;
        range(
            "limits.alt_min_ft",
            l.alt_min_ft,
            -50_000.0,
            0.0,
            "-50000.0..=0.0",
        )?;
        positive("limits.alt_max_ft", l.alt_max_ft, 1.0e8, "(0.0, 1e8]")?;
        positive("limits.gimbal_max_rad", l.gimbal_max_rad, 1.0, "(0.0, 1.0]")?;
        positive("limits.stamp_max_s", l.stamp_max_s, 1.0e6, "(0.0, 1e6]")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_round_trip_and_unknown_key() {
        let c = FswConfig::default();
        let text = toml::to_string(&c).unwrap();
        let back: FswConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        let partial: FswConfig =
            toml::from_str("rate_hz = 200\n[limits]\ngyro_max_rad_s = 2.0\n").unwrap();
        assert_eq!(partial.rate_hz, 200);
        assert_eq!(partial.limits.gyro_max_rad_s, 2.0);
        assert_eq!(partial.max_bad_cycles, 5);
        let e = toml::from_str::<FswConfig>("rate_hz = 100\nrate = 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("rate"), "{e}");
    }

    #[test]
    fn validate_names_key_and_range() {
        let mut c = FswConfig {
            rate_hz: 49,
            ..FswConfig::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("`rate_hz` = 49"));
        c.rate_hz = 400;
        assert!(c.validate().is_ok());
        c.max_bad_cycles = 0;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("max_bad_cycles"));
        c.max_bad_cycles = 3;
        c.max_frame_gap_s = 0.001;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("max_frame_gap_s"));
        c.max_frame_gap_s = 0.2;
        for bad in [0.0, -0.1, 10.5, f64::NAN] {
            c.heading_change_rate_deg_s = bad;
            let e = c.validate().unwrap_err().to_string();
            assert!(
                e.contains("heading_change_rate_deg_s") && e.contains("(0.0, 10.0]"),
                "{e}"
            );
        }
        c.heading_change_rate_deg_s = 0.1;
        c.limits.gyro_max_rad_s = f64::NAN;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("limits.gyro_max_rad_s"));
    }
}
