//! The FSW's parameter set: the three tables and the constants of `fsw/data` (the FSW never
//! reads the plant's truth data).
//!
//! The committed `fsw/data` files are compiled into the library ([`EMBEDDED`]), so a binary
//! flies the same parameters wherever it is installed, with no path into a source tree. A
//! directory given in the config (`[fsw] params_dir`) replaces them all: [`FswParams::for_config`].

use std::path::{Path, PathBuf};

use crate::{EstimatorTable, FswConfig, FswConstants, FswError, GainTable, GuidanceProfile};

/// File names inside the parameter directory.
pub const GAINS_FILE: &str = "fcs_gains.csv";
pub const COMMANDS_FILE: &str = "commands.csv";
pub const ESTIMATOR_FILE: &str = "estimator_gains.csv";
pub const CONSTANTS_FILE: &str = "fsw_params.toml";

/// Every file a parameter directory must hold.
pub const PARAM_FILES: [&str; 4] = [GAINS_FILE, COMMANDS_FILE, ESTIMATOR_FILE, CONSTANTS_FILE];

/// How errors name the embedded files (`(embedded) fsw/data/fcs_gains.csv`): not a path on
/// any disk.
pub const EMBEDDED_DIR: &str = "(embedded) fsw/data";

/// The text of the four parameter files.
#[derive(Debug, Clone, Copy)]
pub struct ParamTexts<'a> {
    /// `fcs_gains.csv`.
    pub gains: &'a str,
    /// `commands.csv`.
    pub commands: &'a str,
    /// `estimator_gains.csv`.
    pub estimator: &'a str,
    /// `fsw_params.toml`.
    pub constants: &'a str,
}

impl<'a> ParamTexts<'a> {
    /// (file name, text) of each file, in [`PARAM_FILES`] order.
    pub fn files(&self) -> [(&'static str, &'a str); 4] {
        [
            (GAINS_FILE, self.gains),
            (COMMANDS_FILE, self.commands),
            (ESTIMATOR_FILE, self.estimator),
            (CONSTANTS_FILE, self.constants),
        ]
    }
}

/// The committed `fsw/data`, as compiled into this library (a test checks it equals the files).
pub const EMBEDDED: ParamTexts<'static> = ParamTexts {
    gains: include_str!("../data/fcs_gains.csv"),
    commands: include_str!("../data/commands.csv"),
    estimator: include_str!("../data/estimator_gains.csv"),
    constants: include_str!("../data/fsw_params.toml"),
};

/// Everything the FSW knows about the vehicle and the mission before flight.
#[derive(Debug, Clone, PartialEq)]
pub struct FswParams {
    pub gains: GainTable,
    pub guidance: GuidanceProfile,
    pub estimator: EstimatorTable,
    pub constants: FswConstants,
}

impl FswParams {
    /// The parameters a config flies: [`FswParams::embedded`] when `params_dir` is empty,
    /// else every file from that directory ([`FswParams::load_dir`]).
    pub fn for_config(cfg: &FswConfig) -> Result<Self, FswError> {
        if cfg.params_dir.as_os_str().is_empty() {
            Self::embedded()
        } else {
            Self::load_dir(&cfg.params_dir)
        }
    }

    /// The committed `fsw/data` compiled into the library.
    pub fn embedded() -> Result<Self, FswError> {
        Self::parse(Path::new(EMBEDDED_DIR), &EMBEDDED)
    }

    /// A parameter directory named by `[fsw] params_dir`: it must exist and hold every one of
    /// [`PARAM_FILES`]; any failure is a [`FswError::ParamsDir`] naming the key, the
    /// directory and the file at fault.
    pub fn load_dir(dir: &Path) -> Result<Self, FswError> {
        let refuse = |reason: String| FswError::ParamsDir {
            dir: dir.to_path_buf(),
            reason,
        };
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(refuse("not a directory".into())),
            Err(e) => return Err(refuse(format!("cannot open the directory: {e}"))),
        }
        if let Some(missing) = PARAM_FILES.iter().find(|f| !dir.join(f).is_file()) {
            return Err(refuse(format!(
                "has no {missing} (a parameter directory holds {})",
                PARAM_FILES.join(", ")
            )));
        }
        Self::load(dir).map_err(|e| refuse(e.to_string()))
    }

    /// Loads `fcs_gains.csv`, `commands.csv`, `estimator_gains.csv` and `fsw_params.toml`
    /// from `dir`.
    pub fn load(dir: &Path) -> Result<Self, FswError> {
        let read = |name: &str| crate::time_table::read_text(&dir.join(name));
        Self::parse(
            dir,
            &ParamTexts {
                gains: &read(GAINS_FILE)?,
                commands: &read(COMMANDS_FILE)?,
                estimator: &read(ESTIMATOR_FILE)?,
                constants: &read(CONSTANTS_FILE)?,
            },
        )
    }

    /// The parameters from the four files' text; `dir` only names them in errors
    /// (`dir/fcs_gains.csv`, ...).
    pub fn parse(dir: &Path, texts: &ParamTexts) -> Result<Self, FswError> {
        let constants = Self::parse_constants(&dir.join(CONSTANTS_FILE), texts.constants)?;
        Self::from_parts(
            GainTable::parse(&dir.join(GAINS_FILE), texts.gains)?,
            GuidanceProfile::parse(&dir.join(COMMANDS_FILE), texts.commands)?,
            EstimatorTable::parse(&dir.join(ESTIMATOR_FILE), texts.estimator)?,
            constants,
        )
    }

    /// `fsw/data` of the source tree this library was built from: only for the tools and
    /// tests that read or rewrite the committed files; a binary flies [`FswParams::embedded`].
    pub fn source_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
    }

    /// Reads and checks `fsw_params.toml`.
    pub fn load_constants(path: &Path) -> Result<FswConstants, FswError> {
        Self::parse_constants(path, &crate::time_table::read_text(path)?)
    }

    /// [`FswParams::load_constants`] on the file's text; `origin` names it in errors.
    pub fn parse_constants(origin: &Path, text: &str) -> Result<FswConstants, FswError> {
        let c: FswConstants = toml::from_str(text).map_err(|e| FswError::Toml {
            path: origin.to_path_buf(),
            reason: e.to_string(),
        })?;
        c.check_file(origin)?;
        Ok(c)
    }

    /// A parameter set from parts already built (tests, tools); checks the constants.
    pub fn from_parts(
        gains: GainTable,
        guidance: GuidanceProfile,
        estimator: EstimatorTable,
        constants: FswConstants,
    ) -> Result<Self, FswError> {
        constants.check()?;
        Ok(Self {
            gains,
            guidance,
            estimator,
            constants,
        })
    }
}
