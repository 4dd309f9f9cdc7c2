//! The real `[fsw]` and `[plant]` tables: the libraries' own config types, their range errors
//! in the one shape every table reports (`CheckError { key, value, allowed }`, the key dotted
//! from the table's name).

use super::{CheckError, FswSection, LaunchConfig, Section};

impl Section for zulu_fsw::FswConfig {
    const TABLE: &'static str = "fsw";
    fn check(&self) -> Result<(), CheckError> {
        self.validate().map_err(|e| match e {
            zulu_fsw::FswError::Config {
                key,
                value,
                allowed,
            } => CheckError::new(&format!("fsw.{key}"), value, &format!("allowed {allowed}")),
            other => CheckError::new("fsw", "", &other.to_string()),
        })
    }
}

impl FswSection for zulu_fsw::FswConfig {
    fn rate_hz(&self) -> f64 {
        self.rate_hz as f64
    }
}

impl Section for zulu_plant::PlantConfig {
    const TABLE: &'static str = "plant";
    fn check(&self) -> Result<(), CheckError> {
        self.validate().map_err(|e| {
            CheckError::new(
                &format!("plant.{}", e.key),
                &e.value,
                &format!("allowed {}", e.allowed),
            )
        })
    }
}

/// The launch config of a Zulu run.
pub type ZuluConfig = LaunchConfig<zulu_fsw::FswConfig, zulu_plant::PlantConfig>;
