//! A campaign spec (`zulu campaign SPEC.toml`): a base launch config, a number of flights, a
//! master seed, and per dispersed key a distribution. Every key is documented in
//! `docs/campaigns.md`; a spec is refused, naming the file, the key and what is allowed, like a
//! launch config.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::CampaignError;

/// The most flights one campaign holds: the report keeps every flight's row in memory.
pub const MAX_FLIGHTS: u64 = 1_000_000;
/// The most dispersed keys of one spec.
pub const MAX_DISPERSIONS: usize = 256;
/// The most values of a `choice` or `list` distribution.
pub const MAX_VALUES: usize = 10_000;

/// The spec file as written.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// The launch config every flight starts from; relative to the spec's directory.
    pub base: PathBuf,
    /// Flights of the whole campaign (`--flights` overrides); flight i is the same flight
    /// whatever the count.
    pub flights: u64,
    /// Every flight's draws derive from (master_seed, flight index, key) only.
    pub master_seed: u64,
    /// Flights in flight at once; 0: one per CPU.
    #[serde(default)]
    pub concurrency: u32,
    /// Wall-clock seconds a flight may take before it is stopped and recorded `timeout`.
    #[serde(default = "default_flight_timeout_s")]
    pub flight_timeout_s: f64,
    /// What the campaign must show to pass (exit 0).
    #[serde(default)]
    pub criteria: Criteria,
    /// The dispersed keys, drawn in this order.
    #[serde(default, rename = "disperse")]
    pub dispersions: Vec<Dispersion>,
}

fn default_flight_timeout_s() -> f64 {
    300.0
}

/// The campaign's pass criteria; each is checked when set.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Criteria {
    /// Least fraction of the flights whose outcome is `orbit` (0 ..= 1).
    pub orbit_rate_min: Option<f64>,
    /// Most flights whose outcome is `loss_of_control`.
    pub loss_of_control_max: Option<u64>,
    /// Most flights that did not run to an outcome (aborted, timed out, refused).
    #[serde(default)]
    pub failed_runs_max: u64,
}

/// One dispersed key and its distribution. `key` is a launch-config key as `--set` takes it,
/// with `[i]` for an element of an array (`plant.dispersions.thrust_scale[0]`,
/// `plant.dispersions.cg_offset_ft[2][1]`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
pub enum Dispersion {
    /// Normal N(mean, sd), clipped to [min, max] when given (a draw beyond is set to the bound).
    Normal {
        key: String,
        mean: f64,
        sd: f64,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// Uniform on [min, max).
    Uniform { key: String, min: f64, max: f64 },
    /// One of `values` (any TOML values of the key's type), equally likely or by `weights`.
    Choice {
        key: String,
        values: Vec<toml::Value>,
        weights: Option<Vec<f64>>,
    },
    /// A fixed list: flight i takes `values[i % len]` (a sweep).
    List {
        key: String,
        values: Vec<toml::Value>,
    },
    /// A generator seed of the flight's own: an integer in 0 ..= 2^63 - 1.
    Seed { key: String },
}

impl Dispersion {
    pub fn key(&self) -> &str {
        match self {
            Self::Normal { key, .. }
            | Self::Uniform { key, .. }
            | Self::Choice { key, .. }
            | Self::List { key, .. }
            | Self::Seed { key } => key,
        }
    }

    /// Whether the draws are floats (a key holding an integer cannot take them).
    pub fn draws_floats(&self) -> bool {
        matches!(self, Self::Normal { .. } | Self::Uniform { .. })
    }
}

/// One step of a dispersed key's path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeyPart {
    Name(String),
    Index(usize),
}

/// `plant.dispersions.cg_offset_ft[2][1]` as its parts; `None` when it is not
/// TABLE.KEY[.KEY...] with optional `[index]` suffixes on the last names.
pub fn parse_key(key: &str) -> Option<Vec<KeyPart>> {
    let mut parts = Vec::new();
    for seg in key.split('.') {
        let (name, mut rest) = seg.split_at(seg.find('[').unwrap_or(seg.len()));
        let name_ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !name_ok {
            return None;
        }
        parts.push(KeyPart::Name(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let idx = rest.strip_prefix('[')?.get(..close - 1)?;
            if idx.is_empty() || !idx.chars().all(|c| c.is_ascii_digit()) || idx.len() > 6 {
                return None;
            }
            parts.push(KeyPart::Index(idx.parse().ok()?));
            rest = &rest[close + 1..];
        }
    }
    let names = parts
        .iter()
        .filter(|p| matches!(p, KeyPart::Name(_)))
        .count();
    (names >= 2).then_some(parts)
}

impl CampaignSpec {
    /// Reads and checks `file`; `flights` overrides the spec's count.
    pub fn load(file: &Path, flights: Option<u64>) -> Result<(Self, String), CampaignError> {
        let text =
            zulu_msgs::input_file::read_text(file).map_err(|source| CampaignError::SpecRead {
                file: file.to_path_buf(),
                source,
            })?;
        let mut spec: Self = toml::from_str(&text).map_err(|e| CampaignError::SpecParse {
            file: file.to_path_buf(),
            message: e.to_string(),
        })?;
        if let Some(n) = flights {
            spec.flights = n;
        }
        spec.check(file)?;
        Ok((spec, text))
    }

    /// The base launch config's path, relative ones taken from the spec's directory.
    pub fn base_path(&self, spec_file: &Path) -> PathBuf {
        if self.base.is_absolute() {
            self.base.clone()
        } else {
            spec_file.parent().unwrap_or(Path::new("")).join(&self.base)
        }
    }

    fn check(&self, file: &Path) -> Result<(), CampaignError> {
        let refuse = |key: String, allowed: &str, value: String| CampaignError::SpecRange {
            file: file.to_path_buf(),
            key,
            value,
            allowed: allowed.to_string(),
        };
        if !(1..=MAX_FLIGHTS).contains(&self.flights) {
            return Err(refuse(
                "flights".into(),
                "1 ..= 1000000",
                self.flights.to_string(),
            ));
        }
        if self.master_seed > i64::MAX as u64 {
            return Err(refuse(
                "master_seed".into(),
                "0 ..= 9223372036854775807",
                self.master_seed.to_string(),
            ));
        }
        if self.concurrency > 256 {
            return Err(refuse(
                "concurrency".into(),
                "0 (one flight per CPU) ..= 256",
                self.concurrency.to_string(),
            ));
        }
        if !(self.flight_timeout_s.is_finite() && (1.0..=86_400.0).contains(&self.flight_timeout_s))
        {
            return Err(refuse(
                "flight_timeout_s".into(),
                "1 ..= 86400 s",
                self.flight_timeout_s.to_string(),
            ));
        }
        if let Some(r) = self.criteria.orbit_rate_min {
            if !(0.0..=1.0).contains(&r) {
                return Err(refuse(
                    "criteria.orbit_rate_min".into(),
                    "0 ..= 1 (a fraction of the flights)",
                    r.to_string(),
                ));
            }
        }
        if self.dispersions.len() > MAX_DISPERSIONS {
            return Err(refuse(
                "disperse".into(),
                "at most 256 dispersed keys",
                format!("{} entries", self.dispersions.len()),
            ));
        }
        for (n, d) in self.dispersions.iter().enumerate() {
            let at = |field: &str| format!("disperse[{n}].{field} (key `{}`)", d.key());
            if parse_key(d.key()).is_none() {
                return Err(refuse(
                    format!("disperse[{n}].key"),
                    "TABLE.KEY as --set takes it, with [index] for an array element, \
                     e.g. plant.dispersions.thrust_scale[0]",
                    format!("{:?}", d.key()),
                ));
            }
            if self.dispersions[..n].iter().any(|e| e.key() == d.key()) {
                return Err(refuse(
                    format!("disperse[{n}].key"),
                    "each key dispersed once",
                    format!("{:?} (again)", d.key()),
                ));
            }
            let finite = |v: f64| v.is_finite() && v.abs() <= 1e12;
            match d {
                Dispersion::Normal {
                    mean, sd, min, max, ..
                } => {
                    if !finite(*mean) {
                        return Err(refuse(at("mean"), "finite, |x| <= 1e12", mean.to_string()));
                    }
                    if !(finite(*sd) && *sd >= 0.0) {
                        return Err(refuse(at("sd"), "0 ..= 1e12", sd.to_string()));
                    }
                    for (name, b) in [("min", min), ("max", max)] {
                        if let Some(b) = b.filter(|b| !finite(*b)) {
                            return Err(refuse(at(name), "finite, |x| <= 1e12", b.to_string()));
                        }
                    }
                    if let (Some(lo), Some(hi)) = (min, max) {
                        if lo > hi {
                            return Err(refuse(at("min"), "min <= max", format!("{lo} > {hi}")));
                        }
                    }
                }
                Dispersion::Uniform { min, max, .. } => {
                    if !(finite(*min) && finite(*max) && min < max) {
                        return Err(refuse(
                            at("min"),
                            "finite min < max, |x| <= 1e12",
                            format!("[{min}, {max})"),
                        ));
                    }
                }
                Dispersion::Choice {
                    values, weights, ..
                } => {
                    check_values(values)
                        .map_err(|a| refuse(at("values"), a, values.len().to_string()))?;
                    if let Some(w) = weights {
                        let ok = w.len() == values.len()
                            && w.iter().all(|x| x.is_finite() && *x >= 0.0)
                            && w.iter().sum::<f64>() > 0.0;
                        if !ok {
                            return Err(refuse(
                                at("weights"),
                                "one finite weight >= 0 per value, not all zero",
                                format!("{w:?}"),
                            ));
                        }
                    }
                }
                Dispersion::List { values, .. } => {
                    check_values(values)
                        .map_err(|a| refuse(at("values"), a, values.len().to_string()))?;
                }
                Dispersion::Seed { .. } => {}
            }
        }
        Ok(())
    }
}

fn check_values(values: &[toml::Value]) -> Result<(), &'static str> {
    if values.is_empty() || values.len() > MAX_VALUES {
        return Err("1 ..= 10000 values");
    }
    let finite = |v: &toml::Value| !matches!(v, toml::Value::Float(f) if !f.is_finite());
    if !values.iter().all(finite) {
        return Err("finite values (no nan or inf)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_to_names_and_indices_and_nonsense_is_none() {
        use KeyPart::{Index, Name};
        let n = |s: &str| Name(s.to_string());
        assert_eq!(
            parse_key("plant.dispersions.cg_offset_ft[2][1]"),
            Some(vec![
                n("plant"),
                n("dispersions"),
                n("cg_offset_ft"),
                Index(2),
                Index(1)
            ])
        );
        assert_eq!(
            parse_key("run.duration_s"),
            Some(vec![n("run"), n("duration_s")])
        );
        for bad in [
            "",
            "run",
            "run.",
            ".x",
            "a..b",
            "a.b[",
            "a.b[]",
            "a.b[x]",
            "a.b]",
            "a.b[1]x",
            "a.b c",
            "a.b[-1]",
            "a.b[1234567]",
            "a[0]",
        ] {
            assert_eq!(parse_key(bad), None, "{bad:?}");
        }
    }

    fn spec(text: &str) -> Result<CampaignSpec, CampaignError> {
        let dir = std::env::temp_dir().join(format!("zulu_spec_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let f = dir.join(format!("s{n}.toml"));
        std::fs::write(&f, text).unwrap();
        CampaignSpec::load(&f, None).map(|(s, _)| s)
    }

    const HEAD: &str = "base = \"b.toml\"\nflights = 10\nmaster_seed = 7\n";

    #[test]
    fn a_spec_with_every_distribution_loads() {
        let s = spec(&format!(
            "{HEAD}[[disperse]]\nkey = \"plant.dispersions.thrust_scale[0]\"\ndist = \"normal\"\nmean = 1.0\nsd = 0.01\nmin = 0.97\nmax = 1.03\n\
             [[disperse]]\nkey = \"plant.dispersions.aero_scale[4]\"\ndist = \"uniform\"\nmin = 0.8\nmax = 1.2\n\
             [[disperse]]\nkey = \"run.transport\"\ndist = \"choice\"\nvalues = [\"iceoryx2\"]\n\
             [[disperse]]\nkey = \"fsw.heading_change_deg\"\ndist = \"list\"\nvalues = [-2.0, 2.0]\n\
             [[disperse]]\nkey = \"plant.wind.turbulence.seed\"\ndist = \"seed\"\n"
        ))
        .unwrap();
        assert_eq!(s.dispersions.len(), 5);
        assert_eq!(s.flight_timeout_s, 300.0);
    }

    #[test]
    fn a_bad_spec_is_refused_naming_the_key_and_what_is_allowed() {
        let cases = [
            ("base = \"b.toml\"\nflights = 0\nmaster_seed = 7\n", "`flights`"),
            (
                "base = \"b.toml\"\nflights = 1\nmaster_seed = 7\nextra = 1\n",
                "unknown field `extra`",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"normal\"\nmean = 1.0\nsd = -1.0\n"),
                "disperse[0].sd",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"uniform\"\nmin = 2.0\nmax = 1.0\n"),
                "disperse[0].min",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"gauss\"\n"),
                "unknown variant `gauss`",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"seed\"\nmean = 1.0\n"),
                "unknown field `mean`",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a\"\ndist = \"seed\"\n"),
                "disperse[0].key",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"seed\"\n[[disperse]]\nkey = \"a.b\"\ndist = \"seed\"\n"),
                "each key dispersed once",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"choice\"\nvalues = []\n"),
                "disperse[0].values",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"choice\"\nvalues = [1.0, 2.0]\nweights = [1.0]\n"),
                "disperse[0].weights",
            ),
            (
                &format!("{HEAD}[[disperse]]\nkey = \"a.b\"\ndist = \"list\"\nvalues = [nan]\n"),
                "finite values",
            ),
            (
                &format!("{HEAD}[criteria]\norbit_rate_min = 1.5\n"),
                "criteria.orbit_rate_min",
            ),
            (
                &format!("{HEAD}flight_timeout_s = 0.0\n"),
                "flight_timeout_s",
            ),
        ];
        for (text, want) in cases {
            let e = spec(text).unwrap_err().to_string();
            assert!(e.contains(want), "{text}\n=> {e}\nwanted {want}");
            assert!(e.contains(".toml"), "names the file: {e}");
        }
    }
}
