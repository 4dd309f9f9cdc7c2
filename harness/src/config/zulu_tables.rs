//! The real `[fsw]` and `[plant]` tables: the libraries' own config types.

use super::{FswSection, LaunchConfig, Section};

impl Section for zulu_fsw::FswConfig {
    const TABLE: &'static str = "fsw";
    type Error = zulu_fsw::FswError;
    fn check(&self) -> Result<(), Self::Error> {
        self.validate()
    }
}

impl FswSection for zulu_fsw::FswConfig {
    fn rate_hz(&self) -> f64 {
        self.rate_hz as f64
    }
}

impl Section for zulu_plant::PlantConfig {
    const TABLE: &'static str = "plant";
    type Error = zulu_plant::ConfigError;
    fn check(&self) -> Result<(), Self::Error> {
        self.validate()
    }
}

/// The launch config of a Zulu run.
pub type ZuluConfig = LaunchConfig<zulu_fsw::FswConfig, zulu_plant::PlantConfig>;
