//! The campaign's flights, drawn before any flies: flight i's config is the base config
//! (every key resolved) with each dispersed key set to its draw for i. The draws of key K for
//! flight i come from a ChaCha8 generator keyed by (master seed, FNV-1a-64 of K) on stream i,
//! so they depend on (master seed, i, K) only: not on the flight count, the shard, the order
//! in which flights run, or the other keys of the spec.

use std::path::{Path, PathBuf};

use rand::{Rng, RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use super::spec::{parse_key, CampaignSpec, Dispersion, KeyPart};
use crate::config::{FswSection, LaunchConfig, Mode, Section, Transport};
use crate::error::CampaignError;

/// One planned flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightPlan {
    pub index: u64,
    /// (key, drawn value) in spec order.
    pub inputs: Vec<(String, toml::Value)>,
    /// The flight's launch config, every key resolved: what `zulu fly` flies (and re-flies).
    pub config_text: String,
}

/// What a whole campaign flies.
#[derive(Debug, Clone)]
pub struct Plan {
    pub spec: CampaignSpec,
    /// The spec file's text as read (kept with the outputs: a resumed or merged campaign
    /// must be the same campaign).
    pub spec_text: String,
    /// The base config resolved (`config.toml` of a flight with no dispersion).
    pub base_text: String,
    pub flights: Vec<FlightPlan>,
    /// Flights at once.
    pub concurrency: usize,
    /// Why the concurrency is what it is, when the base config forced it.
    pub concurrency_note: Option<String>,
}

/// `--shard I/N`: flights whose index modulo N is I (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// `I/N` with 0 <= I < N <= 1,000,000.
    pub fn parse(text: &str) -> Result<Self, CampaignError> {
        let bad = || CampaignError::Shard {
            arg: text.chars().take(40).collect(),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<u64>().map_err(|_| bad())?,
            n.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if count == 0 || count > super::spec::MAX_FLIGHTS || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    pub fn holds(&self, flight: u64) -> bool {
        flight % self.count == self.index
    }
}

/// 64-bit FNV-1a: a stable hash of a key name (the generator's key must not change between
/// builds or platforms, so not `std`'s hasher).
fn fnv1a64(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The generator of `key`'s draws for `flight`.
pub fn generator(master_seed: u64, key: &str, flight: u64) -> rand::rngs::ChaCha8Rng {
    let mut seed = [0u8; 32];
    seed[..8].copy_from_slice(&master_seed.to_le_bytes());
    seed[8..16].copy_from_slice(&fnv1a64(key).to_le_bytes());
    let mut rng = rand::rngs::ChaCha8Rng::from_seed(seed);
    rng.set_stream(flight);
    rng
}

/// `d`'s value for `flight`.
pub fn draw(d: &Dispersion, master_seed: u64, flight: u64) -> toml::Value {
    let mut rng = generator(master_seed, d.key(), flight);
    match d {
        Dispersion::Normal {
            mean, sd, min, max, ..
        } => {
            // Box-Muller on two uniforms in (0, 1]: one standard normal a flight and key.
            let u1 = 1.0 - rng.random::<f64>();
            let u2 = rng.random::<f64>();
            let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            let mut x = mean + sd * z;
            if let Some(lo) = min {
                x = x.max(*lo);
            }
            if let Some(hi) = max {
                x = x.min(*hi);
            }
            toml::Value::Float(x)
        }
        Dispersion::Uniform { min, max, .. } => {
            toml::Value::Float(min + (max - min) * rng.random::<f64>())
        }
        Dispersion::Choice {
            values, weights, ..
        } => {
            let pick = match weights {
                None => rng.random_range(0..values.len()),
                Some(w) => {
                    let total: f64 = w.iter().sum();
                    let mut u = rng.random::<f64>() * total;
                    let mut pick = values.len() - 1;
                    for (i, wi) in w.iter().enumerate() {
                        if u < *wi {
                            pick = i;
                            break;
                        }
                        u -= wi;
                    }
                    pick
                }
            };
            values[pick].clone()
        }
        Dispersion::List { values, .. } => values[(flight % values.len() as u64) as usize].clone(),
        Dispersion::Seed { .. } => toml::Value::Integer((rng.next_u64() >> 1) as i64),
    }
}

/// Sets `key` (parsed) in `table` to `value`. The tables and array elements on the way must
/// exist (the base is resolved: every key is there); a missing last key of a table is
/// added (an unset optional key), and the launch config's own checks then judge it.
fn set_value(
    table: &mut toml::Table,
    parts: &[KeyPart],
    value: toml::Value,
) -> Result<Option<toml::Value>, String> {
    let (last, path) = parts.split_last().ok_or("empty key")?;
    let mut cur: &mut toml::Value = match &path[0] {
        KeyPart::Name(n) => table
            .get_mut(n)
            .ok_or_else(|| format!("the config has no table `{n}`"))?,
        KeyPart::Index(_) => return Err("a key starts with a table name".into()),
    };
    let mut walked = match &path[0] {
        KeyPart::Name(n) => n.clone(),
        KeyPart::Index(_) => unreachable!(),
    };
    for part in &path[1..] {
        cur = match part {
            KeyPart::Name(n) => {
                walked.push('.');
                walked.push_str(n);
                cur.as_table_mut()
                    .ok_or_else(|| format!("`{walked}` is not inside a table"))?
                    .get_mut(n)
                    .ok_or_else(|| format!("the config has no key `{walked}`"))?
            }
            KeyPart::Index(i) => {
                let arr = cur
                    .as_array_mut()
                    .ok_or_else(|| format!("`{walked}` is not an array"))?;
                let len = arr.len();
                walked.push_str(&format!("[{i}]"));
                arr.get_mut(*i)
                    .ok_or_else(|| format!("`{walked}`: the array has {len} elements"))?
            }
        };
    }
    match last {
        KeyPart::Name(n) => {
            let t = cur
                .as_table_mut()
                .ok_or_else(|| format!("`{walked}` is not a table"))?;
            Ok(t.insert(n.clone(), value))
        }
        KeyPart::Index(i) => {
            let arr = cur
                .as_array_mut()
                .ok_or_else(|| format!("`{walked}` is not an array"))?;
            let len = arr.len();
            let slot = arr
                .get_mut(*i)
                .ok_or_else(|| format!("`{walked}[{i}]`: the array has {len} elements"))?;
            Ok(Some(std::mem::replace(slot, value)))
        }
    }
}

/// The base config resolved (every key), as TOML text.
pub fn resolve_base<F: FswSection, P: Section>(base: &Path) -> Result<String, CampaignError> {
    let cfg =
        LaunchConfig::<F, P>::load(base, &[]).map_err(|e| CampaignError::Base(Box::new(e)))?;
    Ok(cfg.to_toml())
}

/// The name of flight `index`'s directory under `flights/`.
pub fn flight_dir_name(index: u64) -> String {
    format!("{index:06}")
}

impl Plan {
    /// Draws every flight of `spec` (the whole campaign; `shard` only picks which fly here)
    /// and checks each flight's config as `zulu fly` would, so that a draw out of a key's range
    /// refuses the campaign before anything flies.
    pub fn make<F: FswSection, P: Section>(
        spec: CampaignSpec,
        spec_file: &Path,
        spec_text: String,
        shard: Shard,
    ) -> Result<Self, CampaignError> {
        let base_path = spec.base_path(spec_file);
        let base_text = resolve_base::<F, P>(&base_path)?;
        let mut base: toml::Table =
            toml::from_str(&base_text).map_err(CampaignError::BaseReparse)?;
        // Every flight gets a prefix of its own: concurrent flights never share shared memory.
        if let Some(run) = base.get_mut("run").and_then(toml::Value::as_table_mut) {
            run.insert("prefix".into(), toml::Value::String(String::new()));
        }
        let parts: Vec<Vec<KeyPart>> = spec
            .dispersions
            .iter()
            .map(|d| parse_key(d.key()).expect("checked by CampaignSpec::check"))
            .collect();
        // The key's base value decides what a draw may be: floats go to float keys only.
        for (n, (d, p)) in spec.dispersions.iter().zip(&parts).enumerate() {
            let mut probe = base.clone();
            let old = set_value(&mut probe, p, toml::Value::Boolean(false)).map_err(|reason| {
                CampaignError::SpecKey {
                    file: spec_file.to_path_buf(),
                    at: format!("disperse[{n}].key"),
                    key: d.key().to_string(),
                    reason,
                }
            })?;
            let wrong = match (&old, d) {
                (Some(toml::Value::Integer(_)), d) if d.draws_floats() => {
                    Some("the key holds an integer; a normal or uniform draw is a float: use choice or list")
                }
                (Some(toml::Value::Float(_)), Dispersion::Seed { .. }) => {
                    Some("the key holds a float; a seed is an integer")
                }
                (Some(toml::Value::String(_) | toml::Value::Boolean(_)), d) if d.draws_floats() => {
                    Some("the key does not hold a number")
                }
                (Some(toml::Value::Array(_) | toml::Value::Table(_)), d) if !matches!(d, Dispersion::Choice { .. } | Dispersion::List { .. }) => {
                    Some("the key holds an array or table: disperse one element (`key[i]`) or use choice or list")
                }
                _ => None,
            };
            // A key the resolved base lacks is an unset optional key or no key at all: the
            // config's own checks tell which, on a probe with the first flight's draw.
            if old.is_none() {
                let mut probe = base.clone();
                let _ = set_value(&mut probe, p, draw(d, spec.master_seed, 0));
                let text = toml::to_string(&probe).unwrap_or_default();
                if let Err(e) = LaunchConfig::<F, P>::parse(&text, spec_file, &[]) {
                    if !matches!(e, crate::config::ConfigError::Range { .. }) {
                        return Err(CampaignError::SpecKey {
                            file: spec_file.to_path_buf(),
                            at: format!("disperse[{n}].key"),
                            key: d.key().to_string(),
                            reason: format!("not a key of the launch config: {e}"),
                        });
                    }
                }
            }
            if let Some(reason) = wrong {
                return Err(CampaignError::SpecKey {
                    file: spec_file.to_path_buf(),
                    at: format!("disperse[{n}].key"),
                    key: d.key().to_string(),
                    reason: reason.to_string(),
                });
            }
        }
        let flights_dir = PathBuf::from("flights");
        let mut flights = Vec::new();
        let (mut any_realtime, mut any_ros2) = (false, false);
        for index in (0..spec.flights).filter(|i| shard.holds(*i)) {
            let mut table = base.clone();
            let mut inputs = Vec::with_capacity(spec.dispersions.len());
            for (d, p) in spec.dispersions.iter().zip(&parts) {
                let v = draw(d, spec.master_seed, index);
                // The probe above walked the same path in the same base: this cannot fail,
                // and would be named as the probe's error if it did.
                set_value(&mut table, p, v.clone()).map_err(|reason| CampaignError::SpecKey {
                    file: spec_file.to_path_buf(),
                    at: format!("flight {index}"),
                    key: d.key().to_string(),
                    reason,
                })?;
                inputs.push((d.key().to_string(), v));
            }
            let config_text =
                toml::to_string(&table).map_err(|source| CampaignError::FlightSerialise {
                    flight: index,
                    source,
                })?;
            // Checked as `zulu fly` will read it: a draw out of range is the spec's error.
            let name = flights_dir
                .join(flight_dir_name(index))
                .join(super::exec::FLIGHT_CONFIG);
            let cfg = LaunchConfig::<F, P>::parse(&config_text, &name, &[]).map_err(|source| {
                CampaignError::FlightConfig {
                    flight: index,
                    inputs: inputs
                        .iter()
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    source: Box::new(source),
                }
            })?;
            any_realtime |= cfg.run.mode == Mode::Realtime;
            any_ros2 |= cfg.run.transport == Transport::Ros2
                || cfg.ros2.monitor
                || cfg.ros2.ground_commands;
            flights.push(FlightPlan {
                index,
                inputs,
                config_text,
            });
        }
        let cpus = std::thread::available_parallelism().map_or(1, usize::from);
        // By what the flights fly (a dispersed key may make one real time or put it on ROS 2).
        let (concurrency, concurrency_note) = if any_realtime {
            (
                1,
                Some("real-time flights hold their pinned cores: one at a time".to_string()),
            )
        } else if any_ros2 {
            (
                1,
                Some("flights that join ROS 2 share one DDS domain: one at a time".to_string()),
            )
        } else if spec.concurrency > 0 {
            (spec.concurrency as usize, None)
        } else {
            // One per CPU: a lockstep flight's two loops share its two cores with the other
            // flights' (pinned, nice'd), and its post-processing (record conversion, merge,
            // envelope) overlaps their flying. Measured here (8 dispersed flights, 2 CPUs):
            // 9.1 s one at a time, 6.8 s two at a time (docs/campaigns.md).
            (cpus.max(1), None)
        };
        Ok(Self {
            spec,
            spec_text,
            base_text,
            flights,
            concurrency,
            concurrency_note,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_depend_on_seed_flight_and_key_only() {
        let d = Dispersion::Normal {
            key: "plant.dispersions.thrust_scale[0]".into(),
            mean: 1.0,
            sd: 0.01,
            min: None,
            max: None,
        };
        let a = draw(&d, 7, 3);
        assert_eq!(a, draw(&d, 7, 3));
        assert_ne!(a, draw(&d, 7, 4));
        assert_ne!(a, draw(&d, 8, 3));
        let other = Dispersion::Normal {
            key: "plant.dispersions.thrust_scale[1]".into(),
            mean: 1.0,
            sd: 0.01,
            min: None,
            max: None,
        };
        assert_ne!(a, draw(&other, 7, 3));
    }

    #[test]
    fn normal_draws_have_their_mean_and_sd_and_respect_the_clip() {
        let d = Dispersion::Normal {
            key: "a.b".into(),
            mean: 2.0,
            sd: 0.5,
            min: None,
            max: None,
        };
        let x: Vec<f64> = (0..20_000)
            .map(|i| draw(&d, 1, i).as_float().unwrap())
            .collect();
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt();
        // 20,000 draws: the mean within 4 standard errors, the sd within 3 %.
        assert!((m - 2.0).abs() < 4.0 * 0.5 / (20_000f64).sqrt(), "{m}");
        assert!((sd - 0.5).abs() < 0.015, "{sd}");
        let clipped = Dispersion::Normal {
            key: "a.b".into(),
            mean: 0.0,
            sd: 1.0,
            min: Some(-0.5),
            max: Some(0.5),
        };
        let c: Vec<f64> = (0..2000)
            .map(|i| draw(&clipped, 1, i).as_float().unwrap())
            .collect();
        assert!(c.iter().all(|v| (-0.5..=0.5).contains(v)));
        assert!(
            c.contains(&0.5) && c.contains(&-0.5),
            "the bounds are reached"
        );
    }

    #[test]
    fn uniform_choice_list_and_seed_draw_what_they_say() {
        let u = Dispersion::Uniform {
            key: "a.b".into(),
            min: 0.8,
            max: 1.2,
        };
        let x: Vec<f64> = (0..5000)
            .map(|i| draw(&u, 1, i).as_float().unwrap())
            .collect();
        assert!(x.iter().all(|v| (0.8..1.2).contains(v)));
        let below = x.iter().filter(|v| **v < 1.0).count() as f64 / 5000.0;
        assert!((below - 0.5).abs() < 0.03, "{below}");
        let choice = Dispersion::Choice {
            key: "a.b".into(),
            values: vec![toml::Value::Integer(1), toml::Value::Integer(2)],
            weights: Some(vec![0.0, 1.0]),
        };
        assert!((0..100).all(|i| draw(&choice, 1, i) == toml::Value::Integer(2)));
        let list = Dispersion::List {
            key: "a.b".into(),
            values: vec![toml::Value::Integer(10), toml::Value::Integer(20)],
        };
        assert_eq!(draw(&list, 9, 0), toml::Value::Integer(10));
        assert_eq!(draw(&list, 9, 3), toml::Value::Integer(20));
        let seed = Dispersion::Seed { key: "a.b".into() };
        let s: Vec<i64> = (0..100)
            .map(|i| draw(&seed, 1, i).as_integer().unwrap())
            .collect();
        assert!(s.iter().all(|v| *v >= 0));
        let mut uniq = s.clone();
        uniq.sort();
        uniq.dedup();
        assert_eq!(uniq.len(), s.len());
    }

    #[test]
    fn values_are_set_in_tables_and_arrays_and_missing_paths_are_named() {
        let mut t: toml::Table =
            toml::from_str("[plant.dispersions]\ncg = [[0.0, 0.0], [1.0, 2.0]]\nx = 1.0\n")
                .unwrap();
        let p = parse_key("plant.dispersions.cg[1][0]").unwrap();
        assert_eq!(
            set_value(&mut t, &p, toml::Value::Float(5.0)).unwrap(),
            Some(toml::Value::Float(1.0))
        );
        assert_eq!(t["plant"]["dispersions"]["cg"][1][0].as_float(), Some(5.0));
        let e = set_value(
            &mut t,
            &parse_key("plant.dispersions.cg[2][0]").unwrap(),
            toml::Value::Float(0.0),
        )
        .unwrap_err();
        assert!(
            e.contains("`plant.dispersions.cg[2]`: the array has 2 elements"),
            "{e}"
        );
        let e = set_value(
            &mut t,
            &parse_key("plant.nope.x").unwrap(),
            toml::Value::Float(0.0),
        )
        .unwrap_err();
        assert!(e.contains("no key `plant.nope`"), "{e}");
        let e = set_value(
            &mut t,
            &parse_key("fsw.x").unwrap(),
            toml::Value::Float(0.0),
        )
        .unwrap_err();
        assert!(e.contains("no table `fsw`"), "{e}");
    }

    #[test]
    fn shards_partition_the_flights() {
        let shards: Vec<Shard> = (0..4)
            .map(|i| Shard::parse(&format!("{i}/4")).unwrap())
            .collect();
        for f in 0..100 {
            assert_eq!(shards.iter().filter(|s| s.holds(f)).count(), 1);
        }
        for bad in ["4/4", "1/0", "x/2", "1", "-1/2", "1/2/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
