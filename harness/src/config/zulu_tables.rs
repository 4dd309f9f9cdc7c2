//! The real `[fsw]` and `[plant]` tables: the libraries' own config types, their range errors
//! in the one shape every table reports (`CheckError { key, value, allowed }`, the key dotted
//! from the table's name).

use std::path::PathBuf;

use super::{CheckError, FswSection, LaunchConfig, Section};

impl Section for zulu_fsw::FswConfig {
    const TABLE: &'static str = "fsw";
    /// The ranges, and a `params_dir` loaded whole: a missing or bad parameter file refuses
    /// the config before any process starts (the `fsw` process loads it again itself).
    fn check(&self) -> Result<(), CheckError> {
        self.validate().map_err(|e| match e {
            zulu_fsw::FswError::Config {
                key,
                value,
                allowed,
            } => CheckError::new(&format!("fsw.{key}"), value, &format!("allowed {allowed}")),
            other => CheckError::new("fsw", "", &other.to_string()),
        })?;
        if self.params_dir.as_os_str().is_empty() {
            return Ok(());
        }
        let dir = format!("\"{}\"", self.params_dir.display());
        match zulu_fsw::FswParams::for_config(self) {
            Ok(_) => Ok(()),
            Err(zulu_fsw::FswError::ParamsDir { reason, .. }) => {
                Err(CheckError::new("fsw.params_dir", dir, &reason))
            }
            Err(other) => Err(CheckError::new("fsw.params_dir", dir, &other.to_string())),
        }
    }
    fn paths_mut(&mut self) -> Vec<(&'static str, &mut PathBuf)> {
        vec![("params_dir", &mut self.params_dir)]
    }
}

impl FswSection for zulu_fsw::FswConfig {
    fn rate_hz(&self) -> f64 {
        self.rate_hz as f64
    }
}

impl Section for zulu_plant::PlantConfig {
    const TABLE: &'static str = "plant";
    /// The ranges, and a `vehicle_dir` loaded whole, as for `[fsw] params_dir`.
    fn check(&self) -> Result<(), CheckError> {
        let plant_key = |e: zulu_plant::ConfigError| {
            CheckError::new(
                &format!("plant.{}", e.key),
                &e.value,
                &format!("allowed {}", e.allowed),
            )
        };
        self.validate().map_err(plant_key)?;
        let dir_key = |e: &dyn std::fmt::Display| {
            CheckError::new(
                "plant.vehicle_dir",
                format!("\"{}\"", self.vehicle_dir.display()),
                &e.to_string(),
            )
        };
        let data = match self.vehicle_data() {
            Ok(d) => d,
            Err(zulu_plant::PlantError::Config(e)) => return Err(plant_key(e)),
            Err(other) => return Err(dir_key(&other)),
        };
        // The model the plant will fly, built here as the plant builds it at start: a data
        // set that loads but makes no vehicle (a release mass below the masses it jettisons)
        // or a config the model refuses is a refused config (exit 2), not a plant that fails
        // after the run has started. The model does not depend on the frame length.
        match zulu_plant::from_vehicle_data::vehicle_model(&data)
            .and_then(|v| zulu_plant::Model::new(v, self.clone()))
        {
            Ok(_) => Ok(()),
            Err(zulu_plant::PlantError::Config(e)) => Err(plant_key(e)),
            Err(e) if self.vehicle_dir.as_os_str().is_empty() => Err(CheckError::new(
                "plant",
                "(the embedded vehicle data)",
                &e.to_string(),
            )),
            Err(e) => Err(dir_key(&e)),
        }
    }
    fn paths_mut(&mut self) -> Vec<(&'static str, &mut PathBuf)> {
        vec![("vehicle_dir", &mut self.vehicle_dir)]
    }
    fn injected_faults(&self) -> Vec<super::InjectedFault> {
        self.faults
            .iter()
            .map(|f| super::InjectedFault {
                kind: f.kind(),
                target: f.target(),
                start_s: f.window().0,
                end_s: f.end_s(),
            })
            .collect()
    }
}

/// The launch config of a Zulu run.
pub type ZuluConfig = LaunchConfig<zulu_fsw::FswConfig, zulu_plant::PlantConfig>;
