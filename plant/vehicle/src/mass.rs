//! Mass properties as a function of vehicle mass (the seed's `Zulu.Mass`): one table for all
//! three stages, since their mass ranges do not overlap (stage 1: 12800..6129.4 slug,
//! stage 2: 5302.8..1988.5, stage 3: 1593.1..459; seed lines 336-345).
//!
//! # File format (`mass_properties.csv`)
//! `#` comment lines, then the header
//! `mass_slug,ixx_slug_ft2,iyy_slug_ft2,izz_slug_ft2,ixy_slug_ft2,ixz_slug_ft2,iyz_slug_ft2,xcg_ft,ycg_ft,zcg_ft,source`
//! and one row per breakpoint, mass strictly increasing. Inertias are about the CG in body
//! axes; products of inertia are the positive integrals `Ixy = ∫ x y dm` (the inertia tensor is
//! `[[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]]`). The CG is in vehicle
//! reference coordinates (ft, x negative aft, same frame as the MRC and gimbals).

use std::path::Path;

use crate::error::VehicleDataError;
use crate::interp::{bracket, is_strictly_increasing};

/// Mass properties at one vehicle mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Vehicle mass (slug).
    pub mass_slug: f64,
    /// `[ixx, iyy, izz, ixy, ixz, iyz]` about the CG (slug ft^2).
    pub inertia_slug_ft2: [f64; 6],
    /// CG location in vehicle reference coordinates (ft).
    pub cg_ft: [f64; 3],
}

/// The mass-property table, interpolated linearly in mass and clamped at its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct MassTable {
    masses_slug: Vec<f64>,
    /// `[ixx, iyy, izz, ixy, ixz, iyz, xcg, ycg, zcg]` per breakpoint.
    rows: Vec<[f64; 9]>,
    sources: Vec<String>,
}

/// Column names of the mass-property CSV (without `source`).
pub const MASS_COLUMNS: [&str; 10] = [
    "mass_slug",
    "ixx_slug_ft2",
    "iyy_slug_ft2",
    "izz_slug_ft2",
    "ixy_slug_ft2",
    "ixz_slug_ft2",
    "iyz_slug_ft2",
    "xcg_ft",
    "ycg_ft",
    "zcg_ft",
];

impl MassTable {
    /// Builds a table from breakpoints `(properties, source)`, which must be in strictly
    /// increasing mass with positive mass and principal inertias.
    pub fn new(
        points: Vec<(MassProperties, String)>,
        origin: &Path,
    ) -> Result<Self, VehicleDataError> {
        let masses: Vec<f64> = points.iter().map(|p| p.0.mass_slug).collect();
        if !is_strictly_increasing(&masses) || masses[0] <= 0.0 {
            return Err(VehicleDataError::invalid(
                origin,
                "mass_slug",
                "need >= 2 rows, mass > 0 and strictly increasing",
            ));
        }
        for (p, _) in &points {
            let i = p.inertia_slug_ft2;
            let all_finite = i.iter().chain(p.cg_ft.iter()).all(|v| v.is_finite());
            if !all_finite || i[0] <= 0.0 || i[1] <= 0.0 || i[2] <= 0.0 {
                return Err(VehicleDataError::invalid(
                    origin,
                    format!("row mass {}", p.mass_slug),
                    "principal inertias must be > 0 and every value finite",
                ));
            }
        }
        let rows = points
            .iter()
            .map(|(p, _)| {
                let i = p.inertia_slug_ft2;
                [
                    i[0], i[1], i[2], i[3], i[4], i[5], p.cg_ft[0], p.cg_ft[1], p.cg_ft[2],
                ]
            })
            .collect();
        Ok(Self {
            masses_slug: masses,
            rows,
            sources: points.into_iter().map(|p| p.1).collect(),
        })
    }

    /// The breakpoint masses (slug), increasing.
    pub fn masses_slug(&self) -> &[f64] {
        &self.masses_slug
    }

    /// The properties at breakpoint `k` (in increasing mass).
    pub fn breakpoint(&self, k: usize) -> MassProperties {
        self.at_mass(self.masses_slug[k])
    }

    /// The provenance text of breakpoint `k`.
    pub fn source(&self, k: usize) -> &str {
        &self.sources[k]
    }

    /// The properties at `mass_slug`: linear between breakpoints, clamped at the ends (the
    /// returned `mass_slug` is the argument itself). Allocation-free.
    pub fn at_mass(&self, mass_slug: f64) -> MassProperties {
        let (i, w) = bracket(&self.masses_slug, mass_slug);
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let v = |k: usize| a[k] + w * (b[k] - a[k]);
        MassProperties {
            mass_slug,
            inertia_slug_ft2: [v(0), v(1), v(2), v(3), v(4), v(5)],
            cg_ft: [v(6), v(7), v(8)],
        }
    }

    /// Reads the CSV format of the module docs.
    pub fn load_csv(path: &Path) -> Result<Self, VehicleDataError> {
        Self::parse_csv(path, &crate::csv_io::read_text(path)?)
    }

    /// [`MassTable::load_csv`] on the file's text; `path` only names it in errors.
    pub fn parse_csv(path: &Path, text: &str) -> Result<Self, VehicleDataError> {
        let rows = crate::csv_io::parse_rows(text, path, &MASS_COLUMNS)?;
        let points = rows
            .into_iter()
            .map(|r| {
                let v = r.values;
                (
                    MassProperties {
                        mass_slug: v[0],
                        inertia_slug_ft2: [v[1], v[2], v[3], v[4], v[5], v[6]],
                        cg_ft: [v[7], v[8], v[9]],
                    },
                    r.source,
                )
            })
            .collect();
        Self::new(points, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mp(m: f64, iyy: f64, x: f64) -> (MassProperties, String) {
        (
            MassProperties {
                mass_slug: m,
                inertia_slug_ft2: [1.0, iyy, 1.0, 0.0, 0.0, 0.0],
                cg_ft: [x, 0.0, 0.0],
            },
            String::new(),
        )
    }

    #[test]
    fn linear_between_breakpoints_and_clamped_outside() {
        let t = MassTable::new(
            vec![mp(100.0, 10.0, -2.0), mp(200.0, 30.0, -4.0)],
            Path::new("t"),
        )
        .unwrap();
        let p = t.at_mass(150.0);
        assert_eq!(p.inertia_slug_ft2[1], 20.0);
        assert_eq!(p.cg_ft[0], -3.0);
        assert_eq!(t.at_mass(500.0).inertia_slug_ft2[1], 30.0);
        assert_eq!(t.at_mass(1.0).cg_ft[0], -2.0);
    }

    #[test]
    fn unsorted_or_non_positive_tables_are_rejected() {
        let o = Path::new("mass.csv");
        assert!(MassTable::new(vec![mp(200.0, 1.0, 0.0), mp(100.0, 1.0, 0.0)], o).is_err());
        assert!(MassTable::new(vec![mp(100.0, -1.0, 0.0), mp(200.0, 1.0, 0.0)], o).is_err());
        assert!(MassTable::new(vec![mp(100.0, 1.0, 0.0)], o).is_err());
    }
}
