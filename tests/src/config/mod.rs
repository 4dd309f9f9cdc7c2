//! Launch configs: the TOML file `zulu fly` reads, `[run]`, `[fsw]`, `[plant]`, `[timing]`,
//! `[ros2]`, `[cores]` (every key is documented in `launch_configs/README.md`).
//!
//! A config is refused, naming the file, the key and what is allowed, when it has an
//! unknown key, a value of the wrong type or a value out of range. `--set KEY=VALUE`
//! overrides take the same dotted keys (`run.duration_s`, `fsw.rate_hz`) and go through the
//! same checks.

mod check;
mod sections;
mod zulu_tables;

use std::collections::BTreeSet;
use std::fmt::Debug;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use check::{in_range, CheckError};
pub use sections::pacing_notes;
pub use sections::{
    CoresConfig, Mode, Ros2Config, RunConfig, TimingConfig, Transport, MAX_MONITOR_RATE_HZ,
    MIN_MONITOR_RATE_HZ,
};
pub use zulu_tables::ZuluConfig;

/// A config table owned by a library (`[fsw]`, `[plant]`): serde with unknown keys refused,
/// a default, and its own range checks.
pub trait Section: Serialize + DeserializeOwned + Default + Clone + Debug {
    /// Range checks of the library; the message names the key and what is allowed.
    fn check(&self) -> Result<(), String>;
}

/// The `[fsw]` table also sets the frame rate of the whole run.
pub trait FswSection: Section {
    /// FSW cycles (= bus frames) per second.
    fn rate_hz(&self) -> f64;
}

/// One launch config, `F` and `P` being the FSW's and the plant's tables.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound = "F: Section, P: Section")]
pub struct LaunchConfig<F, P> {
    #[serde(default)]
    pub run: RunConfig,
    #[serde(default)]
    pub fsw: F,
    #[serde(default)]
    pub plant: P,
    #[serde(default)]
    pub timing: TimingConfig,
    #[serde(default)]
    pub ros2: Ros2Config,
    #[serde(default)]
    pub cores: CoresConfig,
}

/// Why a launch config was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: cannot read: {reason}")]
    Read { file: PathBuf, reason: String },
    #[error("{file}: not valid TOML: {reason}")]
    Syntax { file: PathBuf, reason: String },
    #[error("{file}: unknown table [{table}]; allowed tables: {allowed}")]
    UnknownTable {
        file: PathBuf,
        table: String,
        allowed: String,
    },
    #[error("{file}: key `{key}`{origin}: {reason}")]
    Key {
        file: PathBuf,
        key: String,
        origin: &'static str,
        reason: String,
    },
    #[error("{file}: {err}")]
    Range { file: PathBuf, err: CheckError },
    #[error("{file}: [{table}]: {reason}")]
    Library {
        file: PathBuf,
        table: &'static str,
        reason: String,
    },
    #[error("--set {arg}: {reason}")]
    Set { arg: String, reason: String },
}

const TABLES: [&str; 6] = ["run", "fsw", "plant", "timing", "ros2", "cores"];

impl<F: FswSection, P: Section> LaunchConfig<F, P> {
    /// Reads `file`, applies the `--set KEY=VALUE` overrides in order, and checks everything.
    pub fn load(file: &Path, sets: &[String]) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(file).map_err(|e| ConfigError::Read {
            file: file.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::parse(&text, file, sets)
    }

    /// As [`Self::load`], from text; `file` only names the source in messages.
    pub fn parse(text: &str, file: &Path, sets: &[String]) -> Result<Self, ConfigError> {
        let file_buf = file.to_path_buf();
        let mut table: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            file: file_buf.clone(),
            reason: e.to_string(),
        })?;
        let mut set_keys = BTreeSet::new();
        for arg in sets {
            set_keys.insert(apply_set(&mut table, arg)?);
        }
        for key in table.keys() {
            if !TABLES.contains(&key.as_str()) {
                return Err(ConfigError::UnknownTable {
                    file: file_buf,
                    table: key.clone(),
                    allowed: TABLES.join(", "),
                });
            }
        }
        let get = |name: &str| table.get(name).cloned();
        let cfg = Self {
            run: section(&file_buf, "run", get("run"), &set_keys)?,
            fsw: section(&file_buf, "fsw", get("fsw"), &set_keys)?,
            plant: section(&file_buf, "plant", get("plant"), &set_keys)?,
            timing: section(&file_buf, "timing", get("timing"), &set_keys)?,
            ros2: section(&file_buf, "ros2", get("ros2"), &set_keys)?,
            cores: section(&file_buf, "cores", get("cores"), &set_keys)?,
        };
        cfg.check().map_err(|e| match e {
            Checked::Range(err) => ConfigError::Range {
                file: file_buf.clone(),
                err,
            },
            Checked::Library(table, reason) => ConfigError::Library {
                file: file_buf.clone(),
                table,
                reason,
            },
        })?;
        Ok(cfg)
    }

    fn check(&self) -> Result<(), Checked> {
        self.run.check().map_err(Checked::Range)?;
        self.timing.check().map_err(Checked::Range)?;
        self.ros2.check().map_err(Checked::Range)?;
        self.cores.check().map_err(Checked::Range)?;
        self.fsw.check().map_err(|r| Checked::Library("fsw", r))?;
        // The FSW's lead before the plant's frame must leave it the rest of its frame.
        let half_frame_us = self.frame_dt_s() * 1e6 / 2.0;
        in_range(
            "timing.fsw_lead_us",
            self.timing.fsw_lead_us,
            0.0,
            half_frame_us.min(5000.0),
            "us (at most half a frame)",
        )
        .map_err(Checked::Range)?;
        // A paced lockstep frame must be well inside the lockstep watchdog's frame, or every
        // paced gap between two frames would count as a silent peer.
        if self.run.lockstep_speedup_max != 0.0 {
            let timeout_ms = self.run.lockstep_frame_timeout_ms;
            let min =
                (2.0 * self.frame_dt_s() * 1e3 / timeout_ms).max(sections::LOCKSTEP_SPEEDUP_MIN);
            in_range(
                "run.lockstep_speedup_max",
                self.run.lockstep_speedup_max,
                min,
                sections::LOCKSTEP_SPEEDUP_MAX,
                &format!(
                    "x real time (a paced frame at most half of run.lockstep_frame_timeout_ms = {timeout_ms} ms), or 0 (unpaced)"
                ),
            )
            .map_err(Checked::Range)?;
        }
        self.plant
            .check()
            .map_err(|r| Checked::Library("plant", r))?;
        Ok(())
    }

    /// The config as TOML, every key resolved (what the run really flew with).
    pub fn to_toml(&self) -> String {
        toml::to_string(self)
            .unwrap_or_else(|e| format!("# resolved config not serialisable: {e}\n"))
    }

    /// The length of one frame (s).
    pub fn frame_dt_s(&self) -> f64 {
        1.0 / self.fsw.rate_hz()
    }
}

enum Checked {
    Range(CheckError),
    Library(&'static str, String),
}

/// Deserialises table `name`; on failure finds the key at fault by trying each key alone on
/// top of the defaults, so a type error names its key.
fn section<T: Serialize + DeserializeOwned + Default>(
    file: &Path,
    name: &str,
    value: Option<toml::Value>,
    set_keys: &BTreeSet<String>,
) -> Result<T, ConfigError> {
    let Some(value) = value else {
        return Ok(T::default());
    };
    let key_err = |key: String, reason: String| ConfigError::Key {
        file: file.to_path_buf(),
        origin: if set_keys.contains(&key) {
            " (from --set)"
        } else {
            ""
        },
        key,
        reason,
    };
    let toml::Value::Table(table) = value else {
        return Err(key_err(
            name.to_string(),
            format!("must be a table [{name}]"),
        ));
    };
    match T::deserialize(toml::Value::Table(table.clone())) {
        Ok(v) => Ok(v),
        Err(whole) => {
            let defaults = toml::Table::try_from(T::default()).unwrap_or_default();
            for (key, v) in &table {
                let mut alone = defaults.clone();
                alone.insert(key.clone(), v.clone());
                if let Err(e) = T::deserialize(toml::Value::Table(alone)) {
                    return Err(key_err(
                        format!("{name}.{key}"),
                        e.to_string().trim().replace('\n', " "),
                    ));
                }
            }
            Err(key_err(
                name.to_string(),
                whole.to_string().trim().replace('\n', " "),
            ))
        }
    }
}

/// Applies `KEY=VALUE` (VALUE in TOML syntax; a bare word is a string); returns KEY.
fn apply_set(table: &mut toml::Table, arg: &str) -> Result<String, ConfigError> {
    let set_err = |reason: &str| ConfigError::Set {
        arg: arg.to_string(),
        reason: reason.to_string(),
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| set_err("expected KEY=VALUE"))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() < 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(set_err("KEY must be TABLE.KEY, e.g. run.duration_s"));
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let mut cur = table;
    for part in &parts[..parts.len() - 1] {
        let entry = cur
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = entry
            .as_table_mut()
            .ok_or_else(|| set_err(&format!("`{part}` is not a table")))?;
    }
    cur.insert(parts[parts.len() - 1].to_string(), value);
    Ok(key.to_string())
}
