//! Orbit elements of an inertial state: what "insertion" achieved.

/// Earth's gravitational parameter (m^3/s^2), WGS84, the value the plant's gravity uses.
pub const MU_M3_S2: f64 = 3.986_004_418e14;
/// Equatorial radius (km), WGS84: perigee and apogee are heights above it.
pub const EARTH_RADIUS_KM: f64 = 6378.137;
const M_PER_FT: f64 = 0.3048;

/// Two-body elements of one state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OrbitElements {
    /// Perigee height above the equatorial radius (km).
    pub perigee_km: f64,
    /// Apogee height (km); `None` for an escape trajectory.
    pub apogee_km: Option<f64>,
    pub inclination_deg: f64,
    pub eccentricity: f64,
}

/// Elements of the ECI state `pos_ft`, `vel_ft_s`.
///
/// ```
/// // A circular equatorial orbit at 200 km.
/// let r_m = (6378.137 + 200.0) * 1e3;
/// let v = (zulu_harness::flight::orbit::MU_M3_S2 / r_m).sqrt();
/// let e = zulu_harness::flight::orbit::elements([r_m / 0.3048, 0.0, 0.0], [0.0, v / 0.3048, 0.0]);
/// assert!((e.perigee_km - 200.0).abs() < 1e-6 && (e.apogee_km.unwrap() - 200.0).abs() < 1e-6);
/// assert!(e.inclination_deg.abs() < 1e-9);
/// ```
pub fn elements(pos_ft: [f64; 3], vel_ft_s: [f64; 3]) -> OrbitElements {
    let r = pos_ft.map(|x| x * M_PER_FT);
    let v = vel_ft_s.map(|x| x * M_PER_FT);
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let (rn, vn) = (norm(r), norm(v));
    let h = cross(r, v);
    let hn = norm(h);
    let vxh = cross(v, h);
    let e_vec = [0, 1, 2].map(|i| vxh[i] / MU_M3_S2 - r[i] / rn);
    let e = norm(e_vec);
    let energy = vn * vn / 2.0 - MU_M3_S2 / rn;
    let p = hn * hn / MU_M3_S2;
    let rp = p / (1.0 + e);
    let apogee_km = (e < 1.0 && energy < 0.0).then(|| p / (1.0 - e) / 1e3 - EARTH_RADIUS_KM);
    OrbitElements {
        perigee_km: rp / 1e3 - EARTH_RADIUS_KM,
        apogee_km,
        inclination_deg: (h[2] / hn).clamp(-1.0, 1.0).acos().to_degrees(),
        eccentricity: e,
    }
}
