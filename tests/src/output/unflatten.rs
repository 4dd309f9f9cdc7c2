//! Record rows back into messages: the inverse of `record::columns`.
//!
//! A record file has one column per serde leaf of the message (`stamp.sec`, `pos_eci_ft.0`),
//! numbers in Rust's shortest round-trip form, bools as `1`/`0`. A serde deserializer walks the
//! struct (fields by name, fixed arrays by index), keeping the dotted path of where it is, and
//! parses each leaf from the column of that path as the type the struct asks for: the message
//! comes back bit-exact for every float, without an intermediate JSON value.
//!
//! The walk visits the leaves in the same order for every row (the messages have no options
//! or enums), so the first row's column lookups, by path, are kept as a list of column
//! indices; every later row takes its leaves by position, with no path built or hashed.

use serde::{de::DeserializeOwned, Serialize};
use std::cell::{Cell, OnceCell, RefCell};
use std::collections::HashMap;

use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};

/// Reads rows of one message type `T` out of a record file's columns whose names start with
/// `prefix` (`""` for a file of `T` alone, `"telemetry."` inside `fsw_record.csv`).
pub struct Unflattener<T> {
    /// Column index by name (the record file's header).
    index: HashMap<String, usize>,
    /// `prefix` without its trailing dot: the path of `T` itself.
    base: String,
    /// The header, to name a column in an error.
    names: Vec<String>,
    /// Column of each leaf in visiting order, from the first row that deserialized.
    order: OnceCell<Vec<usize>>,
    _t: std::marker::PhantomData<T>,
}

impl<T: Serialize + DeserializeOwned + Default> Unflattener<T> {
    /// Maps `T`'s leaves onto `header` (a record file's column names); every leaf must be
    /// there, under `prefix`.
    pub fn new(header: &[String], prefix: &str) -> Result<Self, String> {
        // Every leaf of `T` must have its column (checked once, here): the leaves are the
        // columns `record::columns` gives the default message.
        let (leaves, _) = crate::record::columns(&T::default());
        if let Some(missing) = leaves
            .iter()
            .map(|l| format!("{prefix}{l}"))
            .find(|c| !header.contains(c))
        {
            return Err(format!("record has no column `{missing}`"));
        }
        Ok(Self {
            index: header
                .iter()
                .enumerate()
                .map(|(i, h)| (h.clone(), i))
                .collect(),
            base: prefix.trim_end_matches('.').to_string(),
            names: header.to_vec(),
            order: OnceCell::new(),
            _t: std::marker::PhantomData,
        })
    }

    /// One message out of one row's cells: `T` deserialized straight from the cells, each
    /// leaf parsed from the column its dotted path names (no intermediate JSON).
    pub fn message(&self, cells: &[&str]) -> Result<T, String> {
        let next = Cell::new(0);
        if let Some(order) = self.order.get() {
            let lookup = Lookup::Ordinal {
                order,
                next: &next,
                names: &self.names,
            };
            return T::deserialize(RowDe {
                cells,
                lookup: &lookup,
            })
            .map_err(|e| e.0);
        }
        let lookup = Lookup::Path {
            index: &self.index,
            path: RefCell::new(self.base.clone()),
            seen: RefCell::new(Vec::new()),
        };
        let m = T::deserialize(RowDe {
            cells,
            lookup: &lookup,
        })
        .map_err(|e| e.0)?;
        if let Lookup::Path { seen, .. } = lookup {
            let _ = self.order.set(seen.into_inner());
        }
        Ok(m)
    }
}

/// Why a row did not deserialize.
#[derive(Debug)]
struct RowError(String);

impl std::fmt::Display for RowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RowError {}

impl de::Error for RowError {
    fn custom<M: std::fmt::Display>(msg: M) -> Self {
        RowError(msg.to_string())
    }
}

/// How a leaf finds its column.
enum Lookup<'a> {
    /// By its dotted path (first row), noting each column in visiting order.
    Path {
        index: &'a HashMap<String, usize>,
        path: RefCell<String>,
        seen: RefCell<Vec<usize>>,
    },
    /// By position in the visiting order the first row noted.
    Ordinal {
        order: &'a [usize],
        next: &'a Cell<usize>,
        names: &'a [String],
    },
}

/// A serde deserializer over one record row, at the leaf position `lookup` tracks.
#[derive(Clone, Copy)]
struct RowDe<'a> {
    cells: &'a [&'a str],
    lookup: &'a Lookup<'a>,
}

impl<'a> RowDe<'a> {
    /// The column of the leaf being read (and, by position, moves on to the next leaf).
    fn column(&self) -> Result<usize, RowError> {
        match self.lookup {
            Lookup::Path { index, path, seen } => {
                let path = path.borrow();
                let col = *index
                    .get(path.as_str())
                    .ok_or_else(|| RowError(format!("record has no column `{path}`")))?;
                seen.borrow_mut().push(col);
                Ok(col)
            }
            Lookup::Ordinal { order, next, .. } => {
                let k = next.get();
                next.set(k + 1);
                order
                    .get(k)
                    .copied()
                    .ok_or_else(|| RowError(format!("leaf {k} has no column (the walk changed)")))
            }
        }
    }

    /// Where the walk is, for an error: the dotted path, or the last column read.
    fn here(&self) -> String {
        match self.lookup {
            Lookup::Path { path, .. } => path.borrow().clone(),
            Lookup::Ordinal { order, next, names } => next
                .get()
                .checked_sub(1)
                .and_then(|k| order.get(k))
                .and_then(|&c| names.get(c))
                .cloned()
                .unwrap_or_default(),
        }
    }

    fn cell(&self) -> Result<&'a str, RowError> {
        let col = self.column()?;
        self.cells
            .get(col)
            .copied()
            .ok_or_else(|| RowError(format!("row has no cell for column `{}`", self.here())))
    }

    fn parse<V: std::str::FromStr>(&self) -> Result<V, RowError>
    where
        V::Err: std::fmt::Display,
    {
        let text = self.cell()?;
        text.parse::<V>()
            .map_err(|e| RowError(format!("cell `{text}` (column `{}`): {e}", self.here())))
    }

    /// Runs `f` with `segment` appended to the path (only the first row builds paths).
    fn child<R>(&self, segment: impl std::fmt::Display, f: impl FnOnce(RowDe<'a>) -> R) -> R {
        let Lookup::Path { path, .. } = self.lookup else {
            return f(*self);
        };
        let len = path.borrow().len();
        {
            use std::fmt::Write as _;
            let mut p = path.borrow_mut();
            if !p.is_empty() {
                p.push('.');
            }
            let _ = write!(p, "{segment}");
        }
        let r = f(*self);
        path.borrow_mut().truncate(len);
        r
    }
}

macro_rules! leaf {
    ($($method:ident => $visit:ident: $t:ty),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, RowError> {
            visitor.$visit(self.parse::<$t>()?)
        }
    )*};
}

impl<'de, 'a> de::Deserializer<'de> for RowDe<'a> {
    type Error = RowError;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, RowError> {
        Err(RowError(format!(
            "column `{}`: only typed structs, arrays and numbers are recorded",
            self.here()
        )))
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, RowError> {
        match self.cell()? {
            "1" | "true" => visitor.visit_bool(true),
            "0" | "false" => visitor.visit_bool(false),
            other => Err(RowError(format!(
                "cell `{other}` (column `{}`): not a bool",
                self.here()
            ))),
        }
    }

    leaf!(
        deserialize_u8 => visit_u8: u8,
        deserialize_u16 => visit_u16: u16,
        deserialize_u32 => visit_u32: u32,
        deserialize_u64 => visit_u64: u64,
        deserialize_i8 => visit_i8: i8,
        deserialize_i16 => visit_i16: i16,
        deserialize_i32 => visit_i32: i32,
        deserialize_i64 => visit_i64: i64,
        deserialize_f32 => visit_f32: f32,
        deserialize_f64 => visit_f64: f64,
    );

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, RowError> {
        visitor.visit_seq(Elements {
            de: self,
            i: 0,
            len,
        })
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, RowError> {
        visitor.visit_map(Fields {
            de: self,
            fields,
            i: 0,
        })
    }

    serde::forward_to_deserialize_any! {
        i128 u128 char str string bytes byte_buf option unit unit_struct newtype_struct seq
        tuple_struct map enum identifier ignored_any
    }
}

/// The elements of a fixed array (`float64[3]` is a serde tuple), at `path.0`, `path.1`, ...
struct Elements<'a> {
    de: RowDe<'a>,
    i: usize,
    len: usize,
}

impl<'de, 'a> SeqAccess<'de> for Elements<'a> {
    type Error = RowError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, RowError> {
        if self.i == self.len {
            return Ok(None);
        }
        let i = self.i;
        self.i += 1;
        self.de.child(i, |d| seed.deserialize(d)).map(Some)
    }
}

/// The fields of a struct, at `path.field`.
struct Fields<'a> {
    de: RowDe<'a>,
    fields: &'static [&'static str],
    i: usize,
}

impl<'de, 'a> MapAccess<'de> for Fields<'a> {
    type Error = RowError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, RowError> {
        match self.fields.get(self.i) {
            Some(f) => seed.deserialize((*f).into_deserializer()).map(Some),
            None => Ok(None),
        }
    }

    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, RowError> {
        let field = self.fields[self.i];
        self.i += 1;
        self.de.child(field, |d| seed.deserialize(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::columns;
    use zulu_msgs::{ActuatorCommand, PlantTruth};

    #[test]
    fn row_gives_back_the_message_bit_exactly() {
        let m = PlantTruth {
            seq: 77,
            stamp: zulu_msgs::Time::from_secs_f64(12.34),
            stage: 2,
            alt_ft: 0.1 + 0.2,
            pos_eci_ft: [1e-300, -2.5e17, std::f64::consts::PI],
            ..Default::default()
        };
        let (names, vals) = columns(&m);
        let u = Unflattener::<PlantTruth>::new(&names, "").unwrap();
        let cells: Vec<&str> = vals.iter().map(String::as_str).collect();
        let back = u.message(&cells).unwrap();
        assert_eq!(format!("{back:?}"), format!("{m:?}"));
        assert_eq!(back.alt_ft.to_bits(), m.alt_ft.to_bits());
        assert_eq!(back.pos_eci_ft[0].to_bits(), m.pos_eci_ft[0].to_bits());
    }

    #[test]
    fn bools_and_prefixes() {
        let c = ActuatorCommand {
            seq: 5,
            cutoff: true,
            gimbal_yaw_cmd_rad: [0.01, -0.02, 0.0],
            ..Default::default()
        };
        let (names, vals) = columns(&c);
        let names: Vec<String> = names.iter().map(|n| format!("command.{n}")).collect();
        let u = Unflattener::<ActuatorCommand>::new(&names, "command.").unwrap();
        let cells: Vec<&str> = vals.iter().map(String::as_str).collect();
        assert_eq!(u.message(&cells).unwrap(), c);
        assert!(Unflattener::<ActuatorCommand>::new(&names, "").is_err());
        let mut bad = cells.clone();
        let i = names.iter().position(|n| n == "command.cutoff").unwrap();
        bad[i] = "2";
        let e = u.message(&bad).unwrap_err();
        assert!(e.contains("command.cutoff"), "{e}");
    }

    /// Later rows, read by leaf position, give the same messages as the first, read by path;
    /// a bad cell is still named by its column.
    #[test]
    fn rows_by_position_equal_rows_by_path() {
        let msgs: Vec<PlantTruth> = (0..5)
            .map(|k| PlantTruth {
                seq: k,
                alt_ft: 1000.0 * k as f64 + 0.1,
                quat_body_to_eci: [1.0, 0.0, 0.0, k as f64 * 1e-3],
                stage: (k % 3) as u8 + 1,
                ..Default::default()
            })
            .collect();
        let (names, _) = columns(&msgs[0]);
        let u = Unflattener::<PlantTruth>::new(&names, "").unwrap();
        for m in &msgs {
            let (_, vals) = columns(m);
            let cells: Vec<&str> = vals.iter().map(String::as_str).collect();
            assert_eq!(
                format!("{:?}", u.message(&cells).unwrap()),
                format!("{m:?}")
            );
        }
        assert!(u.order.get().is_some(), "the first row noted the order");
        let (_, vals) = columns(&msgs[1]);
        let mut cells: Vec<&str> = vals.iter().map(String::as_str).collect();
        let i = names
            .iter()
            .position(|n| n == "quat_body_to_eci.3")
            .unwrap();
        cells[i] = "x";
        let e = u.message(&cells).unwrap_err();
        assert!(e.contains("quat_body_to_eci.3"), "{e}");
    }
}
