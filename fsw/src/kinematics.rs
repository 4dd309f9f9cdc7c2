//! Small attitude helpers shared by the estimators, guidance and the insertion test.

use std::f64::consts::PI;

/// Wraps an angle to (-pi, pi].
pub fn wrap_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI {
        PI
    } else {
        w
    }
}

/// `v_ned` expressed in body axes, body w.r.t. NED by 3-2-1 Euler angles `[phi, theta, psi]`.
pub fn ned_to_body(euler_rad: &[f64; 3], v_ned: &[f64; 3]) -> [f64; 3] {
    let (sf, cf) = euler_rad[0].sin_cos();
    let (st, ct) = euler_rad[1].sin_cos();
    let (sp, cp) = euler_rad[2].sin_cos();
    let c = [
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ];
    [
        c[0][0] * v_ned[0] + c[0][1] * v_ned[1] + c[0][2] * v_ned[2],
        c[1][0] * v_ned[0] + c[1][1] * v_ned[1] + c[1][2] * v_ned[2],
        c[2][0] * v_ned[0] + c[2][1] * v_ned[1] + c[2][2] * v_ned[2],
    ]
}

/// Angle of attack and sideslip of a body-axis velocity (no wind): `atan2(w, u)`,
/// `asin(v/|V|)`; zero below 1 ft/s.
pub fn alpha_beta_of(v_body: &[f64; 3]) -> (f64, f64) {
    let speed = (v_body[0] * v_body[0] + v_body[1] * v_body[1] + v_body[2] * v_body[2]).sqrt();
    if !(speed > 1.0) {
        return (0.0, 0.0);
    }
    (
        v_body[2].atan2(v_body[0]),
        (v_body[1] / speed).clamp(-1.0, 1.0).asin(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps() {
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
    }

    #[test]
    fn alpha_from_nav_matches_theta_minus_gamma() {
        // Planar flight: theta 62.78 deg, gamma 57.90 deg (seed T30, l.763-764) -> alpha 4.88.
        let (theta, gamma, v) = (62.78f64.to_radians(), 57.90f64.to_radians(), 1270.0);
        let v_ned = [v * gamma.cos(), 0.0, -v * gamma.sin()];
        let vb = ned_to_body(&[0.0, theta, 0.0], &v_ned);
        let (a, b) = alpha_beta_of(&vb);
        assert!((a.to_degrees() - 4.88).abs() < 1e-9 && b.abs() < 1e-12);
        // Velocity 1 deg right of the nose (heading 1 deg, psi 0): beta = +1 deg.
        let v_ned = [
            v * 1f64.to_radians().cos(),
            v * 1f64.to_radians().sin(),
            0.0,
        ];
        let (_, b) = alpha_beta_of(&ned_to_body(&[0.0, 0.0, 0.0], &v_ned));
        assert!((b.to_degrees() - 1.0).abs() < 1e-9);
    }
}

/// The geocentric radius (ft) of the point at geodetic latitude `lat_rad` and height
/// `alt_ft` above the ellipsoid of equatorial radius `a_ft` and flattening `f`, and its
/// distance from the spin axis (ft): `r = |(x, z)|` with `x = (N + h) cos(lat)`,
/// `z = (N (1 - e^2) + h) sin(lat)`, `N = a / sqrt(1 - e^2 sin^2(lat))`, `e^2 = f (2 - f)`.
pub fn geocentric_radius_ft(a_ft: f64, f: f64, lat_rad: f64, alt_ft: f64) -> (f64, f64) {
    let e2 = f * (2.0 - f);
    let (s, c) = lat_rad.sin_cos();
    let n = a_ft / (1.0 - e2 * s * s).sqrt();
    let x = (n + alt_ft) * c;
    let z = (n * (1.0 - e2) + alt_ft) * s;
    ((x * x + z * z).sqrt(), x)
}

#[cfg(test)]
mod geocentric_tests {
    use super::geocentric_radius_ft;

    const A_FT: f64 = 2.092_564_63e7;
    const F: f64 = 3.352_810_664_7e-3;

    #[test]
    fn the_radius_is_a_plus_h_at_the_equator_and_b_plus_h_at_the_pole() {
        let (r, x) = geocentric_radius_ft(A_FT, F, 0.0, 842_000.0);
        assert!((r - (A_FT + 842_000.0)).abs() < 1e-6 && (x - r).abs() < 1e-6);
        let (r, x) = geocentric_radius_ft(A_FT, F, std::f64::consts::FRAC_PI_2, 1000.0);
        assert!((r - (A_FT * (1.0 - F) + 1000.0)).abs() < 1e-6, "{r}");
        assert!(x.abs() < 1e-6);
        // The Flixan sphere (2.0896e7 ft) plus altitude is ~29.6 kft short at the equator.
        let (r, _) = geocentric_radius_ft(A_FT, F, 0.15, 842_000.0);
        assert!(r - (2.0896e7 + 842_000.0) > 28_000.0, "{r}");
        // A sphere (f = 0) is a + h everywhere.
        let (r, _) = geocentric_radius_ft(A_FT, 0.0, 0.7, 5.0);
        assert!((r - (A_FT + 5.0)).abs() < 1e-6);
    }
}
