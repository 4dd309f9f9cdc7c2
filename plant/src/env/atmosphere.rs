//! U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562, October 1976), from
//! -5 km to 1,000 km geometric altitude, in the seed's units (ft, slug/ft^3, lbf/ft^2, deg R).
//!
//! # What is computed, and how
//! * **Input** is *geometric* altitude Z above the reference sea level. The standard's lower
//!   layers are defined in *geopotential* altitude H; the conversion is the standard's eq. 18,
//!   `H = r0 Z / (r0 + Z)` with `r0 = 6356.766 km` (the standard's effective Earth radius).
//! * **Z < 86 km** (H < 84.8520 km'): the seven layers of the standard's Table 4 (base
//!   geopotential altitude, base molecular temperature, lapse rate). Molecular temperature
//!   `T_M = T_b + L_b (H - H_b)`; pressure from the hydrostatic equation integrated per layer
//!   (eqs. 33a/33b); density `rho = P M0 / (R* T_M)` (eq. 42). Kinetic temperature is
//!   `T = T_M (M / M0)`, with `M/M0 = 1` below 80 km and the standard's Table 8 ratios
//!   (interpolated linearly, step 0.5 km) from 80 to 86 km. Speed of sound is eq. 50,
//!   `a = sqrt(gamma R* T_M / M0)`.
//! * **86 km <= Z <= 1000 km**: the kinetic temperature is the standard's own closed-form
//!   profile (eqs. 25-31): isothermal 86-91 km, elliptical 91-110 km, linear 12 K/km 110-120 km,
//!   exponential towards T_inf = 1000 K above 120 km. The standard computes density and pressure
//!   there from species number densities (diffusion equations) that this module does not
//!   integrate: instead it interpolates the standard's published total density and pressure
//!   (Table I, geometric altitude, metric units, pp. 50-73) with a monotone piecewise-cubic
//!   Hermite curve in ln(rho) and ln(P). It reproduces the tabulated values exactly at the
//!   nodes; between nodes the error is well under 1% (the curves are smooth in ln).
//!   The standard does not define a speed of sound above 86 km (the mean free path makes it
//!   meaningless); `speed_of_sound_ft_s` there is `sqrt(gamma R* T / M0)` with the kinetic
//!   temperature, an extrapolation kept only so that Mach stays finite and continuous.
//! * **Z > 1000 km**: density and pressure decay with the scale height of the last table
//!   segment; temperature stays 1000 K. **Z < -5 km**: the first layer's equations continued
//!   (the standard's table starts at -5 km).
//!
//! Everything is allocation-free and branch-light: this runs in every RK4 substep.

use std::sync::LazyLock;

/// Atmospheric state at one altitude, seed units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Mass density (slug/ft^3).
    pub density_slug_ft3: f64,
    /// Static pressure (lbf/ft^2).
    pub pressure_psf: f64,
    /// Kinetic temperature (deg Rankine).
    pub temperature_rankine: f64,
    /// Speed of sound (ft/s); see the module notes above 86 km.
    pub speed_of_sound_ft_s: f64,
}

// --- unit conversions (exact definitions, or NIST SP 811 values) ---
/// Feet to metres (exact).
const M_PER_FT: f64 = 0.3048;
/// kg/m^3 per slug/ft^3: 14.593902937 kg / 0.3048^3 m^3.
const KG_M3_PER_SLUG_FT3: f64 = 14.593_902_937_206_364 / (0.3048 * 0.3048 * 0.3048);
/// Pa per lbf/ft^2: 4.4482216152605 N / 0.3048^2 m^2.
const PA_PER_PSF: f64 = 4.448_221_615_260_5 / (0.3048 * 0.3048);
/// Rankine per kelvin (exact).
const R_PER_K: f64 = 1.8;

// --- the standard's constants (Table 2) ---
/// Effective Earth radius for the geopotential conversion (m).
const R0_M: f64 = 6_356_766.0;
/// Standard gravity (m/s^2).
const G0_M_S2: f64 = 9.806_65;
/// Sea-level mean molecular weight (kg/kmol).
const M0_KG_KMOL: f64 = 28.9644;
/// Universal gas constant as used by the standard (J/(kmol K)).
const RSTAR_J_KMOL_K: f64 = 8_314.32;
/// Ratio of specific heats.
const GAMMA_AIR: f64 = 1.40;
/// g0 M0 / R*, the hydrostatic constant (K/m).
const GMR_K_PER_M: f64 = G0_M_S2 * M0_KG_KMOL / RSTAR_J_KMOL_K;

/// Table 4: base geopotential altitude (m'), base molecular temperature (K), lapse rate
/// (K/m'), base pressure (Pa). The base pressures are the standard's published values; the
/// test `layer_base_pressures_follow_from_hydrostatics` re-derives them from P0 = 101325 Pa.
const LAYERS: [(f64, f64, f64, f64); 7] = [
    (0.0, 288.15, -0.0065, 101_325.0),
    (11_000.0, 216.65, 0.0, 22_632.06),
    (20_000.0, 216.65, 0.0010, 5_474.889),
    (32_000.0, 228.65, 0.0028, 868.0187),
    (47_000.0, 270.65, 0.0, 110.9063),
    (51_000.0, 270.65, -0.0028, 66.93887),
    (71_000.0, 214.65, -0.0020, 3.956420),
];

/// Table 8: M/M0 from 80 km to 86 km geometric, every 0.5 km.
const MOLWT_RATIO_80_86: [f64; 13] = [
    1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786,
    0.999741, 0.999694, 0.999641, 0.999579,
];

/// Geometric altitude (m) where the lower model ends and the upper one starts.
const Z_86KM_M: f64 = 86_000.0;

/// Table I (geometric altitude, metric), total mass density above 86 km: (Z km, kg/m^3).
const UPPER_DENSITY: [(f64, f64); 25] = [
    (86.0, 6.958e-6),
    (90.0, 3.416e-6),
    (91.0, 2.860e-6),
    (100.0, 5.604e-7),
    (110.0, 9.708e-8),
    (115.0, 4.289e-8),
    (120.0, 2.222e-8),
    (130.0, 8.152e-9),
    (140.0, 3.831e-9),
    (150.0, 2.076e-9),
    (160.0, 1.233e-9),
    (175.0, 6.339e-10),
    (180.0, 5.194e-10),
    (200.0, 2.541e-10),
    (250.0, 6.073e-11),
    (300.0, 1.916e-11),
    (350.0, 7.014e-12),
    (400.0, 2.803e-12),
    (450.0, 1.184e-12),
    (500.0, 5.215e-13),
    (600.0, 1.137e-13),
    (700.0, 3.070e-14),
    (800.0, 1.136e-14),
    (900.0, 5.759e-15),
    (1000.0, 3.561e-15),
];

/// Table I, pressure above 86 km: (Z km, Pa).
const UPPER_PRESSURE: [(f64, f64); 20] = [
    (86.0, 3.7338e-1),
    (91.0, 1.5381e-1),
    (100.0, 3.2011e-2),
    (110.0, 7.1042e-3),
    (115.0, 4.0096e-3),
    (120.0, 2.5382e-3),
    (130.0, 1.2505e-3),
    (150.0, 4.5422e-4),
    (160.0, 3.0359e-4),
    (175.0, 1.7936e-4),
    (200.0, 8.4736e-5),
    (250.0, 2.4767e-5),
    (300.0, 8.7704e-6),
    (400.0, 1.4518e-6),
    (500.0, 3.0236e-7),
    (600.0, 8.2130e-8),
    (700.0, 3.1908e-8),
    (800.0, 1.7036e-8),
    (900.0, 1.0873e-8),
    (1000.0, 7.5138e-9),
];

/// US 1976 atmosphere at geometric altitude `alt_ft` (ft above sea level).
///
/// A non-finite altitude gives non-finite outputs (never a panic); the caller validates.
///
/// ```
/// use zulu_plant::env::atmosphere::us1976;
/// let sl = us1976(0.0);
/// assert!((sl.density_slug_ft3 - 0.0023769).abs() < 1e-6);
/// assert!((sl.temperature_rankine - 518.67).abs() < 1e-9);
/// ```
pub fn us1976(alt_ft: f64) -> Atmosphere {
    let z_m = alt_ft * M_PER_FT;
    let (t_k, p_pa, rho_kg_m3, a_m_s) = if z_m < Z_86KM_M || !z_m.is_finite() {
        lower_atmosphere(z_m)
    } else {
        upper_atmosphere(z_m)
    };
    Atmosphere {
        density_slug_ft3: rho_kg_m3 / KG_M3_PER_SLUG_FT3,
        pressure_psf: p_pa / PA_PER_PSF,
        temperature_rankine: t_k * R_PER_K,
        speed_of_sound_ft_s: a_m_s / M_PER_FT,
    }
}

/// The atmosphere near a reference altitude, for the RK4 stages of one substep: one full
/// [`us1976`] evaluation at the reference, then, below 86 km and inside the same Table-4 layer,
/// the layer's exact closed form expanded in `x = L dH / T_M` (and `GMR dH / T_M` for
/// isothermal layers) to third order: with `|dH|` of a few tens of feet the truncation is
/// below 1e-12 relative, and no transcendental function is called. Outside the layer, or
/// above 86 km, [`AtmosphereNear::at`] falls back to the full evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereNear {
    /// The atmosphere at the reference altitude.
    pub reference: Atmosphere,
    /// True when the expansion applies (reference below 86 km).
    layered: bool,
    h_ref_m: f64,
    h_lo_m: f64,
    h_hi_m: f64,
    lapse_k_per_m: f64,
    tm_ref_k: f64,
}

impl AtmosphereNear {
    /// Evaluates the reference atmosphere at `alt_ft` (geometric).
    pub fn new(alt_ft: f64) -> Self {
        let reference = us1976(alt_ft);
        let z_m = alt_ft * M_PER_FT;
        let layered = z_m.is_finite() && z_m < Z_86KM_M;
        let h_ref_m = geopotential_m(z_m);
        let k = layer_index(h_ref_m);
        let (hb, tb, lb, _) = LAYERS[k];
        let h_hi_m = if k + 1 < LAYERS.len() {
            LAYERS[k + 1].0
        } else {
            geopotential_m(Z_86KM_M)
        };
        let h_lo_m = if k == 0 { f64::NEG_INFINITY } else { hb };
        Self {
            reference,
            layered,
            h_ref_m,
            h_lo_m,
            h_hi_m,
            lapse_k_per_m: lb,
            tm_ref_k: tb + lb * (h_ref_m - hb),
        }
    }

    /// The atmosphere at `alt_ft`, from the expansion when it applies.
    pub fn at(&self, alt_ft: f64) -> Atmosphere {
        let z_m = alt_ft * M_PER_FT;
        let h_m = geopotential_m(z_m);
        // The kinetic/molecular temperature ratio varies above 80 km: full evaluation there.
        if !(self.layered && h_m >= self.h_lo_m && h_m < self.h_hi_m) || z_m >= 80_000.0 {
            return us1976(alt_ft);
        }
        let dh = h_m - self.h_ref_m;
        let r = &self.reference;
        // ln(rho/rho_ref) = -(GMR/L + 1) ln(1 + x), x = L dh / T_M (L != 0);
        //                 = -GMR dh / T_M                              (L == 0).
        let (x, y) = if self.lapse_k_per_m == 0.0 {
            (0.0, -GMR_K_PER_M * dh / self.tm_ref_k)
        } else {
            let x = self.lapse_k_per_m * dh / self.tm_ref_k;
            let ln1px = x - 0.5 * x * x + x * x * x / 3.0;
            (x, -(GMR_K_PER_M / self.lapse_k_per_m + 1.0) * ln1px)
        };
        let exp_y = 1.0 + y * (1.0 + y * (0.5 + y / 6.0));
        let rho = r.density_slug_ft3 * exp_y;
        Atmosphere {
            density_slug_ft3: rho,
            pressure_psf: r.pressure_psf * exp_y * (1.0 + x),
            temperature_rankine: r.temperature_rankine * (1.0 + x),
            speed_of_sound_ft_s: r.speed_of_sound_ft_s * (1.0 + x * (0.5 - x * (0.125 - x / 16.0))),
        }
    }
}

/// Index of the Table-4 layer holding geopotential altitude `h_m` (layer 0 continued down).
fn layer_index(h_m: f64) -> usize {
    let mut k = 0;
    for (i, layer) in LAYERS.iter().enumerate() {
        if h_m >= layer.0 {
            k = i;
        }
    }
    k
}

/// Geopotential altitude (m') of geometric altitude `z_m` (m), the standard's eq. 18.
pub fn geopotential_m(z_m: f64) -> f64 {
    R0_M * z_m / (R0_M + z_m)
}

/// Below 86 km: (kinetic T K, P Pa, rho kg/m^3, a m/s).
fn lower_atmosphere(z_m: f64) -> (f64, f64, f64, f64) {
    let h_m = geopotential_m(z_m);
    let (hb, tb, lb, pb) = LAYERS[layer_index(h_m)];
    let tm_k = tb + lb * (h_m - hb);
    let p_pa = if lb == 0.0 {
        pb * (-GMR_K_PER_M * (h_m - hb) / tb).exp()
    } else {
        pb * (tb / tm_k).powf(GMR_K_PER_M / lb)
    };
    let rho = p_pa * M0_KG_KMOL / (RSTAR_J_KMOL_K * tm_k);
    let a = (GAMMA_AIR * RSTAR_J_KMOL_K * tm_k / M0_KG_KMOL).sqrt();
    let t_k = tm_k * molecular_weight_ratio(z_m);
    (t_k, p_pa, rho, a)
}

/// M/M0 (Table 8): 1 below 80 km, interpolated linearly on the 0.5 km grid to 86 km.
fn molecular_weight_ratio(z_m: f64) -> f64 {
    let s = (z_m - 80_000.0) / 500.0;
    if s <= 0.0 {
        return 1.0;
    }
    let last = MOLWT_RATIO_80_86.len() - 1;
    if s >= last as f64 {
        return MOLWT_RATIO_80_86[last];
    }
    let i = s as usize; // 0 <= s < last here
    let f = s - i as f64;
    MOLWT_RATIO_80_86[i] + f * (MOLWT_RATIO_80_86[i + 1] - MOLWT_RATIO_80_86[i])
}

/// Kinetic temperature above 86 km (K), the standard's eqs. 25-31; `z_km` geometric.
pub fn upper_temperature_k(z_km: f64) -> f64 {
    /// Isothermal 86-91 km (T_7 = T_8).
    const T7_K: f64 = 186.8673;
    /// Elliptical segment 91-110 km: T_c, A, a (km).
    const TC_K: f64 = 263.1905;
    const A_K: f64 = -76.3232;
    const A_KM: f64 = -19.9429;
    /// Linear segment 110-120 km: T_9, L_K,9 (K/km).
    const T9_K: f64 = 240.0;
    const LK9_K_KM: f64 = 12.0;
    /// Exponential segment above 120 km: T_10, T_inf, lambda (1/km), r0 (km).
    const T10_K: f64 = 360.0;
    const TINF_K: f64 = 1000.0;
    const LAMBDA_PER_KM: f64 = 0.01875;
    const R0_KM: f64 = R0_M / 1000.0;
    if z_km < 91.0 {
        T7_K
    } else if z_km < 110.0 {
        let x = (z_km - 91.0) / A_KM;
        TC_K + A_K * (1.0 - x * x).max(0.0).sqrt()
    } else if z_km < 120.0 {
        T9_K + LK9_K_KM * (z_km - 110.0)
    } else {
        let xi = (z_km - 120.0) * (R0_KM + 120.0) / (R0_KM + z_km);
        TINF_K - (TINF_K - T10_K) * (-LAMBDA_PER_KM * xi).exp()
    }
}

/// 86 km and above: (kinetic T K, P Pa, rho kg/m^3, a m/s).
fn upper_atmosphere(z_m: f64) -> (f64, f64, f64, f64) {
    let z_km = z_m / 1000.0;
    let t_k = upper_temperature_k(z_km.min(1000.0));
    let rho = UPPER_DENSITY_CURVE.at(z_km);
    let p = UPPER_PRESSURE_CURVE.at(z_km);
    let a = (GAMMA_AIR * RSTAR_J_KMOL_K * t_k / M0_KG_KMOL).sqrt();
    (t_k, p, rho, a)
}

/// The Table I curves above 86 km, in ln, with their node slopes: built once, on first use
/// (the natural logs and slopes of constant tables; computing them on every call was 12 `ln`
/// per curve per RK4 stage, a tenth of a whole flight's instructions).
static UPPER_DENSITY_CURVE: LazyLock<LogPchip<25>> =
    LazyLock::new(|| LogPchip::new(&UPPER_DENSITY));
static UPPER_PRESSURE_CURVE: LazyLock<LogPchip<20>> =
    LazyLock::new(|| LogPchip::new(&UPPER_PRESSURE));

/// Monotone piecewise-cubic Hermite interpolation (Fritsch-Carlson slopes, Fritsch-Butland
/// harmonic form) of ln(q) over a table's nodes. Beyond the last node the last segment's
/// log-slope is continued (exponential decay with its scale height). [`LogPchip::at`] is
/// allocation-free and calls one `exp`.
struct LogPchip<const N: usize> {
    x: [f64; N],
    ln_q: [f64; N],
    /// d ln(q) / dx at each node.
    slope: [f64; N],
}

impl<const N: usize> LogPchip<N> {
    fn new(table: &[(f64, f64); N]) -> Self {
        let x = table.map(|(x, _)| x);
        let ln_q = table.map(|(_, q)| q.ln());
        let secant = |i: usize| (ln_q[i + 1] - ln_q[i]) / (x[i + 1] - x[i]);
        // Node slope: harmonic mean of the adjacent secants (zero at a local extremum), or
        // the one-sided secant at the table ends.
        let slope = std::array::from_fn(|j| {
            if j == 0 {
                return secant(0);
            }
            if j == N - 1 {
                return secant(N - 2);
            }
            let (s0, s1) = (secant(j - 1), secant(j));
            if s0 * s1 <= 0.0 {
                return 0.0;
            }
            let (h0, h1) = (x[j] - x[j - 1], x[j + 1] - x[j]);
            let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            (w0 + w1) / (w0 / s0 + w1 / s1)
        });
        Self { x, ln_q, slope }
    }

    /// q at `x` (`x >= ` the first node, by the caller).
    fn at(&self, x: f64) -> f64 {
        let (xs, ln_q, slope) = (&self.x, &self.ln_q, &self.slope);
        if x >= xs[N - 1] {
            return (ln_q[N - 1] + slope[N - 1] * (x - xs[N - 1])).exp();
        }
        // Segment i with xs[i] <= x < xs[i+1].
        let mut i = 0;
        while i + 2 < N && x >= xs[i + 1] {
            i += 1;
        }
        let h = xs[i + 1] - xs[i];
        let t = (x - xs[i]) / h;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let y = h00 * ln_q[i] + h10 * h * slope[i] + h01 * ln_q[i + 1] + h11 * h * slope[i + 1];
        y.exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FT_PER_KM: f64 = 1000.0 / M_PER_FT;

    /// SI values at geometric altitude `z_km`.
    fn si(z_km: f64) -> (f64, f64, f64, f64) {
        let a = us1976(z_km * FT_PER_KM);
        (
            a.temperature_rankine / R_PER_K,
            a.pressure_psf * PA_PER_PSF,
            a.density_slug_ft3 * KG_M3_PER_SLUG_FT3,
            a.speed_of_sound_ft_s * M_PER_FT,
        )
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// The standard's Table I (geometric altitude, metric units): Z km, T K, rho kg/m^3,
    /// speed of sound m/s (0 where the standard gives none). Each is checked within 0.1%.
    #[test]
    fn matches_table_i_within_a_tenth_of_a_percent() {
        let table: [(f64, f64, f64, f64); 14] = [
            (0.0, 288.150, 1.2250e0, 340.294),
            (11.0, 216.774, 3.6480e-1, 295.154),
            (20.0, 216.650, 8.8910e-2, 295.069),
            (32.0, 228.490, 1.3555e-2, 303.023),
            (86.0, 186.87, 6.958e-6, 0.0),
            (90.0, 186.87, 3.416e-6, 0.0),
            (100.0, 195.08, 5.604e-7, 0.0),
            (110.0, 240.00, 9.708e-8, 0.0),
            (120.0, 360.00, 2.222e-8, 0.0),
            (150.0, 634.39, 2.076e-9, 0.0),
            (200.0, 854.56, 2.541e-10, 0.0),
            (300.0, 976.01, 1.916e-11, 0.0),
            (500.0, 999.24, 5.215e-13, 0.0),
            (1000.0, 1000.00, 3.561e-15, 0.0),
        ];
        for (z, t, rho, a) in table {
            let (tc, _, rc, ac) = si(z);
            assert!(rel(tc, t) < 1e-3, "T at {z} km: {tc} vs {t}");
            assert!(rel(rc, rho) < 1e-3, "rho at {z} km: {rc} vs {rho}");
            if a > 0.0 {
                assert!(rel(ac, a) < 1e-3, "a at {z} km: {ac} vs {a}");
            }
        }
    }

    /// At the layer bases of Table 4 (geopotential 47, 51, 71 km' = geometric 47.350,
    /// 51.413, 71.802 km) the standard gives T_M and P exactly; density follows from eq. 42.
    /// Standard's Table I values there: rho 1.4275e-3, 8.6160e-4, 6.4211e-5 kg/m^3.
    #[test]
    fn matches_layer_bases_at_47_51_71_km() {
        for (h_km, t, p, rho) in [
            (47.0, 270.65, 110.9063, 1.4275e-3),
            (51.0, 270.65, 66.93887, 8.6160e-4),
            (71.0, 214.65, 3.956420, 6.4211e-5),
        ] {
            let h_m = h_km * 1000.0;
            let z_km = R0_M * h_m / (R0_M - h_m) / 1000.0;
            let (tc, pc, rc, _) = si(z_km);
            assert!(rel(tc, t) < 1e-4, "T at {h_km} km': {tc}");
            assert!(rel(pc, p) < 1e-4, "P at {h_km} km': {pc}");
            assert!(rel(rc, rho) < 1e-3, "rho at {h_km} km': {rc}");
        }
    }

    #[test]
    fn pressure_table_values_above_86_km() {
        for (z, p) in [
            (86.0, 0.37338),
            (100.0, 3.2011e-2),
            (150.0, 4.5422e-4),
            (1000.0, 7.5138e-9),
        ] {
            let (_, pc, _, _) = si(z);
            assert!(rel(pc, p) < 1e-3, "P at {z} km: {pc} vs {p}");
        }
    }

    #[test]
    fn layer_base_pressures_follow_from_hydrostatics() {
        let mut p = LAYERS[0].3;
        for w in LAYERS.windows(2) {
            let (hb, tb, lb, _) = w[0];
            let dh = w[1].0 - hb;
            p = if lb == 0.0 {
                p * (-GMR_K_PER_M * dh / tb).exp()
            } else {
                p * (tb / (tb + lb * dh)).powf(GMR_K_PER_M / lb)
            };
            assert!(
                rel(p, w[1].3) < 1e-5,
                "base pressure at {} m': {p} vs {}",
                w[1].0,
                w[1].3
            );
        }
    }

    /// The two models meet at 86 km: the equations below and the table above agree there.
    #[test]
    fn continuous_at_86_km() {
        let below = lower_atmosphere(85_999.999);
        let above = upper_atmosphere(86_000.0);
        assert!(rel(below.0, above.0) < 1e-4, "T {} vs {}", below.0, above.0);
        assert!(rel(below.1, above.1) < 1e-3, "P {} vs {}", below.1, above.1);
        assert!(
            rel(below.2, above.2) < 1e-3,
            "rho {} vs {}",
            below.2,
            above.2
        );
    }

    /// Density decreases strictly with altitude all the way up, and everything is finite
    /// and positive from -5 km to 2000 km.
    #[test]
    fn monotone_and_finite_everywhere() {
        let mut last = f64::INFINITY;
        let mut z = -5.0;
        while z <= 2000.0 {
            let (t, p, rho, a) = si(z);
            for v in [t, p, rho, a] {
                assert!(v.is_finite() && v > 0.0, "non-positive at {z} km");
            }
            assert!(rho < last, "density not decreasing at {z} km");
            last = rho;
            z += 0.25;
        }
    }

    /// The near-reference expansion matches the full evaluation to 1e-10 relative within
    /// +/-100 ft, across every layer, at layer boundaries and above 80 km (fallback).
    #[test]
    fn expansion_matches_the_full_model() {
        let mut worst: f64 = 0.0;
        let mut z_ft = -10_000.0;
        while z_ft < 1.2e6 {
            let near = AtmosphereNear::new(z_ft);
            assert_eq!(near.reference, us1976(z_ft));
            for dz in [-100.0, -37.0, -1.0, 0.0, 0.5, 25.0, 100.0] {
                let a = near.at(z_ft + dz);
                let b = us1976(z_ft + dz);
                for (x, y) in [
                    (a.density_slug_ft3, b.density_slug_ft3),
                    (a.pressure_psf, b.pressure_psf),
                    (a.temperature_rankine, b.temperature_rankine),
                    (a.speed_of_sound_ft_s, b.speed_of_sound_ft_s),
                ] {
                    worst = worst.max(rel(x, y));
                }
            }
            z_ft += 997.0;
        }
        assert!(worst < 1e-10, "worst relative difference {worst:e}");
    }

    #[test]
    fn non_finite_altitude_does_not_panic() {
        for z in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let _ = us1976(z);
            let _ = AtmosphereNear::new(z).at(z);
            let _ = AtmosphereNear::new(1000.0).at(z);
        }
    }

    /// Seed units: sea-level values in ft, slug, lbf, deg R.
    #[test]
    fn sea_level_in_seed_units() {
        let a = us1976(0.0);
        assert!(rel(a.density_slug_ft3, 2.3769e-3) < 1e-4);
        assert!(rel(a.pressure_psf, 2116.22) < 1e-5);
        assert!(rel(a.speed_of_sound_ft_s, 1116.45) < 1e-4);
    }
}
