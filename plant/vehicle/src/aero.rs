//! Aerodynamic coefficient tables (CA, CY, CZ, Cl, Cm, Cn vs Mach, alpha, beta) and damping
//! derivatives.
//!
//! # Conventions (Flixan / seed)
//! Body axes x forward, y right, z down. With `qbar` the dynamic pressure, `S` = `sref_ft2`,
//! `c` = `chord_ft`, `b` = `span_ft` the aero force and moment **about the MRC** are
//! `F = qbar S [-CA, CY, CZ]` and `M_mrc = qbar S [b Cl, c Cm, b Cn]`. So `CA > 0` is drag
//! along -x, `CZ < 0` at positive alpha is lift (up, -z), `Cm > 0` is nose up (this vehicle is
//! statically unstable: `dCm/dalpha > 0` about the MRC), `Cn_beta < 0` is directionally
//! unstable. `alpha = atan2(w, u)`, `beta = asin(v / V)` of the air-relative velocity.
//!
//! # File format (`aero_stage*.csv`)
//! `#` comment lines (provenance), then the header
//! `mach,alpha_deg,beta_deg,ca,cy,cz,cl,cm,cn` and one row per grid node, Mach-major, then
//! alpha, then beta, each strictly increasing: the full `n_mach x n_alpha x n_beta` grid.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::VehicleDataError;
use crate::interp::{bracket, is_strictly_increasing};

/// The six aero coefficients at one flight condition (non-dimensional, about the MRC).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AeroCoefficients {
    /// Axial force coefficient, positive along -x (drag).
    pub ca: f64,
    /// Side force coefficient, along +y.
    pub cy: f64,
    /// Normal force coefficient, along +z (negative = lift at positive alpha).
    pub cz: f64,
    /// Rolling moment coefficient about +x (reference length `span_ft`).
    pub cl: f64,
    /// Pitching moment coefficient about +y (reference length `chord_ft`), positive nose up.
    pub cm: f64,
    /// Yawing moment coefficient about +z (reference length `span_ft`), positive nose right.
    pub cn: f64,
}

impl AeroCoefficients {
    fn from_array(a: [f64; 6]) -> Self {
        Self {
            ca: a[0],
            cy: a[1],
            cz: a[2],
            cl: a[3],
            cm: a[4],
            cn: a[5],
        }
    }
    fn to_array(self) -> [f64; 6] {
        [self.ca, self.cy, self.cz, self.cl, self.cm, self.cn]
    }
}

/// Rate damping derivatives of one stage, per rad, non-dimensionalised the usual way:
/// the pitch rate as `q c / (2 V)`, roll and yaw rates as `p b / (2 V)`, `r b / (2 V)`,
/// with `V` the airspeed and `q, p, r` the body rates relative to the air mass. So the
/// damping moments are `qbar S c Cm_q (q c / 2V)`, `qbar S b Cl_p (p b / 2V)`,
/// `qbar S b Cn_r (r b / 2V)` (all three derivatives are negative = damping).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingDerivatives {
    /// Roll damping `dCl / d(p b / 2V)` (per rad).
    pub cl_p_per_rad: f64,
    /// Pitch damping `dCm / d(q c / 2V)` (per rad).
    pub cm_q_per_rad: f64,
    /// Yaw damping `dCn / d(r b / 2V)` (per rad).
    pub cn_r_per_rad: f64,
}

/// A 3-D table of the six coefficients on a Mach x alpha x beta grid, interpolated
/// multilinearly and clamped at the grid edges.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroTable {
    machs: Vec<f64>,
    alphas_deg: Vec<f64>,
    betas_deg: Vec<f64>,
    /// `[ca, cy, cz, cl, cm, cn]` at node `(im * n_alpha + ia) * n_beta + ib`.
    nodes: Vec<[f64; 6]>,
}

impl AeroTable {
    /// Builds a table from its grid and node values (`nodes` in Mach-major, alpha, beta order).
    /// `origin` names the data for error messages.
    pub fn new(
        machs: Vec<f64>,
        alphas_deg: Vec<f64>,
        betas_deg: Vec<f64>,
        nodes: Vec<AeroCoefficients>,
        origin: &Path,
    ) -> Result<Self, VehicleDataError> {
        for (name, g) in [
            ("mach", &machs),
            ("alpha_deg", &alphas_deg),
            ("beta_deg", &betas_deg),
        ] {
            if !is_strictly_increasing(g) {
                return Err(VehicleDataError::invalid(
                    origin,
                    name,
                    "grid must have >= 2 finite, strictly increasing values",
                ));
            }
        }
        let n = machs.len() * alphas_deg.len() * betas_deg.len();
        if nodes.len() != n {
            return Err(VehicleDataError::invalid(
                origin,
                "rows",
                format!("expected {n} grid nodes, found {}", nodes.len()),
            ));
        }
        if let Some(k) = nodes
            .iter()
            .position(|c| !c.to_array().iter().all(|v| v.is_finite()))
        {
            return Err(VehicleDataError::invalid(
                origin,
                format!("node {k}"),
                "non-finite coefficient",
            ));
        }
        Ok(Self {
            machs,
            alphas_deg,
            betas_deg,
            nodes: nodes.into_iter().map(AeroCoefficients::to_array).collect(),
        })
    }

    /// The Mach grid.
    pub fn machs(&self) -> &[f64] {
        &self.machs
    }
    /// The alpha grid (deg).
    pub fn alphas_deg(&self) -> &[f64] {
        &self.alphas_deg
    }
    /// The beta grid (deg).
    pub fn betas_deg(&self) -> &[f64] {
        &self.betas_deg
    }
    /// The coefficients at grid node `(im, ia, ib)`.
    pub fn node(&self, im: usize, ia: usize, ib: usize) -> AeroCoefficients {
        AeroCoefficients::from_array(self.nodes[self.index(im, ia, ib)])
    }

    #[inline]
    fn index(&self, im: usize, ia: usize, ib: usize) -> usize {
        (im * self.alphas_deg.len() + ia) * self.betas_deg.len() + ib
    }

    /// The coefficients at `(mach, alpha_rad, beta_rad)`: trilinear interpolation, clamped at
    /// the grid edges (no extrapolation). Allocation-free; NaN in gives NaN out.
    pub fn coefficients(&self, mach: f64, alpha_rad: f64, beta_rad: f64) -> AeroCoefficients {
        let (im, wm) = bracket(&self.machs, mach);
        let (ia, wa) = bracket(&self.alphas_deg, alpha_rad.to_degrees());
        let (ib, wb) = bracket(&self.betas_deg, beta_rad.to_degrees());
        let mut out = [0.0; 6];
        for (dm, fm) in [(0, 1.0 - wm), (1, wm)] {
            for (da, fa) in [(0, 1.0 - wa), (1, wa)] {
                for (db, fb) in [(0, 1.0 - wb), (1, wb)] {
                    let f = fm * fa * fb;
                    // skip zero-weight corners so that clamped edges never read past the grid
                    if f == 0.0 {
                        continue;
                    }
                    let node = &self.nodes[self.index(im + dm, ia + da, ib + db)];
                    for k in 0..6 {
                        out[k] += f * node[k];
                    }
                }
            }
        }
        // a NaN weight skips nothing above (NaN != 0) and so propagates
        AeroCoefficients::from_array(out)
    }

    /// Reads a table from the CSV format described in the module docs.
    pub fn load_csv(path: &Path) -> Result<Self, VehicleDataError> {
        Self::parse_csv(path, &crate::csv_io::read_text(path)?)
    }

    /// [`AeroTable::load_csv`] on the file's text; `path` only names it in errors.
    pub fn parse_csv(path: &Path, text: &str) -> Result<Self, VehicleDataError> {
        let rows = crate::csv_io::parse_rows(
            text,
            path,
            &[
                "mach",
                "alpha_deg",
                "beta_deg",
                "ca",
                "cy",
                "cz",
                "cl",
                "cm",
                "cn",
            ],
        )?;
        let mut machs: Vec<f64> = Vec::new();
        let mut alphas: Vec<f64> = Vec::new();
        let mut betas: Vec<f64> = Vec::new();
        for r in &rows {
            for (grid, v) in [
                (&mut machs, r.values[0]),
                (&mut alphas, r.values[1]),
                (&mut betas, r.values[2]),
            ] {
                if !grid.contains(&v) {
                    grid.push(v);
                }
            }
        }
        for g in [&mut machs, &mut alphas, &mut betas] {
            g.sort_by(f64::total_cmp);
        }
        let (na, nb) = (alphas.len(), betas.len());
        let mut nodes = Vec::with_capacity(rows.len());
        for (k, r) in rows.iter().enumerate() {
            let (im, ia, ib) = (k / (na * nb), (k / nb) % na, k % nb);
            let expect = [machs.get(im).copied(), Some(alphas[ia]), Some(betas[ib])];
            if expect != [Some(r.values[0]), Some(r.values[1]), Some(r.values[2])] {
                return Err(VehicleDataError::invalid(
                    path,
                    format!("line {}", r.line),
                    "rows must cover the full grid in Mach-major, alpha, beta order",
                ));
            }
            let v = &r.values;
            nodes.push(AeroCoefficients {
                ca: v[3],
                cy: v[4],
                cz: v[5],
                cl: v[6],
                cm: v[7],
                cn: v[8],
            });
        }
        Self::new(machs, alphas, betas, nodes, path)
    }

    /// Writes the table in the CSV format of the module docs, after the `#` comment lines of
    /// `header` (each line of `header` gets a `# ` prefix).
    pub fn to_csv(&self, header: &str) -> String {
        let mut s = String::new();
        for l in header.lines() {
            let _ = writeln!(s, "# {l}");
        }
        s.push_str("mach,alpha_deg,beta_deg,ca,cy,cz,cl,cm,cn\n");
        for (im, m) in self.machs.iter().enumerate() {
            for (ia, a) in self.alphas_deg.iter().enumerate() {
                for (ib, b) in self.betas_deg.iter().enumerate() {
                    // round, then add +0.0 so that a rounded -0 prints as 0
                    let c =
                        self.nodes[self.index(im, ia, ib)].map(|v| (v * 1e6).round() / 1e6 + 0.0);
                    let _ = writeln!(
                        s,
                        "{m},{a},{b},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                        c[0], c[1], c[2], c[3], c[4], c[5]
                    );
                }
            }
        }
        s
    }
}
