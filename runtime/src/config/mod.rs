//! The config tables a process reads (`[process]`, `[run]`, `[timing]`, `[ros2]`, `[cores]`,
//! and its own library's table, `[fsw]` or `[plant]`), and the checks every table shares.
//!
//! The launcher resolves the launch file (the harness's `LaunchConfig`) and hands each
//! process a file of its own: the process tables and its library's table, nothing else. So
//! the FSW never parses `[plant]` and the plant never parses `[fsw]`; the frame rate, which
//! the `[fsw]` table sets for the whole run, reaches the plant as `process.frame_rate_hz`.
//!
//! A table is refused, naming the file, the key and what is allowed, when it has an unknown
//! key, a value of the wrong type or a value out of range.

mod check;
mod sections;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use check::{in_range, CheckError};
pub use sections::{
    pacing_notes, CoresConfig, Mode, Ros2Config, RunConfig, TimingConfig, Transport,
    LOCKSTEP_SPEEDUP_MAX, LOCKSTEP_SPEEDUP_MIN, MAX_MONITOR_RATE_HZ, MIN_MONITOR_RATE_HZ,
};

/// Why a config was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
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
    #[error("{file}: [{table}]: {source}")]
    Library {
        file: PathBuf,
        table: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("--set {arg}: {reason}")]
    Set { arg: String, reason: String },
}

/// The longest piece of user input an error message echoes (bytes); longer input is cut at a
/// character boundary and marked with an ellipsis and its full length, so a 1 MB `--set`
/// value or key cannot flood the terminal.
pub const MAX_ECHO_BYTES: usize = 120;

/// The longest reason a key's error gives (bytes): a serde message quoting a value (an
/// unknown variant, a wrong type) echoes it, bounded by this.
pub const MAX_REASON_BYTES: usize = 600;

/// `text` as an error message may echo it: whole up to [`MAX_ECHO_BYTES`], else its head,
/// an ellipsis and its length (`aaaa... (1048576 bytes)`).
pub fn bounded_echo(text: &str) -> String {
    bounded_to(text, MAX_ECHO_BYTES)
}

/// As [`bounded_echo`], up to `max` bytes of `text`, its control characters escaped (a
/// newline as `\n`, ESC as `\u{1b}`): echoed input is one line and never drives a terminal.
pub fn bounded_to(text: &str, max: usize) -> String {
    if text.len() <= max {
        return escape_controls(text, true);
    }
    let mut cut = max;
    while !text.is_char_boundary(cut) {
        cut -= 1;
    }
    format!(
        "{}... ({} bytes)",
        escape_controls(&text[..cut], true),
        text.len()
    )
}

/// `text` with its control characters escaped (`\u{1b}`, `\t`), so that a message holding
/// someone's input cannot move the cursor, retitle or clear a terminal, or forge a log line.
/// `newlines`: escape `\n` too (an echo of input); else kept (a message's own lines).
pub fn escape_controls(text: &str, newlines: bool) -> String {
    if !text
        .chars()
        .any(|c| c.is_control() && (newlines || c != '\n'))
    {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if c.is_control() && (newlines || c != '\n') {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// `[process]`: what the launcher derives for a process from the whole launch config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessTable {
    /// Bus frames (= FSW cycles) per second: the launch file's `fsw.rate_hz`.
    pub frame_rate_hz: f64,
}

/// The tables every process reads: what the run is and how its loops are paced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessTables {
    pub process: ProcessTable,
    pub run: RunConfig,
    pub timing: TimingConfig,
    pub ros2: Ros2Config,
    pub cores: CoresConfig,
}

impl ProcessTables {
    /// The length of one frame (s).
    pub fn frame_dt_s(&self) -> f64 {
        1.0 / self.process.frame_rate_hz
    }

    /// Every range check of the process tables, the ones across tables included.
    pub fn check(&self) -> Result<(), CheckError> {
        // The launch file's `fsw.rate_hz` has the FSW's own, tighter range; this bound only
        // keeps a hand-written process file's frame length finite and positive.
        in_range(
            "process.frame_rate_hz",
            self.process.frame_rate_hz,
            1.0,
            10_000.0,
            "Hz",
        )?;
        self.run.check()?;
        self.timing.check()?;
        self.ros2.check()?;
        self.cores.check()?;
        // The FSW's lead before the plant's frame must leave it the rest of its frame.
        let half_frame_us = self.frame_dt_s() * 1e6 / 2.0;
        in_range(
            "timing.fsw_lead_us",
            self.timing.fsw_lead_us,
            0.0,
            half_frame_us.min(5000.0),
            "us (at most half a frame)",
        )?;
        // A paced lockstep frame must be well inside the lockstep watchdog's frame, or every
        // paced gap between two frames would count as a silent peer.
        if self.run.lockstep_speedup_max != 0.0 {
            let timeout_ms = self.run.lockstep_frame_timeout_ms;
            let min = (2.0 * self.frame_dt_s() * 1e3 / timeout_ms).max(LOCKSTEP_SPEEDUP_MIN);
            in_range(
                "run.lockstep_speedup_max",
                self.run.lockstep_speedup_max,
                min,
                LOCKSTEP_SPEEDUP_MAX,
                &format!(
                    "x real time (a paced frame at most half of run.lockstep_frame_timeout_ms = {timeout_ms} ms), or 0 (unpaced)"
                ),
            )?;
        }
        Ok(())
    }
}

/// The resolved config file of one process: the process tables and its library's table
/// `own`, named `table` in the file (`fsw` or `plant`).
#[derive(Debug, Clone)]
pub struct ProcessConfig<S> {
    pub tables: ProcessTables,
    pub table: &'static str,
    pub own: S,
}

impl<S: Serialize + DeserializeOwned + Default> ProcessConfig<S> {
    /// Reads and checks `file` (written by the launcher, or by hand for a process started
    /// alone); `check` is the library's own range check of its table `table`.
    pub fn load<E: std::error::Error + Send + Sync + 'static>(
        file: &Path,
        table: &'static str,
        check: impl Fn(&S) -> Result<(), E>,
    ) -> Result<Self, ConfigError> {
        let text = zulu_msgs::input_file::read_text(file).map_err(|source| ConfigError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Self::parse(&text, file, table, check)
    }

    /// As [`Self::load`], from text; `file` only names the source in messages.
    pub fn parse<E: std::error::Error + Send + Sync + 'static>(
        text: &str,
        file: &Path,
        table: &'static str,
        check: impl Fn(&S) -> Result<(), E>,
    ) -> Result<Self, ConfigError> {
        let doc = parse_toml(text, file)?;
        refuse_unknown_tables(
            &doc,
            file,
            &["process", "run", "timing", "ros2", "cores", table],
        )?;
        let none = BTreeSet::new();
        let get = |name: &str| doc.get(name).cloned();
        let Some(process) = get("process") else {
            return Err(ConfigError::Key {
                file: file.to_path_buf(),
                key: "process".into(),
                origin: "",
                reason: "missing: a process config has a [process] table (frame_rate_hz)".into(),
            });
        };
        let tables = ProcessTables {
            process: ProcessTable::deserialize(process).map_err(|e| ConfigError::Key {
                file: file.to_path_buf(),
                key: "process".into(),
                origin: "",
                reason: e.to_string().trim().replace('\n', " "),
            })?,
            run: section(file, "run", get("run"), &none)?,
            timing: section(file, "timing", get("timing"), &none)?,
            ros2: section(file, "ros2", get("ros2"), &none)?,
            cores: section(file, "cores", get("cores"), &none)?,
        };
        let own: S = section(file, table, get(table), &none)?;
        tables.check().map_err(|err| ConfigError::Range {
            file: file.to_path_buf(),
            err,
        })?;
        check(&own).map_err(|e| ConfigError::Library {
            file: file.to_path_buf(),
            table,
            source: Box::new(e),
        })?;
        Ok(Self { tables, table, own })
    }
}

impl<S: Serialize> ProcessConfig<S> {
    /// The file as TOML, every key resolved.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        let mut doc = toml::Table::try_from(&self.tables)?;
        doc.insert(self.table.to_string(), toml::Value::try_from(&self.own)?);
        toml::to_string(&doc)
    }
}

/// Parses config text as one TOML table. A syntax error names the line and column and says
/// what the parser expected, echoing at most [`MAX_ECHO_BYTES`] of the text: the toml
/// crate's own message quotes the whole offending line, which may be megabytes long.
pub fn parse_toml(text: &str, file: &Path) -> Result<toml::Table, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Syntax {
        file: file.to_path_buf(),
        reason: syntax_reason(text, &e),
    })
}

/// `line L, column C: <what the parser says>`, bounded (see [`parse_toml`]).
fn syntax_reason(text: &str, e: &toml::de::Error) -> String {
    let what = bounded_echo(e.message().trim());
    let Some(span) = e.span() else {
        return what;
    };
    let at = span.start.min(text.len());
    let mut cut = at;
    while !text.is_char_boundary(cut) {
        cut -= 1;
    }
    let before = &text[..cut];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!("line {line}, column {column}: {what}")
}

/// Refuses a table not named in `allowed`.
pub fn refuse_unknown_tables(
    table: &toml::Table,
    file: &Path,
    allowed: &[&str],
) -> Result<(), ConfigError> {
    match table.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(key) => Err(ConfigError::UnknownTable {
            file: file.to_path_buf(),
            table: bounded_echo(key),
            allowed: allowed.join(", "),
        }),
        None => Ok(()),
    }
}

/// Deserialises table `name`; on failure finds the key at fault, down to the innermost
/// nested key (`fsw.limits.gyro_max_rad_s`), by trying each key alone on top of the defaults,
/// so a type error names its full dotted key and an unknown key the known one it is closest to
/// ("did you mean `duration_s`?"). `set_keys`: the keys given by `--set`, named as such.
pub fn section<T: Serialize + DeserializeOwned + Default>(
    file: &Path,
    name: &str,
    value: Option<toml::Value>,
    set_keys: &BTreeSet<String>,
) -> Result<T, ConfigError> {
    let Some(value) = value else {
        return Ok(T::default());
    };
    // The key and the reason may quote the input (an unknown key, a string value): bounded.
    let key_err = |key: String, reason: String| ConfigError::Key {
        file: file.to_path_buf(),
        origin: if set_keys.contains(&key) {
            " (from --set)"
        } else {
            ""
        },
        key: bounded_echo(&key),
        reason: bounded_to(&reason, MAX_REASON_BYTES),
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
            let fails = |t: toml::Table| T::deserialize(toml::Value::Table(t)).err();
            let (path, err) =
                fault(&defaults, &table, &mut Vec::new(), &fails).unwrap_or((Vec::new(), whole));
            let key = std::iter::once(name.to_string())
                .chain(path)
                .collect::<Vec<_>>()
                .join(".");
            Err(key_err(key, explain(&err.to_string())))
        }
    }
}

/// The innermost key of `given` (a table at `path` inside the defaults `root`) that fails
/// alone on top of the defaults, and its error.
fn fault<E>(
    root: &toml::Table,
    given: &toml::Table,
    path: &mut Vec<String>,
    fails: &impl Fn(toml::Table) -> Option<E>,
) -> Option<(Vec<String>, E)> {
    for (key, v) in given {
        path.push(key.clone());
        let mut alone = root.clone();
        set_at(&mut alone, path, v.clone());
        if let Some(e) = fails(alone) {
            // A nested table: the fault is deeper when one of its own keys fails alone.
            if let toml::Value::Table(inner) = v {
                if get_at(root, path).is_some_and(toml::Value::is_table) {
                    if let Some(deeper) = fault(root, inner, path, fails) {
                        return Some(deeper);
                    }
                }
            }
            return Some((path.clone(), e));
        }
        path.pop();
    }
    None
}

fn get_at<'a>(t: &'a toml::Table, path: &[String]) -> Option<&'a toml::Value> {
    let (last, parents) = path.split_last()?;
    let mut cur = t;
    for p in parents {
        cur = cur.get(p)?.as_table()?;
    }
    cur.get(last)
}

/// Puts `v` at `path` in `t`, replacing what is there (the parents exist in the defaults;
/// a missing parent is made).
fn set_at(t: &mut toml::Table, path: &[String], v: toml::Value) {
    let Some((last, parents)) = path.split_last() else {
        return;
    };
    let mut cur = t;
    for p in parents {
        let entry = cur
            .entry(p.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        let toml::Value::Table(next) = entry else {
            return;
        };
        cur = next;
    }
    cur.insert(last.clone(), v);
}

/// A serde error on one line, with "did you mean" for an unknown key: serde names the key
/// given and the ones expected (`unknown field `durations_s`, expected one of `mode`, ...`).
fn explain(serde_msg: &str) -> String {
    let msg = serde_msg.trim().replace('\n', " ");
    let ticked = |s: &str| -> Vec<String> {
        s.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    let Some(rest) = msg.strip_prefix("unknown field ") else {
        return msg;
    };
    let names = ticked(rest);
    let Some((given, expected)) = names.split_first() else {
        return msg;
    };
    match expected
        .iter()
        .map(|k| (edit_distance(given, k), k))
        .min_by_key(|(d, _)| *d)
    {
        Some((d, k)) if d <= given.len().max(k.len()) / 2 => {
            format!("{msg}; did you mean `{k}`?")
        }
        _ => msg,
    }
}

/// Levenshtein distance of two keys (short ASCII words: the quadratic row is fine).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diag + usize::from(ca != *cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Default, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Inner {
        gyro_max_rad_s: f64,
    }

    #[derive(Debug, Default, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Outer {
        duration_s: f64,
        limits: Inner,
    }

    fn err(text: &str) -> String {
        let t: toml::Table = toml::from_str(text).unwrap();
        section::<Outer>(
            Path::new("x.toml"),
            "fsw",
            Some(toml::Value::Table(t)),
            &BTreeSet::new(),
        )
        .unwrap_err()
        .to_string()
    }

    #[test]
    fn a_nested_key_is_named_by_its_full_dotted_path() {
        let e = err("[limits]\ngyro_max_rad_s = \"fast\"\n");
        assert!(e.contains("`fsw.limits.gyro_max_rad_s`"), "{e}");
        let e = err("[limits]\ngyro_max = 1.0\n");
        assert!(e.contains("`fsw.limits.gyro_max`"), "{e}");
        assert!(e.contains("did you mean `gyro_max_rad_s`?"), "{e}");
    }

    #[test]
    fn an_unknown_key_gets_the_nearest_known_one_and_nonsense_gets_none() {
        let e = err("durations_s = 1.0\n");
        assert!(
            e.contains("`fsw.durations_s`") && e.contains("did you mean `duration_s`?"),
            "{e}"
        );
        let e = err("zzzzzzzzzzzzzzzz = 1.0\n");
        assert!(
            e.contains("unknown field") && !e.contains("did you mean"),
            "{e}"
        );
    }

    #[test]
    fn edit_distance_counts_single_edits() {
        assert_eq!(edit_distance("duration_s", "duration_s"), 0);
        assert_eq!(edit_distance("duraton_s", "duration_s"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
