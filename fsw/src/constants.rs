//! Every FSW constant that is not a table: `fsw/data/fsw_params.toml`. Each value in that
//! file cites its seed line or says how it was derived. Parsed with `deny_unknown_fields`, so
//! a misspelt key is an error naming the key.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::FswError;

/// Vehicle geometry the FSW needs (vehicle reference axes, ft).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub sref_ft2: f64,
    pub accelerometer_x_ft: f64,
    pub rcs_x_ft: f64,
    /// |y| of the two jets: jet 1 at -y (left), jet 2 at +y (right).
    pub rcs_y_ft: f64,
    /// Gimbal x of the slot-2 engine in stages 2 and 3 (ft).
    pub slot2_gimbal_x_ft: [f64; 2],
    /// Gimbal z of the slot-2 engine in stages 2 and 3 (ft).
    pub slot2_gimbal_z_ft: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tvc {
    pub mount_pitch_deg: f64,
    pub mount_yaw_deg: f64,
    pub max_deflection_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rcs {
    pub max_thrust_lbf: f64,
    /// Believed roll inertia in stages 2 and 3, for the fixed jet roll gains (slug ft^2).
    pub roll_ixx_slug_ft2: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeline {
    pub ignition_s: f64,
    pub stage1_separation_s: f64,
    pub stage2_separation_s: f64,
    /// Believed thrust above which an engine counts as burning (commands.csv onset/burnout).
    pub thrust_on_threshold_lbf: f64,
}

/// The FSW's belief of the CG (ft): stage 1 linear in mass, stages 2 and 3 fixed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CgBelief {
    pub stage1_x_ref_ft: f64,
    pub stage1_mass_ref_slug: f64,
    pub stage1_x_per_slug_ft: f64,
    pub stage2_x_ft: f64,
    pub stage3_x_ft: f64,
    pub z_ft: f64,
}

/// The RCS pitch hold of the drift (seed 3.1, Fig. 3.20).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftHold {
    pub iyy_slug_ft2: f64,
    pub natural_frequency_rad_s: f64,
    pub damping_ratio: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimator {
    pub washout_rad_s: f64,
    /// Below this qbar the accelerometer estimate is not used (nav-derived angles instead).
    pub qbar_blend_low_psf: f64,
    /// Above this qbar the accelerometer estimate is used alone.
    pub qbar_blend_high_psf: f64,
    /// Magnitude limit on the estimates (deg).
    pub angle_limit_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LateralGuidance {
    /// psi_cmd = heading + clip((1 + k) * heading error): a lead of k errors over heading_cmd.
    pub psi_per_heading_error: f64,
    /// phi_cmd = k * heading error (rad/rad).
    pub phi_per_heading_error: f64,
    /// Largest angle between the nose and the current flight direction (deg).
    pub psi_lead_limit_deg: f64,
    pub phi_limit_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Insertion {
    pub earth_mu_ft3_s2: f64,
    /// Equatorial radius and flattening of the reference ellipsoid on which the navigation's
    /// latitude and altitude are geodetic: the cutoff test needs the geocentric radius (a
    /// sphere of the Flixan radius plus geodetic altitude is ~28 kft short at insertion).
    pub earth_equatorial_radius_ft: f64,
    pub earth_flattening: f64,
    pub earth_rate_rad_s: f64,
    /// Cut off when inertial speed >= this ratio times the circular speed at the altitude.
    pub circular_speed_ratio: f64,
}

/// The contents of `fsw_params.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FswConstants {
    pub geometry: Geometry,
    pub tvc: Tvc,
    pub rcs: Rcs,
    pub timeline: Timeline,
    pub cg: CgBelief,
    pub drift_hold: DriftHold,
    pub estimator: Estimator,
    pub lateral_guidance: LateralGuidance,
    pub insertion: Insertion,
}

/// One constant and the range it may take. The ranges are physical envelopes for a vehicle of
/// this class (about 250 ft long, 12,800 slug at release, three stages), wide enough for any
/// design study and narrow enough that a typo (a sign, a unit, three zeros) is refused before
/// flight: the FSW divides by most of these values and feeds the rest to its laws.
struct Allowed {
    key: &'static str,
    value: f64,
    /// Lower bound; excluded when `lo_open` (a divisor or a physical magnitude).
    lo: f64,
    lo_open: bool,
    /// Upper bound, included.
    hi: f64,
}

impl Allowed {
    const fn closed(key: &'static str, value: f64, lo: f64, hi: f64) -> Self {
        Self {
            key,
            value,
            lo,
            lo_open: false,
            hi,
        }
    }

    const fn positive(key: &'static str, value: f64, hi: f64) -> Self {
        Self {
            key,
            value,
            lo: 0.0,
            lo_open: true,
            hi,
        }
    }

    fn holds(&self) -> bool {
        // NaN fails every comparison, so it is outside every range.
        let above = if self.lo_open {
            self.value > self.lo
        } else {
            self.value >= self.lo
        };
        above && self.value <= self.hi
    }

    fn range(&self) -> String {
        let open = if self.lo_open { '(' } else { '[' };
        format!("{open}{:e}, {:e}]", self.lo, self.hi)
    }
}

impl FswConstants {
    /// Every constant with its allowed range (see [`Allowed`]); positions are in the vehicle
    /// reference axes (x aft-negative, the vehicle spans about -250..0 ft).
    fn allowed(&self) -> [Allowed; 40] {
        use Allowed as A;
        let (g, tvc, rcs, tl) = (&self.geometry, &self.tvc, &self.rcs, &self.timeline);
        let (cg, dh, e, lg, ins) = (
            &self.cg,
            &self.drift_hold,
            &self.estimator,
            &self.lateral_guidance,
            &self.insertion,
        );
        const X_FT: f64 = 1000.0; // |station| limit, four vehicle lengths
        const Z_FT: f64 = 50.0; // |lateral offset| limit, over ten vehicle radii
        [
            A::positive("geometry.sref_ft2", g.sref_ft2, 1.0e4),
            A::closed(
                "geometry.accelerometer_x_ft",
                g.accelerometer_x_ft,
                -X_FT,
                X_FT,
            ),
            A::closed("geometry.rcs_x_ft", g.rcs_x_ft, -X_FT, X_FT),
            A::positive("geometry.rcs_y_ft", g.rcs_y_ft, Z_FT),
            A::closed(
                "geometry.slot2_gimbal_x_ft[0]",
                g.slot2_gimbal_x_ft[0],
                -X_FT,
                X_FT,
            ),
            A::closed(
                "geometry.slot2_gimbal_x_ft[1]",
                g.slot2_gimbal_x_ft[1],
                -X_FT,
                X_FT,
            ),
            A::closed(
                "geometry.slot2_gimbal_z_ft[0]",
                g.slot2_gimbal_z_ft[0],
                -Z_FT,
                Z_FT,
            ),
            A::closed(
                "geometry.slot2_gimbal_z_ft[1]",
                g.slot2_gimbal_z_ft[1],
                -Z_FT,
                Z_FT,
            ),
            // The plant's vehicle data allows the same +/-10 deg mount and 15 deg deflection.
            A::closed("tvc.mount_pitch_deg", tvc.mount_pitch_deg, -10.0, 10.0),
            A::closed("tvc.mount_yaw_deg", tvc.mount_yaw_deg, -10.0, 10.0),
            A::positive("tvc.max_deflection_deg", tvc.max_deflection_deg, 15.0),
            A::positive("rcs.max_thrust_lbf", rcs.max_thrust_lbf, 1.0e5),
            A::positive("rcs.roll_ixx_slug_ft2[0]", rcs.roll_ixx_slug_ft2[0], 1.0e8),
            A::positive("rcs.roll_ixx_slug_ft2[1]", rcs.roll_ixx_slug_ft2[1], 1.0e8),
            // A flight lasts minutes; 1e4 s covers any three-stage ascent.
            A::closed("timeline.ignition_s", tl.ignition_s, 0.0, 1.0e4),
            A::closed(
                "timeline.stage1_separation_s",
                tl.stage1_separation_s,
                0.0,
                1.0e4,
            ),
            A::closed(
                "timeline.stage2_separation_s",
                tl.stage2_separation_s,
                0.0,
                1.0e4,
            ),
            A::positive(
                "timeline.thrust_on_threshold_lbf",
                tl.thrust_on_threshold_lbf,
                1.0e7,
            ),
            A::closed("cg.stage1_x_ref_ft", cg.stage1_x_ref_ft, -X_FT, X_FT),
            A::positive("cg.stage1_mass_ref_slug", cg.stage1_mass_ref_slug, 1.0e7),
            // 1 ft per slug would move the CG by the vehicle's length in 250 slug of propellant.
            A::closed(
                "cg.stage1_x_per_slug_ft",
                cg.stage1_x_per_slug_ft,
                -1.0,
                1.0,
            ),
            A::closed("cg.stage2_x_ft", cg.stage2_x_ft, -X_FT, X_FT),
            A::closed("cg.stage3_x_ft", cg.stage3_x_ft, -X_FT, X_FT),
            A::closed("cg.z_ft", cg.z_ft, -Z_FT, Z_FT),
            A::positive("drift_hold.iyy_slug_ft2", dh.iyy_slug_ft2, 1.0e10),
            // The hold runs at the FSW rate (>= 10 Hz): a corner above 20 rad/s would not be
            // a hold the discrete loop realises, and damping above 5 is a mistyped value.
            A::positive(
                "drift_hold.natural_frequency_rad_s",
                dh.natural_frequency_rad_s,
                20.0,
            ),
            A::positive("drift_hold.damping_ratio", dh.damping_ratio, 5.0),
            A::positive("estimator.washout_rad_s", e.washout_rad_s, 1.0e3),
            A::closed(
                "estimator.qbar_blend_low_psf",
                e.qbar_blend_low_psf,
                0.0,
                1.0e4,
            ),
            A::closed(
                "estimator.qbar_blend_high_psf",
                e.qbar_blend_high_psf,
                0.0,
                1.0e4,
            ),
            A::positive("estimator.angle_limit_deg", e.angle_limit_deg, 90.0),
            // Zero switches a guidance term off; above 10 errors per error is no lead law.
            A::closed(
                "lateral_guidance.psi_per_heading_error",
                lg.psi_per_heading_error,
                0.0,
                10.0,
            ),
            A::closed(
                "lateral_guidance.phi_per_heading_error",
                lg.phi_per_heading_error,
                0.0,
                10.0,
            ),
            A::closed(
                "lateral_guidance.psi_lead_limit_deg",
                lg.psi_lead_limit_deg,
                0.0,
                30.0,
            ),
            A::closed(
                "lateral_guidance.phi_limit_deg",
                lg.phi_limit_deg,
                0.0,
                60.0,
            ),
            // Earth: within 5 % of WGS-84 (GM 1.40764e16 ft^3/s^2, a 2.0926e7 ft, 7.2921e-5 rad/s).
            A::closed(
                "insertion.earth_mu_ft3_s2",
                ins.earth_mu_ft3_s2,
                1.337e16,
                1.478e16,
            ),
            A::closed(
                "insertion.earth_equatorial_radius_ft",
                ins.earth_equatorial_radius_ft,
                1.988e7,
                2.197e7,
            ),
            // WGS-84: 1 / 298.257; 0 is a sphere.
            A::closed(
                "insertion.earth_flattening",
                ins.earth_flattening,
                0.0,
                0.01,
            ),
            A::closed(
                "insertion.earth_rate_rad_s",
                ins.earth_rate_rad_s,
                0.0,
                7.66e-5,
            ),
            // Cut off between a low suborbital speed and escape (sqrt 2 of circular).
            A::closed(
                "insertion.circular_speed_ratio",
                ins.circular_speed_ratio,
                0.5,
                std::f64::consts::SQRT_2,
            ),
        ]
    }

    /// Physical sanity of the values (each within its range, events in order); errors name
    /// `fsw_params.toml`. [`FswConstants::check_file`] names another origin.
    pub fn check(&self) -> Result<(), FswError> {
        self.check_file(Path::new(crate::params::CONSTANTS_FILE))
    }

    /// [`FswConstants::check`], naming `origin` (the file the constants came from) in errors.
    pub fn check_file(&self, origin: &Path) -> Result<(), FswError> {
        let refuse = |key: &'static str, value: String, allowed: String| FswError::Constant {
            path: origin.to_path_buf(),
            key,
            value,
            allowed,
        };
        if let Some(a) = self.allowed().iter().find(|a| !a.holds()) {
            return Err(refuse(a.key, a.value.to_string(), a.range()));
        }
        let t = &self.timeline;
        if !(t.ignition_s < t.stage1_separation_s && t.stage1_separation_s < t.stage2_separation_s)
        {
            return Err(refuse(
                "timeline",
                format!(
                    "{} / {} / {}",
                    t.ignition_s, t.stage1_separation_s, t.stage2_separation_s
                ),
                "ignition_s < stage1_separation_s < stage2_separation_s".into(),
            ));
        }
        let e = &self.estimator;
        if !(e.qbar_blend_low_psf < e.qbar_blend_high_psf) {
            return Err(refuse(
                "estimator.qbar_blend_low_psf",
                format!("{} / {}", e.qbar_blend_low_psf, e.qbar_blend_high_psf),
                "qbar_blend_low_psf < qbar_blend_high_psf".into(),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FswParams, EMBEDDED};

    /// Every number in `fsw_params.toml` as (dotted key, indexed key), e.g.
    /// (`geometry.slot2_gimbal_x_ft`, `geometry.slot2_gimbal_x_ft[1]`), with its index.
    fn number_keys() -> Vec<(String, String, Option<usize>)> {
        let doc: toml::Table = toml::from_str(EMBEDDED.constants).unwrap();
        let mut keys = Vec::new();
        for (section, table) in &doc {
            for (name, value) in table.as_table().unwrap() {
                let key = format!("{section}.{name}");
                match value {
                    toml::Value::Array(items) => {
                        for i in 0..items.len() {
                            keys.push((key.clone(), format!("{key}[{i}]"), Some(i)));
                        }
                    }
                    _ => keys.push((key.clone(), key, None)),
                }
            }
        }
        keys
    }

    /// The embedded text with the number at `key` (index `i`) replaced by `v`.
    fn with_value(key: &str, i: Option<usize>, v: f64) -> String {
        let mut doc: toml::Table = toml::from_str(EMBEDDED.constants).unwrap();
        let (section, name) = key.split_once('.').unwrap();
        let slot = doc
            .get_mut(section)
            .and_then(|t| t.as_table_mut())
            .and_then(|t| t.get_mut(name))
            .unwrap();
        match i {
            Some(i) => slot.as_array_mut().unwrap()[i] = toml::Value::Float(v),
            None => *slot = toml::Value::Float(v),
        }
        toml::to_string(&doc).unwrap()
    }

    #[test]
    fn the_committed_constants_are_inside_every_range() {
        let c = FswParams::embedded().unwrap().constants;
        assert!(c.allowed().iter().all(Allowed::holds));
        assert_eq!(
            c.allowed().len(),
            number_keys().len(),
            "every number of fsw_params.toml has a range"
        );
    }

    #[test]
    fn every_number_refuses_nan_infinity_and_a_wild_value_naming_file_key_and_range() {
        let origin = Path::new("/p/fsw_params.toml");
        for (key, indexed, i) in number_keys() {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.0e30, -1.0e30] {
                let text = with_value(&key, i, bad);
                let err = FswParams::parse_constants(origin, &text)
                    .expect_err(&format!("{indexed} = {bad} must be refused"))
                    .to_string();
                assert!(
                    err.contains("/p/fsw_params.toml")
                        && err.contains(&format!("`{indexed}`"))
                        && err.contains("allowed range"),
                    "{indexed} = {bad}: {err}"
                );
            }
        }
    }

    #[test]
    fn bounds_are_inclusive_where_closed_and_exclusive_at_a_positive_zero() {
        let origin = Path::new("fsw_params.toml");
        // A damping ratio of 5 is the top of its range, 5.01 and 0 are not.
        assert!(FswParams::parse_constants(
            origin,
            &with_value("drift_hold.damping_ratio", None, 5.0)
        )
        .is_ok());
        for bad in [5.01, 0.0, 1.0e12] {
            let err = FswParams::parse_constants(
                origin,
                &with_value("drift_hold.damping_ratio", None, bad),
            )
            .unwrap_err()
            .to_string();
            assert!(err.contains("(0e0, 5e0]"), "{err}");
        }
        // Zero switches a lateral guidance term off and is allowed.
        assert!(FswParams::parse_constants(
            origin,
            &with_value("lateral_guidance.phi_per_heading_error", None, 0.0)
        )
        .is_ok());
    }

    #[test]
    fn events_out_of_order_are_refused() {
        let origin = Path::new("fsw_params.toml");
        let text = with_value("timeline.stage1_separation_s", None, 200.0);
        let err = FswParams::parse_constants(origin, &text)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("`timeline`") && err.contains("ignition_s < stage1"),
            "{err}"
        );
        let text = with_value("estimator.qbar_blend_low_psf", None, 90.0);
        let err = FswParams::parse_constants(origin, &text)
            .unwrap_err()
            .to_string();
        assert!(err.contains("qbar_blend_low_psf <"), "{err}");
    }
}
