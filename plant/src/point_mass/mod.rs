//! The trajectory tool (its requirement: "the guidance command profile ... produced by a reproducible
//! trajectory tool"): a point-mass ascent of the vehicle data set over the rotating WGS-84
//! Earth with J2 gravity and the US 1976 atmosphere of [`crate::env`], a pitch program shaped
//! like the seed's ([`steering`]), and a shooting method ([`design`]) that tunes it onto the
//! seed's envelope ([`envelope`]). It writes the FSW's guidance profile `fsw/data/commands.csv`
//! and estimator table `fsw/data/estimator_gains.csv` ([`output`]).
//!
//! Run `cargo run -p zulu_plant --release --bin design_trajectory` to re-solve from the
//! committed parameters (`plant/data/trajectory_design.csv`) and rewrite all three files;
//! `--check` only re-simulates and compares. A test fails if the committed FSW files are not
//! exactly what the committed parameters and data produce.

pub mod design;
pub mod envelope;
pub mod output;
pub mod sim;
pub mod steering;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

/// `plant/data`.
pub fn plant_data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

/// `fsw/data`.
pub fn fsw_data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fsw/data")
}

/// File name of the solved steering parameters in `plant/data`.
pub const PARAMS_FILE: &str = "trajectory_design.csv";
