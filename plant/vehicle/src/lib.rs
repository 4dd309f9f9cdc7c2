//! The Zulu vehicle data set: types and loaders for the reviewable text files under
//! `plant/data/` (see `plant/data/README.md` for the provenance of every value and the table
//! of checks against the seed).
//!
//! # What is in the data set
//! | file | type | content |
//! |---|---|---|
//! | `vehicle.toml` | [`ReferenceGeometry`], [`RcsJet`], [`ReleaseState`], [`NominalTimeline`], per-stage [`EngineData`] geometry, [`DampingDerivatives`], jettisoned masses | hand-written, each value with its seed line or derivation |
//! | `mass_properties.csv` | [`MassTable`] | mass, inertia tensor about the CG, CG vs mass, all stages |
//! | `aero_stage1.csv`, `aero_stage2.csv` | [`AeroTable`] | CA, CY, CZ, Cl, Cm, Cn about the MRC on the seed's grids (stage 3 flies the stage-2 table, as the seed's 6-DOF does) |
//! | `thrust_stage*.csv` | [`ThrustCurve`] | thrust vs time since the engine's ignition command |
//! | `propulsion.toml` | [`EngineData::isp_s`] | Isp of each curve (mass flow = thrust / (Isp g0)) |
//! | `synthesis.toml` | (input of the synthesis tool) | the anchors and shapes from which the tables above are generated |
//!
//! The tables the seed does not give (aero, mass properties, thrust) are **generated** from
//! `synthesis.toml` by `cargo run -p zulu_vehicle --bin synthesize_vehicle_data` (see the
//! [`synthesis`] module); a test fails if the committed files differ from what the tool writes.
//!
//! The [`checks`] module computes, from a loaded data set, every seed number the data must
//! reproduce (the nine masses, T30 inertia/CG, T30 and MaxQ aero derivatives, the Kml mixing
//! columns, the T30 pitch time to double); `cargo run -p zulu_vehicle --bin vehicle_checks`
//! prints them as the table of `plant/data/README.md`. [`nominal`] gives the nominal thrust
//! per slot and mass vs time when every event is commanded on the [`NominalTimeline`].
//!
//! # Units and conventions
//! ft, slug, lbf, s in the files and in every field (the unit is in the name); angles are
//! degrees in the files and **radians** in the loaded types. Vehicle reference coordinates:
//! x forward (negative aft: the MRC is at x = -228.19 ft), y right, z down. Aero
//! conventions are in [`aero`], mass-table conventions in [`mass`]. Engine slots: 0, 1 =
//! stage-1 engines 1 (left, y = -8.7 ft) and 2 (right); slot 2 = the stage-2 core engine and
//! then the stage-3 engine (the seed's "engine 3"). The gimbal sign convention is the one of
//! `zulu_msgs::ActuatorCommand` (positive pitch deflection pushes the tail up, nose down).
//!
//! Every lookup ([`AeroTable::coefficients`], [`MassTable::at_mass`],
//! [`ThrustCurve::thrust_lbf`]) is allocation-free, so it can run in every RK4 substep.
//!
//! ```no_run
//! let v = zulu_vehicle::VehicleData::embedded()?;
//! let c = v.stages[0].aero.coefficients(1.34, 4.88_f64.to_radians(), 0.0);
//! let mp = v.mass_table.at_mass(10600.0);
//! let t = v.stages[0].engines[0].thrust.thrust_lbf(25.0);
//! # let _ = (c, mp, t);
//! # Ok::<(), zulu_vehicle::VehicleDataError>(())
//! ```

#![forbid(unsafe_code)]
// `!(x > 0.0)` is used on purpose: it is true for NaN, which must be rejected too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod aero;
pub mod checks;
mod config;
mod csv_io;
mod error;
pub mod interp;
pub mod mass;
pub mod nominal;
pub mod synthesis;
pub mod thrust;

use std::borrow::Cow;
use std::path::{Path, PathBuf};

pub use aero::{AeroCoefficients, AeroTable, DampingDerivatives};
pub use config::{NominalTimeline, RcsJet, ReferenceGeometry, ReleaseState};
pub use error::VehicleDataError;
pub use mass::{MassProperties, MassTable};
pub use thrust::ThrustCurve;

/// Standard gravity used to turn Isp into mass flow, `mdot = T / (Isp g0)` (ft/s^2; the
/// seed's Flixan files use 32.174, lines 728 and 758).
pub const G0_FT_S2: f64 = 32.174;

/// The whole vehicle data set.
#[derive(Debug, Clone)]
pub struct VehicleData {
    /// Index 0 = stage 1 (12800 slug at release), 1 = stage 2, 2 = stage 3.
    pub stages: [StageData; 3],
    /// Mass properties vs vehicle mass, all stages in one table (the seed's `Zulu.Mass`).
    pub mass_table: MassTable,
    /// Aero reference geometry.
    pub geometry: ReferenceGeometry,
    /// Accelerometer location, vehicle coordinates (ft): (-225, 0, 0), seed line 1066.
    pub accelerometer_ft: [f64; 3],
    /// The two RCS jets (seed lines 1115-1116): index 0 left (y = -4 ft), 1 right.
    pub rcs: [RcsJet; 2],
    /// State at release.
    pub release: ReleaseState,
    /// Nominal event times (what the FSW is designed to command).
    pub timeline: NominalTimeline,
}

/// The data of one stage (what flies between two separations).
#[derive(Debug, Clone)]
pub struct StageData {
    /// Aero table: stage 1 its own (16 Mach x 24 alpha x 3 beta), stages 2 and 3 the
    /// stage-2 table (16 x 15 x 3).
    pub aero: AeroTable,
    /// Rate damping derivatives.
    pub damping: DampingDerivatives,
    /// The engines of this stage: stage 1 slots 0 and 1, stages 2 and 3 slot 2.
    pub engines: Vec<EngineData>,
    /// Mass dropped at the separation that ends this stage (slug; 0 for stage 3).
    pub jettison_mass_slug: f64,
}

/// One gimballed engine.
#[derive(Debug, Clone)]
pub struct EngineData {
    /// Bus engine slot (0, 1 or 2).
    pub slot: usize,
    /// Gimbal (pivot) location, vehicle coordinates (ft).
    pub gimbal_ft: [f64; 3],
    /// Pitch mount angle (rad): the deflection at zero command about the mount.
    pub mount_pitch_rad: f64,
    /// Yaw mount angle (rad).
    pub mount_yaw_rad: f64,
    /// Position limit about the mount, pitch and yaw each (rad).
    pub max_deflection_rad: f64,
    /// Gimbal rate limit (rad/s).
    pub rate_limit_rad_s: f64,
    /// Natural frequency of the second-order actuator (rad/s).
    pub actuator_bandwidth_rad_s: f64,
    /// Damping ratio of the second-order actuator (-).
    pub actuator_damping_ratio: f64,
    /// Thrust vs time since this engine's ignition command.
    pub thrust: ThrustCurve,
    /// Specific impulse (s): mass flow = thrust / (isp * [`G0_FT_S2`]).
    pub isp_s: f64,
}

/// How errors name the embedded files (`(embedded) plant/data/vehicle.toml`): not a path on
/// any disk.
pub const EMBEDDED_DIR: &str = "(embedded) plant/data";

/// The committed data set as compiled into this library: (file name, text) of every file
/// [`VehicleData::load`] reads from `plant/data` (a test checks they equal the files and that
/// the embedded set loads, i.e. that it lacks none that `vehicle.toml` names).
pub const EMBEDDED: [(&str, &str); 8] = [
    ("vehicle.toml", include_str!("../../data/vehicle.toml")),
    (
        "propulsion.toml",
        include_str!("../../data/propulsion.toml"),
    ),
    (
        "mass_properties.csv",
        include_str!("../../data/mass_properties.csv"),
    ),
    (
        "aero_stage1.csv",
        include_str!("../../data/aero_stage1.csv"),
    ),
    (
        "aero_stage2.csv",
        include_str!("../../data/aero_stage2.csv"),
    ),
    (
        "thrust_stage1.csv",
        include_str!("../../data/thrust_stage1.csv"),
    ),
    (
        "thrust_stage2.csv",
        include_str!("../../data/thrust_stage2.csv"),
    ),
    (
        "thrust_stage3.csv",
        include_str!("../../data/thrust_stage3.csv"),
    ),
];

impl VehicleData {
    /// `plant/data` of the source tree this library was built from: only for the tools and
    /// tests that read or rewrite the committed files; a binary flies
    /// [`VehicleData::embedded`].
    pub fn source_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
    }

    /// The committed data set compiled into the library ([`EMBEDDED`]).
    pub fn embedded() -> Result<Self, VehicleDataError> {
        let dir = Path::new(EMBEDDED_DIR);
        Self::parse(dir, &|name| {
            EMBEDDED
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, text)| Cow::Borrowed(*text))
                .ok_or_else(|| {
                    VehicleDataError::invalid(
                        dir.join(name),
                        "file",
                        "not in the embedded data set (vehicle.toml names a file it lacks)",
                    )
                })
        })
    }

    /// A data-set directory named by a config: it must be a directory, and hold
    /// `vehicle.toml`, `propulsion.toml` and every table they name (errors name the file).
    pub fn load_dir(dir: &Path) -> Result<Self, VehicleDataError> {
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => Self::load(dir),
            Ok(_) => Err(VehicleDataError::invalid(
                dir,
                "directory",
                "not a directory",
            )),
            Err(source) => Err(VehicleDataError::Io {
                path: dir.to_path_buf(),
                source,
            }),
        }
    }

    /// Loads `dir/vehicle.toml` and the files it names.
    pub fn load(dir: &Path) -> Result<Self, VehicleDataError> {
        Self::parse(dir, &|name| {
            csv_io::read_text(&dir.join(name)).map(Cow::Owned)
        })
    }

    /// The data set from its files' text: `text_of(name)` gives the text of the file `name`
    /// (`vehicle.toml`, `propulsion.toml` and the tables `vehicle.toml` names); `dir` only
    /// names the files in errors (`dir/name`).
    pub fn parse(
        dir: &Path,
        text_of: &dyn Fn(&str) -> Result<Cow<'static, str>, VehicleDataError>,
    ) -> Result<Self, VehicleDataError> {
        let vpath = dir.join("vehicle.toml");
        let vf: config::VehicleFile = parse_toml(&vpath, &text_of("vehicle.toml")?)?;
        let ppath = dir.join("propulsion.toml");
        let pf: config::PropulsionFile = parse_toml(&ppath, &text_of("propulsion.toml")?)?;
        validate_vehicle(&vf, &vpath)?;
        let table = |name: &str| -> Result<(PathBuf, Cow<'static, str>), VehicleDataError> {
            Ok((dir.join(name), text_of(name)?))
        };

        let (path, text) = table(&vf.mass_table)?;
        let mass_table = MassTable::parse_csv(&path, &text)?;
        let a = &vf.actuator;
        let mut stages = Vec::with_capacity(3);
        for (k, sf) in vf.stage.iter().enumerate() {
            let (path, text) = table(&sf.aero_table)?;
            let aero = AeroTable::parse_csv(&path, &text)?;
            let mut engines = Vec::new();
            for (j, ef) in sf.engine.iter().enumerate() {
                let key = format!("stage[{k}].engine[{j}]");
                let p = pf.propulsion.get(&ef.propulsion).ok_or_else(|| {
                    VehicleDataError::invalid(
                        &ppath,
                        &ef.propulsion,
                        format!("no [propulsion.{}] table (used by {key})", ef.propulsion),
                    )
                })?;
                if !(p.isp_s > 50.0 && p.isp_s < 1000.0) {
                    return Err(VehicleDataError::invalid(
                        &ppath,
                        format!("propulsion.{}.isp_s", ef.propulsion),
                        "allowed 50..1000 s",
                    ));
                }
                engines.push(EngineData {
                    slot: ef.slot,
                    gimbal_ft: ef.gimbal_ft,
                    mount_pitch_rad: ef.mount_pitch_deg.to_radians(),
                    mount_yaw_rad: ef.mount_yaw_deg.to_radians(),
                    max_deflection_rad: a.max_deflection_deg.to_radians(),
                    rate_limit_rad_s: a.rate_limit_deg_s.to_radians(),
                    actuator_bandwidth_rad_s: a.bandwidth_rad_s,
                    actuator_damping_ratio: a.damping_ratio,
                    thrust: {
                        let (path, text) = table(&p.thrust_curve)?;
                        ThrustCurve::parse_csv(&path, &text)?
                    },
                    isp_s: p.isp_s,
                });
            }
            stages.push(StageData {
                aero,
                damping: sf.damping,
                engines,
                jettison_mass_slug: sf.jettison_mass_slug,
            });
        }
        let stages: [StageData; 3] = stages.try_into().map_err(|_| {
            VehicleDataError::invalid(&vpath, "stage", "exactly 3 [[stage]] tables")
        })?;
        let r = &vf.release;
        let release = ReleaseState {
            alt_ft: r.alt_ft,
            lat_rad: r.lat_deg.to_radians(),
            lon_rad: r.lon_deg.to_radians(),
            speed_ft_s: r.speed_ft_s,
            alpha_rad: r.alpha_deg.to_radians(),
            gamma_rad: r.gamma_deg.to_radians(),
            heading_rad: r.heading_deg.to_radians(),
            euler_rad: r.euler_deg.map(f64::to_radians),
            omega_body_rad_s: r.omega_body_rad_s,
            mass_slug: r.mass_slug,
        };
        let rcs: [RcsJet; 2] = vf
            .rcs
            .clone()
            .try_into()
            .map_err(|_| VehicleDataError::invalid(&vpath, "rcs", "exactly 2 [[rcs]] jets"))?;
        Ok(Self {
            stages,
            mass_table,
            geometry: vf.geometry,
            accelerometer_ft: vf.accelerometer_ft,
            rcs,
            release,
            timeline: vf.timeline,
        })
    }
}

pub(crate) fn read_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
) -> Result<T, VehicleDataError> {
    parse_toml(path, &csv_io::read_text(path)?)
}

/// A TOML file's text (`path` names it in errors) as `T`.
///
/// Every number in a vehicle file is a physical quantity: `nan` and `inf` (valid TOML) are
/// refused here, naming the key, before any range check sees them, so a key without a range of
/// its own (a station, an offset) cannot carry one into the model.
fn parse_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, VehicleDataError> {
    let toml_error = |e: toml::de::Error| VehicleDataError::Toml {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let doc: toml::Table = toml::from_str(text).map_err(toml_error)?;
    if let Some(key) = first_non_finite(&doc) {
        return Err(VehicleDataError::invalid(
            path,
            key,
            "must be a finite number (nan and inf are refused)",
        ));
    }
    toml::from_str(text).map_err(toml_error)
}

/// The dotted key (`stage[1].engine[0].gimbal_x_ft`) of the first `nan` or `inf` in `table`.
fn first_non_finite(table: &toml::Table) -> Option<String> {
    fn walk(value: &toml::Value, key: String) -> Option<String> {
        match value {
            toml::Value::Float(v) if !v.is_finite() => Some(key),
            toml::Value::Array(items) => items
                .iter()
                .enumerate()
                .find_map(|(i, v)| walk(v, format!("{key}[{i}]"))),
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| walk(v, format!("{key}.{k}"))),
            _ => None,
        }
    }
    table.iter().find_map(|(k, v)| walk(v, k.clone()))
}

fn validate_vehicle(vf: &config::VehicleFile, path: &Path) -> Result<(), VehicleDataError> {
    let bad = |key: &str, msg: &str| Err(VehicleDataError::invalid(path, key, msg));
    let g = &vf.geometry;
    for (k, v) in [
        ("geometry.sref_ft2", g.sref_ft2),
        ("geometry.chord_ft", g.chord_ft),
        ("geometry.span_ft", g.span_ft),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return bad(k, "must be > 0");
        }
    }
    for (j, jet) in vf.rcs.iter().enumerate() {
        let n = jet.direction.iter().map(|d| d * d).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 1e-9 {
            return bad(&format!("rcs[{j}].direction"), "must be a unit vector");
        }
        if !(jet.max_thrust_lbf > 0.0) {
            return bad(&format!("rcs[{j}].max_thrust_lbf"), "must be > 0");
        }
    }
    let a = &vf.actuator;
    if !(a.max_deflection_deg > 0.0 && a.max_deflection_deg <= 15.0) {
        return bad("actuator.max_deflection_deg", "allowed 0 < x <= 15");
    }
    if !(a.rate_limit_deg_s > 0.0 && a.rate_limit_deg_s <= 200.0) {
        return bad("actuator.rate_limit_deg_s", "allowed 0 < x <= 200");
    }
    if !(a.bandwidth_rad_s > 1.0 && a.bandwidth_rad_s <= 1000.0) {
        return bad("actuator.bandwidth_rad_s", "allowed 1 < x <= 1000");
    }
    if !(a.damping_ratio > 0.0 && a.damping_ratio <= 2.0) {
        return bad("actuator.damping_ratio", "allowed 0 < x <= 2");
    }
    let t = &vf.timeline;
    let seq = [
        t.stage1_ignition_s,
        t.stage2_ignition_s,
        t.stage1_separation_s,
        t.stage2_separation_s,
        t.insertion_s,
    ];
    if !(t.stage1_ignition_s >= 0.0) || seq.windows(2).any(|w| !(w[1] > w[0])) {
        return bad(
            "timeline",
            "need 0 <= stage1_ignition < stage2_ignition < stage1_separation < stage2_separation < insertion",
        );
    }
    if !(t.stage3_ignition_s >= t.stage2_separation_s && t.stage3_ignition_s < t.insertion_s) {
        return bad(
            "timeline.stage3_ignition_s",
            "allowed stage2_separation_s <= x < insertion_s",
        );
    }
    let r = &vf.release;
    if !(r.mass_slug > 0.0 && r.speed_ft_s > 0.0 && r.alt_ft > -1000.0) {
        return bad(
            "release",
            "mass_slug and speed_ft_s must be > 0, alt_ft > -1000",
        );
    }
    if vf.stage.len() != 3 {
        return bad("stage", "exactly 3 [[stage]] tables");
    }
    for (k, s) in vf.stage.iter().enumerate() {
        if !(s.jettison_mass_slug >= 0.0) {
            return bad(&format!("stage[{k}].jettison_mass_slug"), "must be >= 0");
        }
        if s.engine.is_empty() {
            return bad(
                &format!("stage[{k}] ({}).engine", s.name),
                "at least one engine",
            );
        }
        for (j, e) in s.engine.iter().enumerate() {
            if e.slot > 2 {
                return bad(&format!("stage[{k}].engine[{j}].slot"), "allowed 0..=2");
            }
            if e.mount_pitch_deg.abs() > 10.0 || e.mount_yaw_deg.abs() > 10.0 {
                return bad(
                    &format!("stage[{k}].engine[{j}].mount_*_deg"),
                    "allowed -10..=10",
                );
            }
        }
    }
    Ok(())
}
