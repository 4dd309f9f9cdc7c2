//! Time-slice closed loops like the seed's Sim.Mdl (sections 2.3.3, 2.4.2, 4.2.5, 4.3.6): the
//! FSW's own control-law, estimator and mixing functions, running at 100 Hz with a zero-order
//! hold, against rigid linear vehicle models at T30 (seed l.758-789) and T100 (derived, see
//! `t100`), plus the stability margins of the rigid T30 pitch loop from its loop transfer
//! function. Results are printed (`cargo test -- --nocapture`) for the report.

mod common;

use nalgebra::{Complex, DMatrix, DVector};
use zulu_fsw::angle_estimator::{AngleEstimator, AngleEstimatorInputs};
use zulu_fsw::lateral_fcs::{
    heading_command, lateral_demands, lateral_errors, lateral_guidance, LateralGuidanceGains,
};
use zulu_fsw::mixing::{
    mix_stage1, mix_upper_stage, rcs_roll_throttles, Demands, GimbalLimits, RcsRollGains,
};
use zulu_fsw::pitch_fcs::{PitchFcs, PitchInputs};
use zulu_fsw::{EstimatorCoefficients, FcsGains};

const D2R: f64 = std::f64::consts::PI / 180.0;
const G: f64 = 32.174;
const DT: f64 = 0.01;

/// One flight condition, everything in ft, slug, lbf, s, rad.
#[derive(Clone, Copy, Debug)]
struct Condition {
    t_s: f64,
    mass: f64,
    ixx: f64,
    iyy: f64,
    izz: f64,
    qbar: f64,
    v: f64,
    sref: f64,
    chord: f64,
    /// Total thrust of the controlling engines.
    thrust: f64,
    /// Axial aero force qbar S CA0.
    axial: f64,
    /// Gimbal-to-CG arm (ft, > 0) and the stage-1 engines' lateral offset.
    l_g: f64,
    y_g: f64,
    /// Per rad, about the CG.
    cz_alpha: f64,
    cm_alpha: f64,
    cy_beta: f64,
    cn_beta: f64,
    cl_beta: f64,
    theta0: f64,
    gamma0: f64,
    alpha0: f64,
    /// Accelerometer x minus CG x (ft).
    accel_arm: f64,
    upper_stage: bool,
}

/// Seed T30 (Zulu_T30.Inp, l.758-789). Cm_alpha and Cn_beta are given about the MRC
/// (-228.19 ft); the CG is at -226.761 ft, 1.429 ft ahead, so about the CG
/// Cm = Cm_alpha + (1.429/c) CZ_alpha and Cn = Cn_beta - (1.429/b) CY_beta.
fn t30() -> Condition {
    let (c, arm) = (7.761, -226.761 - (-228.19));
    Condition {
        t_s: 30.0,
        mass: 10600.0,
        ixx: 562_971.0,
        iyy: 1.804e6,
        izz: 2.28217e6,
        qbar: 212.0,
        v: 1270.0,
        sref: 47.308,
        chord: c,
        thrust: 2.0 * 450_308.0,
        axial: 212.0 * 47.308 * 1.00789,
        l_g: -226.761 - (-244.62),
        y_g: 8.67,
        cz_alpha: -0.3678 / D2R,
        cm_alpha: (0.83215 + arm / c * -0.3678) / D2R,
        cy_beta: -0.062 / D2R,
        cn_beta: (-0.2756 - arm / c * -0.062) / D2R,
        cl_beta: -0.0107 / D2R,
        theta0: 62.78 * D2R,
        gamma0: (62.78 - 4.88) * D2R,
        alpha0: 4.88 * D2R,
        accel_arm: -225.0 - (-226.761),
        upper_stage: false,
    }
}

/// T100, derived (the seed has no T100 data file, only its gains, l.978-995):
/// * mass 4932.7 slug: linear between the stage-2 start/end masses 5302.8 / 1988.5 slug
///   (l.336-345) over 91.2-170 s; thrust 370 klb (seed-analysis.md, l.438 "380,000 average");
/// * arm l_g = 39.6 ft from the FSW's believed stage-2 CG (-205 ft) to the gimbal (-244.6 ft);
///   Iyy = Kml2 T l_g = 0.129 * 370e3 * 39.6 = 1.890e6 and Izz = 0.132 T l_g = 1.934e6, i.e.
///   the table's mixing gains are taken as exact (they are Iyy/(T l_g), seed-analysis.md);
///   Ixx = 36,000 slug ft^2, 9 % above the FSW's 33,000 belief, so the jets' fixed roll gain
///   is exercised off-nominal;
/// * h 210 kft, V 6000 ft/s (between the seed's 180 kft at 91.2 s and 450 kft / 13,000 ft/s
///   at 170 s, l.144, l.456): qbar from the FSW atmosphere, ~6.6 psf;
/// * stage-2 aero of a slender cylinder: CN_alpha = 2/rad (CZ_alpha = -0.035/deg), centre of
///   pressure near the nose ~105 ft ahead of the CG: Cm_alpha = +0.47/deg (unstable);
///   the same in yaw, Cl_beta = 0; gamma 30 deg, alpha 0 (gravity turn).
fn t100() -> Condition {
    let thrust = 370_000.0;
    let l_g = -205.0 - (-244.6);
    let qbar = zulu_fsw::atmosphere::qbar_psf(210_000.0, 6000.0);
    Condition {
        t_s: 100.0,
        mass: 4932.7,
        ixx: 36_000.0,
        iyy: 0.129 * thrust * l_g,
        izz: 0.132 * thrust * l_g,
        qbar,
        v: 6000.0,
        sref: 47.308,
        chord: 7.761,
        thrust,
        axial: qbar * 47.308 * 0.5,
        l_g,
        y_g: 0.0,
        cz_alpha: -0.035 / D2R,
        cm_alpha: 0.47 / D2R,
        cy_beta: -0.035 / D2R,
        cn_beta: -0.47 / D2R,
        cl_beta: 0.0,
        theta0: 30.0 * D2R,
        gamma0: 30.0 * D2R,
        alpha0: 0.0,
        accel_arm: -225.0 - (-205.0),
        upper_stage: true,
    }
}

impl Condition {
    fn qs(&self) -> f64 {
        self.qbar * self.sref
    }
    /// Pitch plant x = [theta, q, gamma], u = [pitch gimbal perturbation (rad)].
    fn pitch_ab(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let mv = self.mass * self.v;
        let m_alpha = self.qs() * self.chord * self.cm_alpha / self.iyy;
        let m_delta = -self.thrust * self.l_g / self.iyy;
        let z_alpha = (self.thrust - self.axial - self.qs() * self.cz_alpha) / mv;
        let z_delta = self.thrust / mv;
        let g_gamma = G * self.gamma0.sin() / self.v;
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(3, 3, &[
            0.0, 1.0, 0.0,
            m_alpha, 0.0, -m_alpha,
            z_alpha, 0.0, g_gamma - z_alpha,
        ]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, m_delta, z_delta]);
        (a, b)
    }
    /// Lateral plant x = [phi, p, psi, r, beta], u = [differential pitch dy1-dy2 (stage 1) or
    /// RCS differential throttle u (upper stages), common yaw gimbal dz].
    fn lateral_ab(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let mv = self.mass * self.v;
        let span = self.chord;
        let l_beta = self.qs() * span * self.cl_beta / self.ixx;
        let n_beta = self.qs() * span * self.cn_beta / self.izz;
        let y_beta = (self.qs() * self.cy_beta - (self.thrust - self.axial)) / mv;
        let (tt, ct) = (self.theta0.tan(), self.theta0.cos());
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(5, 5, &[
            0.0, 1.0, 0.0, tt, 0.0,
            0.0, 0.0, 0.0, 0.0, l_beta,
            0.0, 0.0, 0.0, 1.0 / ct, 0.0,
            0.0, 0.0, 0.0, 0.0, n_beta,
            G * ct / self.v, self.alpha0.sin(), 0.0, -self.alpha0.cos(), y_beta,
        ]);
        // Roll effectiveness: stage 1 y_g T/2 per rad of (dy1 - dy2); upper stage 2*800*4 per
        // unit of differential throttle.
        let l_u = if self.upper_stage {
            2.0 * 800.0 * 4.0 / self.ixx
        } else {
            self.y_g * self.thrust / 2.0 / self.ixx
        };
        let n_dz = -self.thrust * self.l_g / self.izz;
        #[rustfmt::skip]
        let b = DMatrix::from_row_slice(5, 2, &[
            0.0, 0.0,
            l_u, 0.0,
            0.0, 0.0,
            0.0, n_dz,
            0.0, self.thrust / mv,
        ]);
        (a, b)
    }
}

fn rk4(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    x: &DVector<f64>,
    u: &DVector<f64>,
    dt: f64,
) -> DVector<f64> {
    let f = |x: &DVector<f64>| a * x + b * u;
    let k1 = f(x);
    let k2 = f(&(x + &k1 * (dt / 2.0)));
    let k3 = f(&(x + &k2 * (dt / 2.0)));
    let k4 = f(&(x + &k3 * dt));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

fn limits() -> GimbalLimits {
    GimbalLimits {
        mount_pitch_rad: 0.7 * D2R,
        mount_yaw_rad: 0.0,
        max_deflection_rad: 5.0 * D2R,
    }
}

struct PitchRun {
    t: Vec<f64>,
    theta: Vec<f64>,
    gamma: Vec<f64>,
    alpha: Vec<f64>,
    alpha_est: Vec<f64>,
    delta: Vec<f64>,
}

/// Closed pitch loop: PitchFcs + alpha estimator + stage mixing, 100 Hz ZOH, on the plant.
fn run_pitch(
    c: &Condition,
    gains: &FcsGains,
    theta_cmd: f64,
    gamma_cmd: f64,
    t_end: f64,
) -> PitchRun {
    let (a, b) = c.pitch_ab();
    let lim = limits();
    let mut fcs = PitchFcs::new(zulu_fsw::FswConfig::default().gamma_integral_limit_deg_s * D2R);
    let mut est = AngleEstimator::new(17.0, DT, 30.0, 60.0, 60.0 * D2R);
    let coeffs = EstimatorCoefficients {
        cz_alpha_per_rad: c.cz_alpha,
        cz0: 0.0,
        cy_beta_per_rad: c.cy_beta,
    };
    let mut x = DVector::zeros(3);
    let mut run = PitchRun {
        t: vec![],
        theta: vec![],
        gamma: vec![],
        alpha: vec![],
        alpha_est: vec![],
        delta: vec![],
    };
    let mut delta = 0.0;
    let mut sat = 0.0;
    let n = (t_end / DT).round() as usize;
    for k in 0..=n {
        let (theta, q, gamma) = (x[0], x[1], x[2]);
        let alpha = theta - gamma;
        // Accelerometer (perturbation): f_z = (qS CZa alpha - T delta)/m at the CG, minus
        // q_dot times the arm at the sensor.
        let xdot = &a * &x + &b * DVector::from_element(1, delta);
        let fz = (c.qs() * c.cz_alpha * alpha - c.thrust * delta) / c.mass - xdot[1] * c.accel_arm;
        let thrust = if c.upper_stage {
            [0.0, 0.0, c.thrust]
        } else {
            [c.thrust / 2.0, c.thrust / 2.0, 0.0]
        };
        let e = est.update(&AngleEstimatorInputs {
            accel_ft_s2: [0.0, 0.0, fz],
            gyro_rad_s: [0.0, q, 0.0],
            qbar_psf: c.qbar,
            sref_ft2: c.sref,
            mass_slug: c.mass,
            coeffs,
            thrust_lbf: thrust,
            gimbal_pitch_rad: [delta; 3],
            gimbal_yaw_rad: [0.0; 3],
            rcs_force_z_lbf: 0.0,
            lever_arm_x_ft: c.accel_arm,
            nav_alpha_rad: alpha,
            nav_beta_rad: 0.0,
        });
        let (demand, _) = fcs.update(
            &gains.kq,
            &PitchInputs {
                theta_rad: theta,
                q_rad_s: q,
                alpha_est_rad: e.alpha_rad,
                gamma_rad: gamma,
                theta_cmd_rad: theta_cmd,
                gamma_cmd_rad: gamma_cmd,
            },
            DT,
            sat,
        );
        let d = Demands {
            roll: 0.0,
            pitch: demand,
            yaw: 0.0,
        };
        let g = if c.upper_stage {
            mix_upper_stage(&d, gains, &lim, lim.mount_pitch_rad)
        } else {
            mix_stage1(&d, gains, &lim)
        };
        sat = g.pitch_saturation;
        let slot = if c.upper_stage { 2 } else { 0 };
        delta = g.pitch_rad[slot] - lim.mount_pitch_rad;
        run.t.push(k as f64 * DT);
        run.theta.push(theta);
        run.gamma.push(gamma);
        run.alpha.push(alpha);
        run.alpha_est.push(e.alpha_rad);
        run.delta.push(delta);
        let u = DVector::from_element(1, delta);
        for _ in 0..4 {
            x = rk4(&a, &b, &x, &u, DT / 4.0);
        }
    }
    run
}

/// Step metrics of `y` towards `target`: 10-90 % rise time, overshoot (% of the step), value at
/// `t_eval`.
fn metrics(t: &[f64], y: &[f64], target: f64, t_eval: f64) -> (f64, f64, f64) {
    let t10 = t
        .iter()
        .zip(y)
        .find(|(_, v)| **v / target >= 0.1)
        .map_or(f64::NAN, |(t, _)| *t);
    let t90 = t
        .iter()
        .zip(y)
        .find(|(_, v)| **v / target >= 0.9)
        .map_or(f64::NAN, |(t, _)| *t);
    let peak = y.iter().map(|v| v / target).fold(f64::MIN, f64::max);
    let i = t.iter().position(|tt| *tt >= t_eval - 1e-9).unwrap();
    (t90 - t10, (peak - 1.0).max(0.0) * 100.0, y[i])
}

fn value_at(t: &[f64], y: &[f64], t_eval: f64) -> f64 {
    y[t.iter().position(|tt| *tt >= t_eval - 1e-9).unwrap()]
}

fn pitch_steps(c: &Condition) {
    let gains = common::gains().at(c.t_s);
    // 2 deg gamma step, theta not commanded (seed 4.2.5, Fig. 4.6). The flight path turns only
    // through the normal force, gamma_dot = Z_alpha alpha (Z_alpha = (T - A + qS|CZa|)/(mV)
    // = 0.082/s at T30, 0.0125/s at T100), and the table's gains hold theta hard
    // (Kq_gmi/Kq_the = 0.02 at T30), so the seed's "gamma response is slow": the physics
    // supports "moves the right way at once, no overshoot beyond 25 %, zero steady-state error"
    // (the integral), not "settled in 10 s".
    let r = run_pitch(c, &gains, 0.0, 2.0 * D2R, 200.0);
    let (rise, over, g10) = metrics(&r.t, &r.gamma, 2.0 * D2R, 10.0);
    let g200 = value_at(&r.t, &r.gamma, 200.0);
    let settle = settling_time(&r.t, &r.gamma, 2.0 * D2R, 0.05);
    let dmax = r.delta.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let est_err = r
        .alpha
        .iter()
        .zip(&r.alpha_est)
        .skip(20)
        .fold(0.0f64, |m, (a, e)| m.max((a - e).abs()));
    println!(
        "T{:.0} gamma step 2 deg (theta not commanded): rise(10-90) {rise:.1} s, overshoot {over:.1} %, 5 % settling {settle:.1} s, gamma(10 s) {:.3} deg, ss error (200 s) {:.4} deg, theta(200 s) {:.3} deg, max |gimbal| {:.3} deg, max |alpha_est - alpha| {:.3} deg",
        c.t_s, g10 / D2R, (g200 - 2.0 * D2R) / D2R, value_at(&r.t, &r.theta, 200.0) / D2R, dmax / D2R, est_err / D2R
    );
    assert!(
        r.gamma.iter().all(|v| v.is_finite() && v.abs() < 4.0 * D2R),
        "gamma bounded"
    );
    assert!(
        g10 > 0.1 * 2.0 * D2R && g10 < 1.1 * 2.0 * D2R,
        "gamma moving to the command at 10 s: {}",
        g10 / D2R
    );
    assert!(
        (g200 - 2.0 * D2R).abs() < 0.02 * D2R,
        "no steady-state gamma error: {}",
        g200 / D2R
    );
    assert!(over < 25.0, "gamma overshoot {over} %");
    assert!(dmax < 5.0 * D2R, "gimbal inside its travel");
    assert!(
        est_err < 0.1 * D2R,
        "alpha estimate tracks alpha: {}",
        est_err / D2R
    );

    // 1 deg theta step, gamma command 0 (seed 4.2.5, Fig. 4.7): theta responds fast, then drifts
    // back because the gamma integral returns gamma to its command, and at gamma = gamma_cmd the
    // path needs alpha ~ 0, i.e. theta ~ gamma_cmd. So: fast rise, small overshoot, theta below
    // the command by 10 s (the drift), and gamma with no steady-state error.
    let r = run_pitch(c, &gains, 1.0 * D2R, 0.0, 200.0);
    let (rise, over, th10) = metrics(&r.t, &r.theta, 1.0 * D2R, 10.0);
    let th200 = value_at(&r.t, &r.theta, 200.0);
    let g_peak = r.gamma.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let g200 = value_at(&r.t, &r.gamma, 200.0);
    println!(
        "T{:.0} theta step 1 deg (gamma cmd 0): rise(10-90) {rise:.2} s, overshoot {over:.1} %, theta(2 s) {:.3} deg, theta(10 s) {:.3} deg, theta(200 s) {:.4} deg, max |gamma| {:.3} deg, gamma ss error (200 s) {:.4} deg",
        c.t_s, value_at(&r.t, &r.theta, 2.0) / D2R, th10 / D2R, th200 / D2R, g_peak / D2R, g200 / D2R
    );
    assert!(rise < 2.0, "fast attitude response: {rise} s");
    assert!(over < 30.0, "theta overshoot {over} %");
    assert!(
        th10 < 1.0 * D2R && th10 > 0.0,
        "theta drifts back from the command: {}",
        th10 / D2R
    );
    assert!(
        th200.abs() < 0.3 * D2R,
        "theta returns towards gamma_cmd: {}",
        th200 / D2R
    );
    assert!(
        g200.abs() < 0.02 * D2R,
        "gamma returns to its command: {}",
        g200 / D2R
    );
}

/// Last time `y` is outside `frac` of `target` (NaN if it never settles).
fn settling_time(t: &[f64], y: &[f64], target: f64, frac: f64) -> f64 {
    match y
        .iter()
        .rposition(|v| (v - target).abs() > frac * target.abs())
    {
        Some(i) if i + 1 < t.len() => t[i + 1],
        Some(_) => f64::NAN,
        None => 0.0,
    }
}

struct LatRun {
    t: Vec<f64>,
    phi: Vec<f64>,
    psi: Vec<f64>,
    beta: Vec<f64>,
    beta_est: Vec<f64>,
    u_max: [f64; 2],
}

fn run_lateral(c: &Condition, gains: &FcsGains, phi_cmd: f64, psi_cmd: f64, t_end: f64) -> LatRun {
    let (a, b) = c.lateral_ab();
    let lim = limits();
    let mut est = AngleEstimator::new(17.0, DT, 30.0, 60.0, 60.0 * D2R);
    let coeffs = EstimatorCoefficients {
        cz_alpha_per_rad: c.cz_alpha,
        cz0: 0.0,
        cy_beta_per_rad: c.cy_beta,
    };
    let rcs = RcsRollGains::new(33_000.0, 800.0, 4.0, 0.0);
    let mut x = DVector::zeros(5);
    let mut u = DVector::zeros(2);
    let mut run = LatRun {
        t: vec![],
        phi: vec![],
        psi: vec![],
        beta: vec![],
        beta_est: vec![],
        u_max: [0.0; 2],
    };
    let n = (t_end / DT).round() as usize;
    for k in 0..=n {
        let (phi, p, psi, r, beta) = (x[0], x[1], x[2], x[3], x[4]);
        let xdot = &a * &x + &b * &u;
        let dz = u[1];
        let fy = (c.qs() * c.cy_beta * beta + c.thrust * dz) / c.mass + xdot[3] * c.accel_arm;
        let thrust = if c.upper_stage {
            [0.0, 0.0, c.thrust]
        } else {
            [c.thrust / 2.0, c.thrust / 2.0, 0.0]
        };
        let e = est.update(&AngleEstimatorInputs {
            accel_ft_s2: [0.0, fy, 0.0],
            gyro_rad_s: [p, 0.0, r],
            qbar_psf: c.qbar,
            sref_ft2: c.sref,
            mass_slug: c.mass,
            coeffs,
            thrust_lbf: thrust,
            gimbal_pitch_rad: [0.0; 3],
            gimbal_yaw_rad: [dz; 3],
            rcs_force_z_lbf: 0.0,
            lever_arm_x_ft: c.accel_arm,
            nav_alpha_rad: 0.0,
            nav_beta_rad: beta,
        });
        let xe = lateral_errors(&[phi, 0.0, psi], &[p, 0.0, r], phi_cmd, psi_cmd, e.beta_rad);
        let (roll, yaw) = lateral_demands(&gains.kp, &gains.kr, &xe);
        let d = Demands {
            roll,
            pitch: 0.0,
            yaw,
        };
        if c.upper_stage {
            let g = mix_upper_stage(&d, gains, &lim, lim.mount_pitch_rad);
            let jets = rcs_roll_throttles(roll, g.yaw_rad[2], 0.0, c.thrust, &rcs);
            u[0] = jets[1];
            u[1] = g.yaw_rad[2];
        } else {
            let g = mix_stage1(&d, gains, &lim);
            u[0] = g.pitch_rad[0] - g.pitch_rad[1];
            u[1] = g.yaw_rad[0];
        }
        run.u_max[0] = run.u_max[0].max(u[0].abs());
        run.u_max[1] = run.u_max[1].max(u[1].abs());
        run.t.push(k as f64 * DT);
        run.phi.push(phi);
        run.psi.push(psi);
        run.beta.push(beta);
        run.beta_est.push(e.beta_rad);
        for _ in 0..4 {
            x = rk4(&a, &b, &x, &u, DT / 4.0);
        }
    }
    run
}

fn lateral_steps(c: &Condition) {
    let gains = common::gains().at(c.t_s);
    for (name, phi_c, psi_c) in [
        ("roll", 2.0 * D2R, 0.0),
        ("yaw", 0.0, 2.0 * D2R),
        ("roll+yaw", 2.0 * D2R, 2.0 * D2R),
    ] {
        let r = run_lateral(c, &gains, phi_c, psi_c, 20.0);
        let mut line = format!("T{:.0} lateral {name} step 2 deg:", c.t_s);
        for (axis, y, target) in [("phi", &r.phi, phi_c), ("psi", &r.psi, psi_c)] {
            if target != 0.0 {
                let (rise, over, v10) = metrics(&r.t, y, target, 10.0);
                line += &format!(
                    " {axis} rise {rise:.2} s overshoot {over:.1} % err(10 s) {:.4} deg;",
                    (v10 - target) / D2R
                );
                assert!(rise < 5.0, "{name}: {axis} rise {rise}");
                assert!(over < 30.0, "{name}: {axis} overshoot {over}");
                assert!(
                    (v10 - target).abs() < 0.05 * target.abs(),
                    "{name}: {axis} at 10 s {}",
                    v10 / D2R
                );
            } else {
                let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                line += &format!(" {axis} peak cross-coupling {:.3} deg;", peak / D2R);
                assert!(
                    value_at(&r.t, y, 10.0).abs() < 0.1 * D2R,
                    "{name}: {axis} returns to 0"
                );
            }
        }
        let bmax = r.beta.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let best = r
            .beta
            .iter()
            .zip(&r.beta_est)
            .skip(20)
            .fold(0.0f64, |m, (b, e)| m.max((b - e).abs()));
        line += &format!(
            " max |beta| {:.3} deg, max |beta_est - beta| {:.2e} deg, max |u_roll| {:.4}, max |dz| {:.3} deg",
            bmax / D2R,
            best / D2R,
            r.u_max[0],
            r.u_max[1] / D2R
        );
        println!("{line}");
        assert!(
            r.phi
                .iter()
                .chain(&r.psi)
                .all(|v| v.is_finite() && v.abs() < 5.0 * D2R),
            "{name}: bounded"
        );
        assert!(r.u_max[1] < 5.0 * D2R, "{name}: yaw gimbal inside travel");
        if c.upper_stage {
            assert!(r.u_max[0] <= 1.0, "jets within throttle");
        }
    }
}

#[test]
fn t30_pitch_gamma_and_theta_steps() {
    pitch_steps(&t30());
}

#[test]
fn t100_pitch_gamma_and_theta_steps() {
    pitch_steps(&t100());
}

#[test]
fn t30_lateral_roll_and_yaw_steps() {
    lateral_steps(&t30());
}

#[test]
fn t100_lateral_roll_and_yaw_steps() {
    lateral_steps(&t100());
}

/// Closed-loop matrices of the continuous rigid T30 pitch loop, broken at the demand:
/// x = [theta, q, gamma, gamma integral], x' = A x + B u_demand, loop u = -K x with the mixing
/// Kml2 folded into B. (Alpha = theta - gamma: the estimator is exact at steady state; its
/// washout dynamics are above the loop crossover.)
fn pitch_loop(c: &Condition, g: &FcsGains, delay_s: f64) -> impl Fn(f64) -> Complex<f64> {
    let (ap, bp) = c.pitch_ab();
    let mut a = DMatrix::zeros(4, 4);
    a.view_mut((0, 0), (3, 3)).copy_from(&ap);
    a[(3, 2)] = 1.0;
    let mut b = DMatrix::zeros(4, 1);
    for i in 0..3 {
        b[(i, 0)] = bp[(i, 0)] * g.kml_pitch;
    }
    // u = -(k0 theta + k1 q + k2 (theta - gamma) + k3 xi)
    let k = DMatrix::from_row_slice(1, 4, &[g.kq[0] + g.kq[2], g.kq[1], -g.kq[2], g.kq[3]]);
    let closed = &a - &b * &k;
    let eig = closed.complex_eigenvalues();
    assert!(
        eig.iter().all(|l| l.re < 0.0),
        "closed loop unstable: {eig:?}"
    );
    let open_eig = a.complex_eigenvalues();
    assert!(
        open_eig.iter().any(|l| l.re > 0.5),
        "the T30 airframe is unstable open loop: {open_eig:?}"
    );
    let ac = a.map(|v| Complex::new(v, 0.0));
    let bc = b.map(|v| Complex::new(v, 0.0));
    let kc = k.map(|v| Complex::new(v, 0.0));
    move |w: f64| {
        let s = Complex::new(0.0, w);
        let m = DMatrix::<Complex<f64>>::identity(4, 4) * s - &ac;
        let x = m.lu().solve(&bc).expect("jw not an eigenvalue");
        (&kc * x)[(0, 0)] * Complex::new(0.0, -w * delay_s).exp()
    }
}

/// One margin: (frequency rad/s, margin dB or deg).
type Margin = (f64, f64);

/// Gain margins (dB, at every crossing of the negative real axis: positive = how much the
/// gain can rise for |L| < 1 crossings, or fall for |L| > 1 crossings) and phase margins (deg,
/// at every |L| = 1 crossing).
fn margins(l: impl Fn(f64) -> Complex<f64>) -> (Vec<Margin>, Vec<Margin>) {
    let ws: Vec<f64> = (0..=40_000)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / 40_000.0))
        .collect();
    let vals: Vec<Complex<f64>> = ws.iter().map(|w| l(*w)).collect();
    let (mut gm, mut pm) = (vec![], vec![]);
    for i in 1..ws.len() {
        let (a, b) = (vals[i - 1], vals[i]);
        if a.im.signum() != b.im.signum() && (a.re + b.re) < 0.0 {
            let f = a.im / (a.im - b.im);
            let re = a.re + f * (b.re - a.re);
            gm.push((ws[i], (20.0 * (-re).log10()).abs()));
        }
        if (a.norm() - 1.0).signum() != (b.norm() - 1.0).signum() {
            pm.push((ws[i], 180.0 - b.arg().abs().to_degrees()));
        }
    }
    (gm, pm)
}

#[test]
fn t30_rigid_pitch_loop_margins() {
    let c = t30();
    let g = common::gains().at(30.0);
    for (label, delay) in [
        ("continuous", 0.0),
        ("with 15 ms delay (1 FSW cycle + ZOH)", 0.015),
    ] {
        let (gm, pm) = margins(pitch_loop(&c, &g, delay));
        println!("T30 rigid pitch loop, {label}: gain margins (rad/s, dB) {gm:.2?}; phase margins (rad/s, deg) {pm:.2?}");
        assert!(!pm.is_empty() && !gm.is_empty());
        for (w, m) in &gm {
            assert!(*m >= 6.0, "gain margin {m:.2} dB at {w:.3} rad/s");
        }
        for (w, m) in &pm {
            assert!(*m >= 30.0, "phase margin {m:.1} deg at {w:.3} rad/s");
        }
    }
}

/// Lateral guidance (Fig. 2.3/3.19) closing the flight-direction loop on the T30 lateral
/// model: the seed's 2 deg heading change commanded at 40 s (here at t = 0 of the slice).
/// The velocity heading of the linear model is chi = psi + beta / cos(gamma0) (beta > 0: the
/// velocity points right of the nose). Gains from fsw_params.toml.
#[test]
fn t30_heading_change_through_lateral_guidance() {
    let c = t30();
    let gains = common::gains().at(30.0);
    let lg = FswParamsGuidance::load();
    let (a, b) = c.lateral_ab();
    let lim = limits();
    let mut x = DVector::zeros(5);
    let mut u = DVector::zeros(2);
    let change = 2.0 * D2R;
    let (mut t_in_band, mut chi_peak, mut beta_max, mut phi_max) =
        (f64::NAN, 0.0f64, 0.0f64, 0.0f64);
    let n = (60.0 / DT) as usize;
    let mut chi = 0.0;
    for k in 0..=n {
        let t = k as f64 * DT;
        let (phi, p, psi, r, beta) = (x[0], x[1], x[2], x[3], x[4]);
        chi = psi + beta / c.gamma0.cos();
        let chi_cmd = heading_command(
            0.0,
            change,
            0.0,
            zulu_fsw::FswConfig::default().heading_change_rate_deg_s * D2R,
            t,
        );
        let (phi_cmd, psi_cmd) = lateral_guidance(&lg, chi_cmd, chi);
        let xe = lateral_errors(&[phi, 0.0, psi], &[p, 0.0, r], phi_cmd, psi_cmd, beta);
        let (roll, yaw) = lateral_demands(&gains.kp, &gains.kr, &xe);
        let g = mix_stage1(
            &Demands {
                roll,
                pitch: 0.0,
                yaw,
            },
            &gains,
            &lim,
        );
        u[0] = g.pitch_rad[0] - g.pitch_rad[1];
        u[1] = g.yaw_rad[0];
        if (chi - change).abs() > 0.1 * change {
            t_in_band = f64::NAN;
        } else if t_in_band.is_nan() {
            t_in_band = t;
        }
        chi_peak = chi_peak.max(chi);
        beta_max = beta_max.max(beta.abs());
        phi_max = phi_max.max(phi.abs());
        for _ in 0..4 {
            x = rk4(&a, &b, &x, &u, DT / 4.0);
        }
    }
    println!(
        "T30 heading change 2 deg: within 10 % from {t_in_band:.1} s, peak {:.3} deg, heading(60 s) {:.4} deg, max |beta| {:.3} deg, max |phi| {:.3} deg",
        chi_peak / D2R,
        chi / D2R,
        beta_max / D2R,
        phi_max / D2R
    );
    assert!(
        (chi - change).abs() < 0.2 * D2R,
        "heading change 2.0 +/- 0.2 deg: {}",
        chi / D2R
    );
    assert!(t_in_band < 40.0, "settles within 40 s: {t_in_band}");
    assert!(chi_peak < 1.25 * change, "overshoot");
    assert!(beta_max < 1.0 * D2R, "|beta| < 1 deg through the maneuver");
}

/// The lateral-guidance gains of fsw/data/fsw_params.toml, in radians.
struct FswParamsGuidance;
impl FswParamsGuidance {
    fn load() -> LateralGuidanceGains {
        let c = zulu_fsw::FswParams::load_constants(&common::data_dir().join("fsw_params.toml"))
            .unwrap();
        let g = c.lateral_guidance;
        LateralGuidanceGains {
            psi_per_heading_error: g.psi_per_heading_error,
            phi_per_heading_error: g.phi_per_heading_error,
            psi_lead_limit_rad: g.psi_lead_limit_deg * D2R,
            phi_limit_rad: g.phi_limit_deg * D2R,
        }
    }
}
