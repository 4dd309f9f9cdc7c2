//! Launch configs: the TOML file `zulu fly` reads, `[run]`, `[fsw]`, `[plant]`, `[timing]`,
//! `[ros2]`, `[cores]` (every key is documented in `launch_configs/README.md`).
//!
//! A config is refused, naming the file, the key and what is allowed, when it has an
//! unknown key, a value of the wrong type or a value out of range. `--set KEY=VALUE`
//! overrides take the same dotted keys (`run.duration_s`, `fsw.rate_hz`) and go through the
//! same checks.

mod zulu_tables;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use std::fmt::Debug;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use zulu_runtime::config::{
    in_range, pacing_notes, section, CheckError, ConfigError, CoresConfig, Mode, ProcessConfig,
    ProcessTable, ProcessTables, Ros2Config, RunConfig, TimingConfig, Transport,
    MAX_MONITOR_RATE_HZ, MIN_MONITOR_RATE_HZ,
};
pub use zulu_tables::ZuluConfig;

/// A config table owned by a library (`[fsw]`, `[plant]`): serde with unknown keys refused,
/// a default, its name in the file and its own range checks.
pub trait Section: Serialize + DeserializeOwned + Default + Clone + Debug {
    /// The table's name in a config file.
    const TABLE: &'static str;
    /// Range checks of the library; the error names the full dotted key, the value and what
    /// is allowed, as every other table's.
    fn check(&self) -> Result<(), CheckError>;
    /// The table's keys that name a file or directory (key in the table, path), for
    /// [`LaunchConfig::parse`] to resolve before [`Section::check`]; none by default.
    fn paths_mut(&mut self) -> Vec<(&'static str, &mut PathBuf)> {
        Vec::new()
    }
    /// The faults the table scripts (`[[plant.faults]]`), for the run's summary; none by
    /// default.
    fn injected_faults(&self) -> Vec<InjectedFault> {
        Vec::new()
    }
}

/// A scripted fault as the run's summary lists it (`summary.json` `faults.injected`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InjectedFault {
    /// Its kind (`gimbal_stuck`).
    pub kind: &'static str,
    /// What it acts on (`slot 2 pitch`, `gyro_y`, `jet 1`).
    pub target: String,
    /// Its window as configured (s of sim time); `end_s` none: to the end of the flight.
    pub start_s: f64,
    pub end_s: Option<f64>,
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

const TABLES: [&str; 6] = ["run", "fsw", "plant", "timing", "ros2", "cores"];

impl<F: FswSection, P: Section> LaunchConfig<F, P> {
    /// Reads `file`, applies the `--set KEY=VALUE` overrides in order, and checks everything.
    pub fn load(file: &Path, sets: &[String]) -> Result<Self, ConfigError> {
        let text = zulu_msgs::input_file::read_text(file).map_err(|source| ConfigError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Self::parse(&text, file, sets)
    }

    /// As [`Self::load`], from text; `file` only names the source in messages.
    pub fn parse(text: &str, file: &Path, sets: &[String]) -> Result<Self, ConfigError> {
        let file_buf = file.to_path_buf();
        let mut table = zulu_runtime::config::parse_toml(text, file)?;
        let mut set_keys = BTreeSet::new();
        for arg in sets {
            set_keys.insert(apply_set(&mut table, arg)?);
        }
        zulu_runtime::config::refuse_unknown_tables(&table, file, &TABLES)?;
        let get = |name: &str| table.get(name).cloned();
        let mut cfg = Self {
            run: section(&file_buf, "run", get("run"), &set_keys)?,
            fsw: section(&file_buf, "fsw", get("fsw"), &set_keys)?,
            plant: section(&file_buf, "plant", get("plant"), &set_keys)?,
            timing: section(&file_buf, "timing", get("timing"), &set_keys)?,
            ros2: section(&file_buf, "ros2", get("ros2"), &set_keys)?,
            cores: section(&file_buf, "cores", get("cores"), &set_keys)?,
        };
        // Relative paths: from the config file's directory, or from the current directory for
        // a `--set` value (what a shell user typed). Absolute from here on, so that the
        // processes and a re-flown `config.toml` find the same files wherever they run.
        let config_dir = file.parent().unwrap_or(Path::new(""));
        let fsw_paths = cfg
            .fsw
            .paths_mut()
            .into_iter()
            .map(|(k, p)| (F::TABLE, k, p));
        let plant_paths = cfg
            .plant
            .paths_mut()
            .into_iter()
            .map(|(k, p)| (P::TABLE, k, p));
        for (table, key, path) in fsw_paths.chain(plant_paths) {
            let from_set = set_keys.contains(&format!("{table}.{key}"));
            resolve_path(path, if from_set { Path::new("") } else { config_dir });
        }
        cfg.check().map_err(|err| ConfigError::Range {
            file: file_buf.clone(),
            err,
        })?;
        Ok(cfg)
    }

    fn check(&self) -> Result<(), CheckError> {
        self.fsw.check()?;
        self.process_tables().check()?;
        self.plant.check()
    }

    /// The tables every process reads, as the launch file resolves them.
    pub fn process_tables(&self) -> ProcessTables {
        ProcessTables {
            process: ProcessTable {
                frame_rate_hz: self.fsw.rate_hz(),
            },
            run: self.run.clone(),
            timing: self.timing.clone(),
            ros2: self.ros2.clone(),
            cores: self.cores.clone(),
        }
    }

    /// The resolved config file of the FSW process: the process tables and `[fsw]`.
    pub fn fsw_process(&self) -> ProcessConfig<F> {
        ProcessConfig {
            tables: self.process_tables(),
            table: F::TABLE,
            own: self.fsw.clone(),
        }
    }

    /// The resolved config file of the plant process: the process tables and `[plant]`.
    pub fn plant_process(&self) -> ProcessConfig<P> {
        ProcessConfig {
            tables: self.process_tables(),
            table: P::TABLE,
            own: self.plant.clone(),
        }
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

/// `path` made absolute: a relative one joined to `base` (itself relative to the current
/// directory when relative); an empty path stays empty (it means "none": the compiled-in
/// data). When the current directory is unreadable the path is left as joined.
fn resolve_path(path: &mut PathBuf, base: &Path) {
    if path.as_os_str().is_empty() || path.is_absolute() {
        return;
    }
    let joined = base.join(&*path);
    *path = std::path::absolute(&joined).unwrap_or(joined);
}
/// The longest `--set` key (bytes): the deepest key of a launch config is far shorter.
const MAX_SET_KEY_BYTES: usize = 128;
/// The longest `--set` value (bytes): the longest a config holds is a path or a prefix.
const MAX_SET_VALUE_BYTES: usize = 4096;

/// Applies `KEY=VALUE` (VALUE one TOML value on one line; a bare word is a string); returns
/// KEY. Refused, naming the argument (echoed bounded: `bounded_echo`): no `=`, a key that is
/// not TABLE.KEY, a key or value too long, a newline or other control character (a TOML
/// value is one line; the text after a newline would be read as more keys, or dropped), or
/// text after the value.
fn apply_set(table: &mut toml::Table, arg: &str) -> Result<String, ConfigError> {
    let set_err = |reason: &str| ConfigError::Set {
        arg: zulu_runtime::config::bounded_echo(arg),
        reason: reason.to_string(),
    };
    if let Some(c) = arg.chars().find(|c| c.is_control() && *c != '\t') {
        return Err(set_err(&format!(
            "VALUE must be one TOML value on one line: found the control character {c:?}"
        )));
    }
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| set_err("expected KEY=VALUE"))?;
    let key = key.trim();
    if key.len() > MAX_SET_KEY_BYTES {
        return Err(set_err(&format!(
            "KEY is {} bytes long; the longest allowed is {MAX_SET_KEY_BYTES}",
            key.len()
        )));
    }
    if raw.len() > MAX_SET_VALUE_BYTES {
        return Err(set_err(&format!(
            "VALUE is {} bytes long; the longest allowed is {MAX_SET_VALUE_BYTES}",
            raw.len()
        )));
    }
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() < 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(set_err("KEY must be TABLE.KEY, e.g. run.duration_s"));
    }
    // The table is checked here, not with the file's: an unknown one is the argument's fault.
    if !TABLES.contains(&parts[0]) {
        return Err(set_err(&format!(
            "unknown table `{}`; allowed tables: {}",
            zulu_runtime::config::bounded_echo(parts[0]),
            TABLES.join(", ")
        )));
    }
    // One value and nothing else: `v = <raw>` must parse to the single key `v` (text after
    // the value, as `20 x = 1`, is refused rather than added or dropped).
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) if t.len() == 1 => t
            .remove("v")
            .ok_or_else(|| set_err("VALUE is not a TOML value"))?,
        Ok(_) => return Err(set_err("VALUE must be one TOML value")),
        Err(_) => {
            let word = raw.trim();
            // A number TOML cannot hold (an integer beyond 64-bit signed) is not a bare word:
            // read as a string it would be blamed on the key's type.
            let numeric = word
                .trim_start_matches(['+', '-'])
                .starts_with(|c: char| c.is_ascii_digit())
                && word
                    .chars()
                    .all(|c| c.is_ascii_digit() || "+-._eE".contains(c));
            if numeric {
                return Err(set_err(
                    "VALUE is not a number TOML can hold (an integer is 64-bit signed: \
                     -9223372036854775808..=9223372036854775807; a float is finite; \
                     quote a string: KEY='text')",
                ));
            }
            // A bare word is a string (`run.transport=ros2`); anything TOML-like is not.
            let bare = !word.is_empty()
                && word
                    .chars()
                    .all(|c| c.is_alphanumeric() || "_-./:+@".contains(c));
            if !bare {
                return Err(set_err(
                    "VALUE is not one TOML value (quote a string: KEY='text')",
                ));
            }
            toml::Value::String(word.to_string())
        }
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
