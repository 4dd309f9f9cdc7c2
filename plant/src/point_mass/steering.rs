//! The pitch program of the design trajectory, shaped like the seed's (sections 1.1, 3.2):
//!
//! 1. release to ignition (0-5 s): hold the release attitude (the FSW's RCS pitch hold);
//! 2. after ignition: pitch up at a fixed rate to `theta_peak_deg` while qbar is low, and hold;
//! 3. from `hold_end_s`: bring alpha to zero by `alpha_zero_s` (MaxQ) along
//!    `alpha = alpha_e ((t_q - t)/(t_q - t_h))^k`, `alpha_e` the alpha at `hold_end_s`;
//! 4. gravity turn (alpha = 0) to the first separation;
//! 5. stage 2: alpha piecewise linear, 0 at the separation (no attitude step for the FSW),
//!    `stage2_alpha_mid_deg` half-way, `stage2_alpha_end_deg` at the second separation;
//! 6. stage 3: pitch attitude w.r.t. the local horizontal, continuous at the separation, then
//!    `+ stage3_rate_deg_s * tau + stage3_quad_deg_s2 * tau^2` (slightly nose-down at the
//!    end, as the seed's end states force);
//! 7. after insertion: coast holding the attitude at cutoff (no step in the command).
//!
//! `theta` is the pitch Euler angle w.r.t. local NED (bank 0, yaw along the velocity), so
//! `alpha = theta - gamma`.

/// The free parameters of the pitch program (solved by the shooting in [`super::design`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteeringParams {
    /// Pitch attitude held after the pitch-up (deg).
    pub theta_peak_deg: f64,
    /// End of the attitude hold (s).
    pub hold_end_s: f64,
    /// Time at which alpha reaches zero (s).
    pub alpha_zero_s: f64,
    /// Exponent of the alpha decay.
    pub alpha_shape: f64,
    /// Stage-2 alpha half-way between the separations (deg).
    pub stage2_alpha_mid_deg: f64,
    /// Stage-2 alpha at the second separation (deg).
    pub stage2_alpha_end_deg: f64,
    /// Stage-3 pitch rate w.r.t. the local horizontal (deg/s).
    pub stage3_rate_deg_s: f64,
    /// Stage-3 pitch quadratic term (deg/s^2).
    pub stage3_quad_deg_s2: f64,
}

/// Names of the parameters, in [`SteeringParams::to_vec`] order, with units.
pub const PARAM_NAMES: [(&str, &str); 8] = [
    ("theta_peak_deg", "deg"),
    ("hold_end_s", "s"),
    ("alpha_zero_s", "s"),
    ("alpha_shape", "-"),
    ("stage2_alpha_mid_deg", "deg"),
    ("stage2_alpha_end_deg", "deg"),
    ("stage3_rate_deg_s", "deg/s"),
    ("stage3_quad_deg_s2", "deg/s^2"),
];

impl SteeringParams {
    /// The parameters as a vector.
    pub fn to_vec(&self) -> [f64; 8] {
        [
            self.theta_peak_deg,
            self.hold_end_s,
            self.alpha_zero_s,
            self.alpha_shape,
            self.stage2_alpha_mid_deg,
            self.stage2_alpha_end_deg,
            self.stage3_rate_deg_s,
            self.stage3_quad_deg_s2,
        ]
    }
    /// From a vector in [`PARAM_NAMES`] order.
    pub fn from_vec(v: &[f64; 8]) -> Self {
        Self {
            theta_peak_deg: v[0],
            hold_end_s: v[1],
            alpha_zero_s: v[2],
            alpha_shape: v[3],
            stage2_alpha_mid_deg: v[4],
            stage2_alpha_end_deg: v[5],
            stage3_rate_deg_s: v[6],
            stage3_quad_deg_s2: v[7],
        }
    }
    /// A starting guess for the shooting (a hand-tuned solution: the stage-1 part is very
    /// sensitive, so the search must start near the seed's shape).
    pub fn initial_guess() -> Self {
        Self {
            theta_peak_deg: 86.0,
            hold_end_s: 9.5,
            alpha_zero_s: 36.0,
            alpha_shape: 2.2,
            stage2_alpha_mid_deg: 5.7,
            stage2_alpha_end_deg: -1.0,
            stage3_rate_deg_s: -0.54,
            stage3_quad_deg_s2: 0.00214,
        }
    }
}

/// Fixed features of the program (design constants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteeringFixed {
    /// Release pitch attitude held during the drift (deg).
    pub theta_release_deg: f64,
    /// Ignition (s).
    pub ignition_s: f64,
    /// Pitch-up rate (deg/s): fast (seed l.1326) but well inside the 25 deg/s gimbal rate.
    pub pitch_up_rate_deg_s: f64,
    /// First / second separation (s).
    pub separation_s: [f64; 2],
    /// Insertion cutoff (s).
    pub insertion_s: f64,
}

/// Memory of the program: values latched at phase boundaries (on the step grid).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteeringLatch {
    /// Alpha at `hold_end_s` (deg).
    pub alpha_hold_end_deg: Option<f64>,
    /// Pitch w.r.t. the local horizontal at the second separation (deg).
    pub theta_stage3_start_deg: Option<f64>,
}

/// Pitch attitude (deg) at `t_s` given the current flight-path angle.
pub fn theta_deg(
    p: &SteeringParams,
    f: &SteeringFixed,
    latch: &SteeringLatch,
    t_s: f64,
    gamma_deg: f64,
) -> f64 {
    if t_s < f.ignition_s {
        return f.theta_release_deg;
    }
    if t_s < p.hold_end_s {
        return (f.theta_release_deg + f.pitch_up_rate_deg_s * (t_s - f.ignition_s))
            .min(p.theta_peak_deg);
    }
    if t_s < p.alpha_zero_s {
        let a_e = latch
            .alpha_hold_end_deg
            .unwrap_or(p.theta_peak_deg - gamma_deg);
        let s = ((p.alpha_zero_s - t_s) / (p.alpha_zero_s - p.hold_end_s)).clamp(0.0, 1.0);
        return gamma_deg + a_e * s.powf(p.alpha_shape);
    }
    if t_s < f.separation_s[0] {
        return gamma_deg;
    }
    if t_s < f.separation_s[1] {
        let w = (t_s - f.separation_s[0]) / (f.separation_s[1] - f.separation_s[0]);
        let alpha = if w < 0.5 {
            2.0 * w * p.stage2_alpha_mid_deg
        } else {
            p.stage2_alpha_mid_deg
                + (2.0 * w - 1.0) * (p.stage2_alpha_end_deg - p.stage2_alpha_mid_deg)
        };
        return gamma_deg + alpha;
    }
    // Stage 3, and after insertion its attitude at cutoff held (a coasting vehicle holds its
    // attitude; turning it to the velocity would put a ~17 deg step in the FSW's command at
    // cutoff, which it would fly as a ramp over the last command interval of the burn).
    let tau = t_s.min(f.insertion_s) - f.separation_s[1];
    let th0 = latch
        .theta_stage3_start_deg
        .unwrap_or(gamma_deg + p.stage2_alpha_end_deg);
    th0 + p.stage3_rate_deg_s * tau + p.stage3_quad_deg_s2 * tau * tau
}
