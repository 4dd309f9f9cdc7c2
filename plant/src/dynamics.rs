//! The equations of motion and the RK4 substep.
//!
//! Translational motion of the CG is integrated in ECI:
//! `r' = v`, `v' = g(r) + C_eci<-body F_body / m`, with `F_body` every non-gravitational force
//! (aero, thrust, RCS). Rotation, about the current CG in body axes, follows the variable-mass
//! rigid body of the seed's Simulink block ("Custom Variable Mass 6DoF", seed section 3.1):
//! `J w' = M - w x (J w) - J' w`, with `J' = (dJ/dm) m'` from the mass table. The attitude
//! quaternion obeys `q' = q (0, w)/2` and is renormalised after each substep; the mass obeys
//! `m' = -sum T_i / (Isp_i g0)` (RCS propellant is not modelled: the seed gives no RCS Isp).
//! The CG position moves with the mass table (and the configured offset); the integrated
//! position is the CG's, so the structure moves around it: the seed's model does the same.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use zulu_msgs::{ENGINE_SLOTS, RCS_JETS};

use crate::actuators::{self, ActuatorLimits, ServoState};
use crate::env::atmosphere::AtmosphereNear;
use crate::env::earth;
use crate::env::gravity::gravity_ft_s2;
use crate::env::wind;
use crate::faults::{Axis, GimbalFault};
use crate::model::Model;
use crate::state::{PlantState, RigidBody};
use crate::vehicle_model::MassProps;
use crate::vehicle_model::G0_FT_S2;

/// The continuous inputs held over one FSW frame (the discrete events are applied by
/// [`crate::events::apply_events`] at the frame start).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepInput {
    /// Gimbal commands per slot w.r.t. body (rad), mount included.
    pub gimbal_pitch_cmd_rad: [f64; ENGINE_SLOTS],
    pub gimbal_yaw_cmd_rad: [f64; ENGINE_SLOTS],
    /// RCS throttles, -1..1 (clipped).
    pub rcs_throttle: [f64; RCS_JETS],
}

/// Air data at the vehicle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AirData {
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub alt_ft: f64,
    /// Speed relative to the air, wind included (ft/s).
    pub airspeed_ft_s: f64,
    pub mach: f64,
    pub qbar_psf: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    /// Air-relative velocity, body axes (ft/s).
    pub v_air_body_ft_s: [f64; 3],
    /// Steady wind + gusts, local NED (ft/s); turbulence is in body axes, separately.
    pub wind_ned_ft_s: [f64; 3],
}

/// Forces, moments and everything computed on the way, at one state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Loads {
    /// Non-gravitational force, body axes (lbf).
    pub force_body_lbf: Vector3<f64>,
    /// Moment about the current CG, body axes (ft lbf).
    pub moment_body_ft_lbf: Vector3<f64>,
    pub mdot_slug_s: f64,
    pub thrust_lbf: [f64; ENGINE_SLOTS],
    pub rcs_lbf: [f64; RCS_JETS],
    /// Mass properties in use (CG offset applied).
    pub mass: MassProps,
    /// Attitude: body to ECI rotation matrix.
    pub c_eci_body: Matrix3<f64>,
    pub air: AirData,
}

/// Time derivative of the rigid-body state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyRate {
    pub r_dot: Vector3<f64>,
    pub v_dot: Vector3<f64>,
    pub q_dot: Quaternion<f64>,
    pub omega_dot: Vector3<f64>,
    pub m_dot: f64,
}

/// The symmetric inertia tensor of `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` (products as integrals).
pub fn inertia_tensor(i: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], -i[3], -i[4], -i[3], i[1], -i[5], -i[4], -i[5], i[2])
}

/// Direction of the thrust of an engine deflected `dy` (pitch) and `dz` (yaw), body axes
/// (sign conventions of `zulu_msgs::ActuatorCommand`).
pub fn thrust_direction(pitch_rad: f64, yaw_rad: f64) -> Vector3<f64> {
    let (sy, cy) = pitch_rad.sin_cos();
    let (sz, cz) = yaw_rad.sin_cos();
    Vector3::new(cy * cz, sz, -sy * cz)
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// What is evaluated once per RK4 substep, at its start, and held over its four stages:
/// the geodetic frame (the altitude of the other stages is its first-order update along the
/// ellipsoid normal, exact to ~1e-5 ft over a 1 ms substep), the wind, the thrust directions
/// (the gimbals are held over the substep anyway), dJ/dm (piecewise constant in a linearly
/// interpolated mass table), the atmosphere (its exact layer form expanded about the
/// reference altitude, < 1e-12 relative over a substep) and the thrust at the three stage
/// times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubstepFrame {
    r_ref_eci_ft: Vector3<f64>,
    alt_ref_ft: f64,
    /// Ellipsoid normal (up) at the reference point, ECI.
    up_eci: Vector3<f64>,
    lat_rad: f64,
    lon_rad: f64,
    wind_ned_ft_s: [f64; 3],
    wind_eci_ft_s: Vector3<f64>,
    thrust_dir: [Vector3<f64>; ENGINE_SLOTS],
    /// The atmosphere at the reference altitude, expanded for the other stages.
    atmosphere: AtmosphereNear,
    /// Scaled thrust per slot at the RK4 stage times `t_ref`, `t_ref + h/2`, `t_ref + h`
    /// (0 for an unlit or cut-off engine).
    t_ref_s: f64,
    h_s: f64,
    thrust_lbf: [[f64; 3]; ENGINE_SLOTS],
    dj_dm: Matrix3<f64>,
    /// Mass properties at the substep's start and their slope per slug: the table is
    /// piecewise linear in mass, so `mass_ref + slope (m - m_ref)` is the table itself except
    /// within the ~0.1 slug a substep burns of a breakpoint.
    mass_ref: MassProps,
    mass_slope: MassProps,
}

/// The substep frame at the rigid-body state `rb`, time `t_s`.
pub fn substep_frame(
    model: &Model,
    s: &PlantState,
    rb: &RigidBody,
    t_s: f64,
    h_s: f64,
) -> SubstepFrame {
    let cfg = &model.config;
    let c_ecef_eci = earth::dcm_ecef_from_eci(if model.omega_earth_rad_s != 0.0 {
        t_s
    } else {
        0.0
    });
    let geo = earth::ecef_to_geodetic(&(c_ecef_eci * rb.r_eci_ft));
    let (slat, clat) = geo.lat_rad.sin_cos();
    let (slon, clon) = geo.lon_rad.sin_cos();
    let up_eci = c_ecef_eci.transpose() * Vector3::new(clat * clon, clat * slon, slat);
    let mut wind_ned = [0.0; 3];
    if cfg.wind.shear.enabled {
        let mut ne = wind::shear_ne_ft_s(&cfg.wind.shear.profile, geo.alt_ft);
        let turn_deg = cfg.dispersions.wind_direction_offset_deg;
        if turn_deg != 0.0 {
            let (sin, cos) = turn_deg.to_radians().sin_cos();
            ne = [cos * ne[0] - sin * ne[1], sin * ne[0] + cos * ne[1]];
        }
        wind_ned[0] += ne[0];
        wind_ned[1] += ne[1];
    }
    if !cfg.wind.gusts.is_empty() {
        let g = wind::gusts_ned_ft_s(&cfg.wind.gusts, t_s);
        for k in 0..3 {
            wind_ned[k] += g[k];
        }
    }
    let wind_eci = if wind_ned != [0.0; 3] {
        let c_ned_ecef = earth::dcm_ned_from_ecef(geo.lat_rad, geo.lon_rad);
        c_ecef_eci.transpose() * (c_ned_ecef.transpose() * v3(&wind_ned))
    } else {
        Vector3::zeros()
    };
    let mut thrust_dir = [Vector3::zeros(); ENGINE_SLOTS];
    for slot in 0..ENGINE_SLOTS {
        if model.engine(s.stage, slot).is_some() && s.engines[slot].ignition_time_s.is_some() {
            let es = &s.engines[slot];
            let [mp, my] = cfg.dispersions.thrust_misalignment_rad[slot];
            // Added only when set: x + 0.0 turns -0.0 into +0.0.
            thrust_dir[slot] = if mp == 0.0 && my == 0.0 {
                thrust_direction(es.pitch_rad, es.yaw_rad)
            } else {
                thrust_direction(es.pitch_rad + mp, es.yaw_rad + my)
            };
        }
    }
    let heavier = model.vehicle.mass.at_mass(rb.mass_slug);
    let lighter = model.vehicle.mass.at_mass(rb.mass_slug - DM_SLUG);
    let mut mass_slope = MassProps {
        mass_slug: 1.0,
        ..Default::default()
    };
    for k in 0..6 {
        mass_slope.inertia_slug_ft2[k] =
            (heavier.inertia_slug_ft2[k] - lighter.inertia_slug_ft2[k]) / DM_SLUG;
    }
    for k in 0..3 {
        mass_slope.cg_ft[k] = (heavier.cg_ft[k] - lighter.cg_ft[k]) / DM_SLUG;
    }
    let dj_dm = (inertia_tensor(&heavier.inertia_slug_ft2)
        - inertia_tensor(&lighter.inertia_slug_ft2))
        / DM_SLUG;
    SubstepFrame {
        r_ref_eci_ft: rb.r_eci_ft,
        alt_ref_ft: geo.alt_ft,
        up_eci,
        lat_rad: geo.lat_rad,
        lon_rad: geo.lon_rad,
        wind_ned_ft_s: wind_ned,
        wind_eci_ft_s: wind_eci,
        thrust_dir,
        atmosphere: AtmosphereNear::new(geo.alt_ft),
        t_ref_s: t_s,
        h_s,
        thrust_lbf: [0, 1, 2].map(|slot| {
            [t_s, t_s + 0.5 * h_s, t_s + h_s].map(|t| engine_thrust_lbf(model, s, slot, t))
        }),
        dj_dm,
        mass_ref: heavier,
        mass_slope,
    }
}

/// Thrust of the engine on `slot` at `t_s` (lbf, dispersion scale applied; 0 if unlit or cut
/// off).
pub fn engine_thrust_lbf(model: &Model, s: &PlantState, slot: usize, t_s: f64) -> f64 {
    let (Some((owner, e)), es) = (model.engine(s.stage, slot), &s.engines[slot]) else {
        return 0.0;
    };
    match es.ignition_time_s {
        Some(t_ign) if !es.cut_off => {
            let d = &model.config.dispersions;
            // Per stage by the engine's own stage (`owner`): the stage-2 engine lights before
            // the stage-1 separation. A zero delay subtracts 0.0 and a unit scale multiplies
            // by 1.0: exact, so the undispersed flight is bit for bit the flight before these
            // keys existed.
            let since_ignition_s = t_s - t_ign - d.ignition_delay_s[owner];
            let nominal = d.thrust_scale[slot]
                * d.stage_thrust_scale[owner]
                * e.thrust.thrust_lbf(since_ignition_s);
            let faults = &model.config.faults;
            if faults.is_empty() {
                nominal
            } else {
                nominal * crate::faults::thrust_factor(faults, slot, t_s)
            }
        }
        _ => 0.0,
    }
}

/// Forces and moments at the rigid-body state `rb`, time `t_s`, with the discrete part of
/// `s` (stage, engines, gimbals, RCS, turbulence) and the substep frame `f` held.
#[inline]
pub fn loads(model: &Model, s: &PlantState, f: &SubstepFrame, rb: &RigidBody, t_s: f64) -> Loads {
    let veh = &model.vehicle;
    let cfg = &model.config;
    let stage = &veh.stages[s.stage];
    let disp = &cfg.dispersions;

    // Mass properties at the current mass, CG offset per stage.
    let dm = rb.mass_slug - f.mass_ref.mass_slug;
    let mut mass = MassProps {
        mass_slug: rb.mass_slug,
        ..f.mass_ref
    };
    for k in 0..6 {
        mass.inertia_slug_ft2[k] += f.mass_slope.inertia_slug_ft2[k] * dm;
    }
    for k in 0..3 {
        mass.cg_ft[k] += f.mass_slope.cg_ft[k] * dm + disp.cg_offset_ft[s.stage][k];
    }
    let cg = v3(&mass.cg_ft);

    // Frames.
    let q = UnitQuaternion::new_unchecked(rb.q_body_to_eci);
    let c_eci_body = q.to_rotation_matrix().into_inner();
    let c_body_eci = c_eci_body.transpose();
    let w_e = Vector3::new(0.0, 0.0, model.omega_earth_rad_s);
    let alt_ft = f.alt_ref_ft + f.up_eci.dot(&(rb.r_eci_ft - f.r_ref_eci_ft));
    let atm = if alt_ft == f.alt_ref_ft {
        f.atmosphere.reference
    } else {
        f.atmosphere.at(alt_ft)
    };
    let v_rel_eci = rb.v_eci_ft_s - w_e.cross(&rb.r_eci_ft);
    let wind_eci = f.wind_eci_ft_s;
    let wind_ned = f.wind_ned_ft_s;
    let v_air_body = c_body_eci * (v_rel_eci - wind_eci) - v3(&s.turbulence.vel_body_ft_s);
    let airspeed = v_air_body.norm();
    let rho = if disp.density_scale == 1.0 {
        atm.density_slug_ft3
    } else {
        atm.density_slug_ft3 * disp.density_scale
    };
    let qbar = 0.5 * rho * airspeed * airspeed;
    let (alpha, beta) = if airspeed > 1e-6 {
        (
            v_air_body.z.atan2(v_air_body.x),
            (v_air_body.y / airspeed).clamp(-1.0, 1.0).asin(),
        )
    } else {
        (0.0, 0.0)
    };
    let mach = airspeed / atm.speed_of_sound_ft_s;
    let air = AirData {
        lat_rad: f.lat_rad,
        lon_rad: f.lon_rad,
        alt_ft,
        airspeed_ft_s: airspeed,
        mach,
        qbar_psf: qbar,
        alpha_rad: alpha,
        beta_rad: beta,
        v_air_body_ft_s: [v_air_body.x, v_air_body.y, v_air_body.z],
        wind_ned_ft_s: wind_ned,
    };

    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();

    // Aerodynamics about the MRC, moved to the CG; damping from rates relative to the air.
    if qbar > 0.0 && airspeed > 1.0 {
        let c = stage.aero.coefficients(mach, alpha, beta);
        let w_air = rb.omega_body_rad_s - c_body_eci * w_e - v3(&s.turbulence.rates_body_rad_s);
        let d = &stage.damping;
        let (b2v, c2v) = (
            veh.span_ft / (2.0 * airspeed),
            veh.chord_ft / (2.0 * airspeed),
        );
        let k = &disp.aero_scale;
        let ca = k[0] * c.ca;
        let cy = k[1] * c.cy;
        let cz = k[2] * c.cz;
        let cl = k[3] * (c.cl + d.cl_p * w_air.x * b2v);
        let cm = k[4] * (c.cm + d.cm_q * w_air.y * c2v);
        let cn = k[5] * (c.cn + d.cn_r * w_air.z * b2v);
        let qs = qbar * veh.sref_ft2;
        let f_aero = Vector3::new(-qs * ca, qs * cy, qs * cz);
        let m_mrc = Vector3::new(
            qs * veh.span_ft * cl,
            qs * veh.chord_ft * cm,
            qs * veh.span_ft * cn,
        );
        force += f_aero;
        moment += m_mrc + (v3(&veh.mrc_ft) - cg).cross(&f_aero);
    }

    // Propulsion: each lit engine of the flying stage, thrust along its gimballed axis.
    let mut thrust = [0.0; ENGINE_SLOTS];
    let mut mdot = 0.0;
    for slot in 0..ENGINE_SLOTS {
        let Some((_, e)) = model.engine(s.stage, slot) else {
            continue;
        };
        let t_lbf = if t_s == f.t_ref_s {
            f.thrust_lbf[slot][0]
        } else if t_s == f.t_ref_s + 0.5 * f.h_s {
            f.thrust_lbf[slot][1]
        } else if t_s == f.t_ref_s + f.h_s {
            f.thrust_lbf[slot][2]
        } else {
            engine_thrust_lbf(model, s, slot, t_s)
        };
        if !(t_lbf > 0.0) {
            continue;
        }
        thrust[slot] = t_lbf;
        let f_lbf = f.thrust_dir[slot] * t_lbf;
        force += f_lbf;
        moment += (v3(&e.gimbal_ft) - cg).cross(&f_lbf);
        mdot -= t_lbf / (e.isp_s * disp.isp_scale[slot] * G0_FT_S2);
    }

    // RCS jets: continuous throttle along their fixed direction.
    let mut rcs = [0.0; RCS_JETS];
    for j in 0..RCS_JETS {
        let jet = &veh.rcs[j];
        let f_lbf = s.rcs_throttle[j] * jet.max_thrust_lbf;
        if f_lbf == 0.0 {
            continue;
        }
        let f_jet = v3(&jet.direction) * f_lbf;
        rcs[j] = f_lbf;
        force += f_jet;
        moment += (v3(&jet.location_ft) - cg).cross(&f_jet);
    }

    moment += v3(&disp.disturbance_torque_ft_lbf[s.stage]);

    Loads {
        force_body_lbf: force,
        moment_body_ft_lbf: moment,
        mdot_slug_s: mdot,
        thrust_lbf: thrust,
        rcs_lbf: rcs,
        mass,
        c_eci_body,
        air,
    }
}

/// Mass step used for the finite-difference dJ/dm (slug).
const DM_SLUG: f64 = 1.0;

/// State derivative at `rb` (and the loads that produced it).
#[inline]
pub fn derivative(
    model: &Model,
    s: &PlantState,
    f: &SubstepFrame,
    rb: &RigidBody,
    t_s: f64,
) -> (RigidBodyRate, Loads) {
    let l = loads(model, s, f, rb, t_s);
    let a_nongrav_eci = l.c_eci_body * (l.force_body_lbf / rb.mass_slug);
    let g = gravity_ft_s2(&rb.r_eci_ft, model.config.gravity_j2);
    let j = inertia_tensor(&l.mass.inertia_slug_ft2);
    let w = rb.omega_body_rad_s;
    let mut rhs = l.moment_body_ft_lbf - w.cross(&(j * w));
    if l.mdot_slug_s != 0.0 {
        rhs -= f.dj_dm * (l.mdot_slug_s * w);
    }
    let omega_dot = j
        .try_inverse()
        .map(|ji| ji * rhs)
        .unwrap_or_else(|| Vector3::repeat(f64::NAN));
    let q_dot = rb.q_body_to_eci * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
    (
        RigidBodyRate {
            r_dot: rb.v_eci_ft_s,
            v_dot: g + a_nongrav_eci,
            q_dot,
            omega_dot,
            m_dot: l.mdot_slug_s,
        },
        l,
    )
}

fn add(rb: &RigidBody, d: &RigidBodyRate, h: f64) -> RigidBody {
    RigidBody {
        r_eci_ft: rb.r_eci_ft + d.r_dot * h,
        v_eci_ft_s: rb.v_eci_ft_s + d.v_dot * h,
        q_body_to_eci: rb.q_body_to_eci + d.q_dot * h,
        omega_body_rad_s: rb.omega_body_rad_s + d.omega_dot * h,
        mass_slug: rb.mass_slug + d.m_dot * h,
    }
}

/// Advances the actuators of the flying stage by `h_s` towards the commands.
pub fn advance_actuators(model: &Model, s: &mut PlantState, input: &StepInput, h_s: f64) {
    for slot in 0..ENGINE_SLOTS {
        let Some((_, e)) = model.engine(s.stage, slot) else {
            continue;
        };
        let es = &mut s.engines[slot];
        let mut lim = ActuatorLimits {
            mount_rad: e.mount_pitch_rad,
            max_deflection_rad: e.max_deflection_rad,
            rate_limit_rad_s: e.rate_limit_rad_s * model.config.dispersions.actuator_rate_scale,
            servo: e.servo,
        };
        let p = ServoState {
            pos_rad: es.pitch_rad,
            rate_rad_s: es.pitch_rate_rad_s,
        };
        let faults = &model.config.faults;
        let p = faulted_servo(
            faults,
            slot,
            Axis::Pitch,
            s.t_s,
            p,
            input.gimbal_pitch_cmd_rad[slot],
            lim,
            h_s,
        );
        lim.mount_rad = e.mount_yaw_rad;
        let y = ServoState {
            pos_rad: es.yaw_rad,
            rate_rad_s: es.yaw_rate_rad_s,
        };
        let y = faulted_servo(
            faults,
            slot,
            Axis::Yaw,
            s.t_s,
            y,
            input.gimbal_yaw_cmd_rad[slot],
            lim,
            h_s,
        );
        es.pitch_rad = p.pos_rad;
        es.pitch_rate_rad_s = p.rate_rad_s;
        es.yaw_rad = y.pos_rad;
        es.yaw_rate_rad_s = y.rate_rad_s;
    }
    for j in 0..RCS_JETS {
        let cmd = input.rcs_throttle[j].clamp(-1.0, 1.0);
        s.rcs_throttle[j] = if model.config.faults.is_empty() {
            cmd
        } else {
            crate::faults::rcs_throttle(&model.config.faults, j, s.t_s, cmd)
        };
    }
}

/// One servo axis advanced by `h_s` towards `cmd_rad`, under the faults acting on it at
/// `t_s` (stuck: it does not move; hard-over: it is driven to its limit; slow: its rate
/// limit scaled).
#[allow(clippy::too_many_arguments)]
fn faulted_servo(
    faults: &[crate::faults::Fault],
    slot: usize,
    axis: Axis,
    t_s: f64,
    state: ServoState,
    cmd_rad: f64,
    mut lim: ActuatorLimits,
    h_s: f64,
) -> ServoState {
    if faults.is_empty() {
        return actuators::advance(state, cmd_rad, &lim, h_s);
    }
    match crate::faults::gimbal(faults, slot, axis, t_s) {
        GimbalFault::None => actuators::advance(state, cmd_rad, &lim, h_s),
        GimbalFault::Stuck => ServoState {
            pos_rad: state.pos_rad,
            rate_rad_s: 0.0,
        },
        GimbalFault::HardOver(dir) => {
            let limit = lim.mount_rad + dir * lim.max_deflection_rad;
            actuators::advance(state, limit, &lim, h_s)
        }
        GimbalFault::Slow(k) => {
            lim.rate_limit_rad_s *= k;
            actuators::advance(state, cmd_rad, &lim, h_s)
        }
    }
}

/// One RK4 substep of `h_s`: actuators first (held during the substep), then the rigid
/// body, then the turbulence filters (held during the next substep). Pure and
/// allocation-free; the caller checks the result for finiteness.
pub fn step(model: &Model, state: &PlantState, input: &StepInput, h_s: f64) -> PlantState {
    let mut s = *state;
    step_in_place(model, &mut s, input, h_s);
    s
}

/// [`step`] updating the state in place (the frame loop's form: no state copies).
pub fn step_in_place(model: &Model, s: &mut PlantState, input: &StepInput, h_s: f64) {
    advance_actuators(model, s, input, h_s);
    let t = s.t_s;
    let rb = s.body;
    let f = substep_frame(model, s, &rb, t, h_s);
    let (k1, l1) = derivative(model, s, &f, &rb, t);
    let (k2, _) = derivative(model, s, &f, &add(&rb, &k1, 0.5 * h_s), t + 0.5 * h_s);
    let (k3, _) = derivative(model, s, &f, &add(&rb, &k2, 0.5 * h_s), t + 0.5 * h_s);
    let (k4, _) = derivative(model, s, &f, &add(&rb, &k3, h_s), t + h_s);
    let h6 = h_s / 6.0;
    let mut q = rb.q_body_to_eci + (k1.q_dot + (k2.q_dot + k3.q_dot) * 2.0 + k4.q_dot) * h6;
    let n = q.norm();
    if n > 0.0 {
        q /= n;
    }
    s.body = RigidBody {
        r_eci_ft: rb.r_eci_ft + (k1.r_dot + (k2.r_dot + k3.r_dot) * 2.0 + k4.r_dot) * h6,
        v_eci_ft_s: rb.v_eci_ft_s + (k1.v_dot + (k2.v_dot + k3.v_dot) * 2.0 + k4.v_dot) * h6,
        q_body_to_eci: q,
        omega_body_rad_s: rb.omega_body_rad_s
            + (k1.omega_dot + (k2.omega_dot + k3.omega_dot) * 2.0 + k4.omega_dot) * h6,
        mass_slug: rb.mass_slug + (k1.m_dot + 2.0 * (k2.m_dot + k3.m_dot) + k4.m_dot) * h6,
    };
    if model.config.wind.turbulence.enabled {
        s.turbulence.advance(
            &mut s.wind_rng,
            &model.config.wind.turbulence,
            l1.air.airspeed_ft_s,
            l1.air.alt_ft,
            model.vehicle.span_ft,
            h_s,
        );
    }
    s.t_s = t + h_s;
}
