//! The Zulu data set of [`zulu_vehicle`] as a [`VehicleModel`]: its tables behind the plant's
//! look-up traits, its engines by bus slot, its second-order TVC servo.

use std::sync::Arc;

use zulu_msgs::ENGINE_SLOTS;
use zulu_vehicle::{AeroTable, MassTable, ThrustCurve, VehicleData};

use crate::error::PlantError;
use crate::vehicle_model::{
    AeroCoeffs, AeroLookup, Damping, EngineModel, MassLookup, MassProps, RcsJetModel, ReleaseModel,
    ServoDynamics, StageModel, ThrustLookup, VehicleModel,
};

impl AeroLookup for AeroTable {
    fn coefficients(&self, mach: f64, alpha_rad: f64, beta_rad: f64) -> AeroCoeffs {
        let c = AeroTable::coefficients(self, mach, alpha_rad, beta_rad);
        AeroCoeffs {
            ca: c.ca,
            cy: c.cy,
            cz: c.cz,
            cl: c.cl,
            cm: c.cm,
            cn: c.cn,
        }
    }
}

impl MassLookup for MassTable {
    fn at_mass(&self, mass_slug: f64) -> MassProps {
        let p = MassTable::at_mass(self, mass_slug);
        MassProps {
            mass_slug: p.mass_slug,
            inertia_slug_ft2: p.inertia_slug_ft2,
            cg_ft: p.cg_ft,
        }
    }
}

impl ThrustLookup for ThrustCurve {
    fn thrust_lbf(&self, t_since_ignition_s: f64) -> f64 {
        ThrustCurve::thrust_lbf(self, t_since_ignition_s)
    }
}

/// The vehicle model of the data set. Errors if an engine names a slot outside 0..3 or two
/// engines of a stage share a slot.
pub fn vehicle_model(v: &VehicleData) -> Result<VehicleModel, PlantError> {
    let mut stages = Vec::with_capacity(3);
    for (k, sd) in v.stages.iter().enumerate() {
        let mut engines: [Option<EngineModel>; ENGINE_SLOTS] = [None, None, None];
        for e in &sd.engines {
            if e.slot >= ENGINE_SLOTS {
                return Err(PlantError::Vehicle(format!(
                    "stage {} engine slot {} is not 0..{ENGINE_SLOTS}",
                    k + 1,
                    e.slot
                )));
            }
            if engines[e.slot].is_some() {
                return Err(PlantError::Vehicle(format!(
                    "stage {} has two engines on slot {}",
                    k + 1,
                    e.slot
                )));
            }
            engines[e.slot] = Some(EngineModel {
                gimbal_ft: e.gimbal_ft,
                mount_pitch_rad: e.mount_pitch_rad,
                mount_yaw_rad: e.mount_yaw_rad,
                max_deflection_rad: e.max_deflection_rad,
                rate_limit_rad_s: e.rate_limit_rad_s,
                servo: ServoDynamics::SecondOrder {
                    natural_frequency_rad_s: e.actuator_bandwidth_rad_s,
                    damping_ratio: e.actuator_damping_ratio,
                },
                isp_s: e.isp_s,
                thrust: Arc::new(e.thrust.clone()),
            });
        }
        stages.push(StageModel {
            aero: Arc::new(sd.aero.clone()),
            damping: Damping {
                cl_p: sd.damping.cl_p_per_rad,
                cm_q: sd.damping.cm_q_per_rad,
                cn_r: sd.damping.cn_r_per_rad,
            },
            engines,
            jettison_mass_slug: sd.jettison_mass_slug,
        });
    }
    let stages: [StageModel; 3] = stages
        .try_into()
        .map_err(|_| PlantError::Vehicle("the data set must have exactly 3 stages".into()))?;
    let r = &v.release;
    Ok(VehicleModel {
        stages,
        mass: Arc::new(v.mass_table.clone()),
        sref_ft2: v.geometry.sref_ft2,
        chord_ft: v.geometry.chord_ft,
        span_ft: v.geometry.span_ft,
        mrc_ft: v.geometry.mrc_ft,
        accelerometer_ft: v.accelerometer_ft,
        rcs: v.rcs.map(|j| RcsJetModel {
            location_ft: j.location_ft,
            direction: j.direction,
            max_thrust_lbf: j.max_thrust_lbf,
        }),
        release: ReleaseModel {
            alt_ft: r.alt_ft,
            lat_rad: r.lat_rad,
            lon_rad: r.lon_rad,
            speed_ft_s: r.speed_ft_s,
            gamma_rad: r.gamma_rad,
            heading_rad: r.heading_rad,
            euler_rad: r.euler_rad,
            omega_body_rad_s: r.omega_body_rad_s,
            mass_slug: r.mass_slug,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed data set converts; an unknown engine slot or two engines on one slot
    /// are typed errors.
    #[test]
    fn data_set_converts_and_bad_slots_are_errors() {
        let v = VehicleData::embedded().unwrap();
        let m = vehicle_model(&v).unwrap();
        assert!(m.stages[0].engines[0].is_some() && m.stages[0].engines[1].is_some());
        assert!(m.stages[0].engines[2].is_none() && m.stages[1].engines[2].is_some());
        assert!(m.stages[2].engines[2].is_some());
        assert_eq!(m.mrc_ft, [-228.19, 0.0, 0.0]);
        let mut bad = v.clone();
        bad.stages[1].engines[0].slot = 5;
        assert!(matches!(vehicle_model(&bad), Err(PlantError::Vehicle(e)) if e.contains("slot 5")));
        let mut bad = v.clone();
        bad.stages[0].engines[1].slot = 0;
        assert!(
            matches!(vehicle_model(&bad), Err(PlantError::Vehicle(e)) if e.contains("two engines"))
        );
        let mut bad = v;
        bad.stages[0].engines[0].isp_s = f64::NAN;
        let m = vehicle_model(&bad).unwrap();
        assert!(matches!(
            crate::Model::new(m, crate::PlantConfig::default()),
            Err(PlantError::Vehicle(_))
        ));
    }
}
