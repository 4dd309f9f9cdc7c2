//! Typed errors of the plant: bad commands, bad configuration, bad vehicle data, and a state
//! that stopped being finite. None of them panics; each leaves the plant state untouched.

use thiserror::Error;

/// Why the plant refused to build or to step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// A command value was NaN or infinite.
    #[error("actuator command field `{field}[{index}]` is not finite ({value})")]
    NonFiniteCommand {
        field: &'static str,
        index: usize,
        value: f64,
    },
    /// A command value was outside its physical range.
    #[error("actuator command field `{field}[{index}]` = {value} is outside [{min}, {max}]")]
    CommandOutOfRange {
        field: &'static str,
        index: usize,
        value: f64,
        min: f64,
        max: f64,
    },
    /// A configuration key was outside its allowed range.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The vehicle data cannot be flown (a missing engine, a non-positive mass, ...).
    #[error("vehicle data: {0}")]
    Vehicle(String),
    /// The FSW frame period is not usable.
    #[error("frame period {0} s is outside (0, 1] s")]
    FrameDt(f64),
    /// The frame would take more RK4 substeps than a frame may (`frame / substep_s`).
    #[error("a frame of {substeps} substeps is more than the {max} allowed: raise substep_s or the frame rate")]
    Substeps { substeps: f64, max: u32 },
    /// The integration produced a non-finite state (the step was not applied).
    #[error("the state became non-finite at t = {t_s} s ({what})")]
    NonFiniteState { t_s: f64, what: &'static str },
}

/// A `[plant]` configuration key outside its allowed range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("[plant] key `{key}` = {value} is not allowed: {allowed}")]
pub struct ConfigError {
    /// Dotted key, relative to the `[plant]` table (e.g. `wind.turbulence.sigma_ft_s`).
    pub key: String,
    /// The value given, as text.
    pub value: String,
    /// The allowed range, in words.
    pub allowed: String,
}
