//! The one error type of the FSW library: every variant names the file or key at fault.

use std::path::PathBuf;

/// Why the FSW could not load its parameters or accept its configuration.
///
/// The per-cycle path never returns an error: a bad sensor frame is rejected, counted in the
/// telemetry and answered with a held or safe command (see [`crate::FlightSoftware::step`]).
#[derive(Debug, thiserror::Error)]
pub enum FswError {
    #[error("fsw: cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("fsw: {path}, line {line}: {reason}")]
    Csv {
        path: PathBuf,
        line: u64,
        reason: String,
    },
    #[error("fsw: {path}: {reason}")]
    Toml { path: PathBuf, reason: String },
    #[error("fsw: {path}: table is unusable: {reason}")]
    Table { path: PathBuf, reason: String },
    #[error("fsw config: key `{key}` = {value} is outside the allowed range {allowed}")]
    Config {
        key: &'static str,
        value: String,
        allowed: &'static str,
    },
    /// `[fsw] params_dir` names no usable parameter directory: it does not exist, lacks one
    /// of the files, or a file does not load (`reason` names the file).
    #[error("fsw config: key `params_dir` = \"{}\": {reason}", dir.display())]
    ParamsDir { dir: PathBuf, reason: String },
    /// A constant of `fsw_params.toml` outside its allowed range (or events out of order).
    #[error("fsw: {}: key `{key}` = {value} is outside the allowed range {allowed}", path.display())]
    Constant {
        path: PathBuf,
        key: &'static str,
        value: String,
        allowed: String,
    },
    #[error("fsw parameters: `{key}` = {value} is invalid: {reason}")]
    Param {
        key: &'static str,
        value: String,
        reason: &'static str,
    },
}
