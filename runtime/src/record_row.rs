//! A serde serializer that writes a message's leaves straight into one CSV row: no
//! intermediate value tree, no allocation per field (the recorder threads share the two
//! cores with the busy-polling lockstep loops, so their cost is flight wall time). Floats are
//! written with `zmij` (shortest round-trip digits, several times faster than `{:?}`),
//! integers with `itoa`; the leaf paths are only built when collecting the column names.

use serde::ser::{self, Impossible, Serialize};

/// Why a message could not be written as a row (a type the bus messages never use).
#[derive(Debug)]
pub struct RowError(String);

impl std::fmt::Display for RowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for RowError {}
impl ser::Error for RowError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        RowError(msg.to_string())
    }
}

/// Appends `msg`'s leaves to `out`, comma-separated, in serde field order (the column
/// names' order).
pub fn write_row<T: Serialize>(msg: &T, out: &mut String) -> Result<(), RowError> {
    let mut w = RowWriter {
        out,
        first: true,
        names: None,
        values: None,
        path: Vec::new(),
        index: Vec::new(),
    };
    msg.serialize(&mut w)
}

/// Appends `msg`'s leaves to `values` as numbers, in [`write_row`]'s order: each is what
/// parsing that row's cell gives back, bit for bit, NaN as a NaN (`zmij` digits round-trip;
/// integers and bools as `f64`), without the text.
pub fn row_values<T: Serialize>(msg: &T, values: &mut Vec<f64>) -> Result<(), RowError> {
    let mut unused = String::new();
    let mut w = RowWriter {
        out: &mut unused,
        first: true,
        names: None,
        values: Some(values),
        path: Vec::new(),
        index: Vec::new(),
    };
    msg.serialize(&mut w)
}

/// The column names of `msg`'s leaves, in the order [`write_row`] writes them: field names
/// joined with `.`, array elements by index (`pos_eci_ft.0`).
pub fn row_names<T: Serialize>(msg: &T) -> Result<Vec<String>, RowError> {
    let mut scratch = String::new();
    let mut w = RowWriter {
        out: &mut scratch,
        first: true,
        names: Some(Vec::new()),
        values: None,
        path: Vec::new(),
        index: Vec::new(),
    };
    msg.serialize(&mut w)?;
    Ok(w.names.unwrap_or_default())
}

struct RowWriter<'a> {
    out: &'a mut String,
    first: bool,
    /// Names mode: collect leaf paths instead of values.
    names: Option<Vec<String>>,
    /// Values mode: collect the leaves as numbers instead of text.
    values: Option<&'a mut Vec<f64>>,
    path: Vec<String>,
    /// Next element index of each open sequence.
    index: Vec<usize>,
}

impl RowWriter<'_> {
    /// Element indices are only needed for the names.
    fn open_seq(&mut self) {
        if self.names.is_some() {
            self.index.push(0);
        }
    }
    fn close_seq(&mut self) {
        if self.names.is_some() {
            self.index.pop();
        }
    }
    fn sep(&mut self) {
        if !self.first {
            self.out.push(',');
        }
        self.first = false;
    }
    /// In names mode records the leaf's path and returns true (nothing to write).
    fn named(&mut self) -> bool {
        match self.names.as_mut() {
            Some(n) => {
                n.push(self.path.join("."));
                true
            }
            None => false,
        }
    }
    /// `as_f64`: `v` as the number its text parses to.
    fn int(&mut self, v: impl itoa::Integer, as_f64: f64) -> Result<(), RowError> {
        if self.named() {
            return Ok(());
        }
        if let Some(values) = self.values.as_mut() {
            values.push(as_f64);
            return Ok(());
        }
        self.sep();
        self.out.push_str(itoa::Buffer::new().format(v));
        Ok(())
    }
    fn element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), RowError> {
        if self.names.is_none() {
            return v.serialize(&mut *self);
        }
        let i = self.index.last_mut().map(|i| {
            *i += 1;
            *i - 1
        });
        self.path.push(i.unwrap_or(0).to_string());
        let r = v.serialize(&mut *self);
        self.path.pop();
        r
    }
    fn field<T: ?Sized + Serialize>(&mut self, key: &'static str, v: &T) -> Result<(), RowError> {
        if self.names.is_none() {
            return v.serialize(&mut *self);
        }
        self.path.push(key.to_string());
        let r = v.serialize(&mut *self);
        self.path.pop();
        r
    }
}

fn unsupported<T>(what: &str) -> Result<T, RowError> {
    Err(RowError(format!("record rows cannot hold {what}")))
}

impl<'a, 'b> ser::Serializer for &'a mut RowWriter<'b> {
    type Ok = ();
    type Error = RowError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Impossible<(), RowError>;
    type SerializeMap = Impossible<(), RowError>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), RowError>;

    fn serialize_bool(self, v: bool) -> Result<(), RowError> {
        self.int(v as u8, f64::from(v as u8))
    }
    fn serialize_i8(self, v: i8) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_i16(self, v: i16) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_i32(self, v: i32) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_i64(self, v: i64) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_u8(self, v: u8) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_u16(self, v: u16) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_u32(self, v: u32) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_u64(self, v: u64) -> Result<(), RowError> {
        self.int(v, v as f64)
    }
    fn serialize_f32(self, v: f32) -> Result<(), RowError> {
        self.serialize_f64(v as f64)
    }
    fn serialize_f64(self, v: f64) -> Result<(), RowError> {
        if self.named() {
            return Ok(());
        }
        if let Some(values) = self.values.as_mut() {
            values.push(v);
            return Ok(());
        }
        self.sep();
        // Shortest round-trip digits ("1.0", "1e-17", "NaN", "inf"): parsing gives `v` back.
        self.out.push_str(zmij::Buffer::new().format(v));
        Ok(())
    }
    fn serialize_char(self, _: char) -> Result<(), RowError> {
        unsupported("chars")
    }
    fn serialize_str(self, _: &str) -> Result<(), RowError> {
        unsupported("strings")
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), RowError> {
        unsupported("bytes")
    }
    fn serialize_none(self) -> Result<(), RowError> {
        unsupported("options")
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<(), RowError> {
        unsupported("options")
    }
    fn serialize_unit(self) -> Result<(), RowError> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), RowError> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), RowError> {
        unsupported("enums")
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), RowError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), RowError> {
        unsupported("enums")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, RowError> {
        self.open_seq();
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, RowError> {
        self.open_seq();
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, RowError> {
        self.open_seq();
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RowError> {
        unsupported("enums")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RowError> {
        unsupported("maps")
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, RowError> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RowError> {
        unsupported("enums")
    }
}

impl ser::SerializeSeq for &mut RowWriter<'_> {
    type Ok = ();
    type Error = RowError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), RowError> {
        self.element(v)
    }
    fn end(self) -> Result<(), RowError> {
        self.close_seq();
        Ok(())
    }
}

impl ser::SerializeTuple for &mut RowWriter<'_> {
    type Ok = ();
    type Error = RowError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), RowError> {
        self.element(v)
    }
    fn end(self) -> Result<(), RowError> {
        self.close_seq();
        Ok(())
    }
}

impl ser::SerializeTupleStruct for &mut RowWriter<'_> {
    type Ok = ();
    type Error = RowError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), RowError> {
        self.element(v)
    }
    fn end(self) -> Result<(), RowError> {
        self.close_seq();
        Ok(())
    }
}

impl ser::SerializeStruct for &mut RowWriter<'_> {
    type Ok = ();
    type Error = RowError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), RowError> {
        self.field(key, v)
    }
    fn end(self) -> Result<(), RowError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::Flag;

    /// Flattens a serde value into (column, text) pairs.
    fn flatten(
        prefix: &str,
        v: &serde_json::Value,
        names: &mut Vec<String>,
        vals: &mut Vec<String>,
    ) {
        let join = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match v {
            serde_json::Value::Object(o) => o
                .iter()
                .for_each(|(k, x)| flatten(&join(k), x, names, vals)),
            serde_json::Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, x)| flatten(&join(&i.to_string()), x, names, vals)),
            serde_json::Value::Bool(b) => {
                names.push(prefix.to_string());
                vals.push(if *b { "1".into() } else { "0".into() });
            }
            serde_json::Value::Number(n) => {
                names.push(prefix.to_string());
                vals.push(match n.as_f64() {
                    Some(f) if n.is_f64() => format!("{f:?}"),
                    _ => n.to_string(),
                });
            }
            other => {
                names.push(prefix.to_string());
                vals.push(other.to_string());
            }
        }
    }

    /// Column names and texts of one message.
    fn columns<T: Serialize>(msg: &T) -> (Vec<String>, Vec<String>) {
        let (mut names, mut vals) = (Vec::new(), Vec::new());
        let v = serde_json::to_value(msg).unwrap_or(serde_json::Value::Null);
        flatten("", &v, &mut names, &mut vals);
        (names, vals)
    }

    /// The fast row and the names of `columns` line up cell for cell, value for value.
    #[test]
    fn rows_match_the_reference_flattening() {
        let mut t = zulu_msgs::PlantTruth {
            seq: 7,
            alt_ft: 1e-17,
            mach: f64::NAN,
            ..Default::default()
        };
        t.pos_eci_ft = [1.5, -2.0, 3.25e20];
        t.stamp = zulu_msgs::Time {
            sec: -3,
            nanosec: 5,
        };
        let mut row = String::new();
        write_row(&t, &mut row).unwrap();
        let names = row_names(&t).unwrap();
        let (ref_names, ref_vals) = columns(&t);
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), names.len());
        let mut sorted = names.clone();
        sorted.sort();
        let mut ref_sorted = ref_names.clone();
        ref_sorted.sort();
        assert_eq!(sorted, ref_sorted, "the same leaves");
        for (n, v) in ref_names.iter().zip(&ref_vals) {
            let c = cells[names.iter().position(|x| x == n).unwrap()];
            if n != "mach" {
                // The same value, bit for bit (the text may differ: `3.25e+20`, `3.25e20`).
                let (got, want) = (c.parse::<f64>().unwrap(), v.parse::<f64>().unwrap());
                assert_eq!(got.to_bits(), want.to_bits(), "column {n}: {c} vs {v}");
            }
        }
        assert_eq!(names[0], "seq", "declaration order");
        assert_eq!(
            cells[names.iter().position(|n| n == "mach").unwrap()],
            "NaN"
        );
        assert_eq!(
            cells[names.iter().position(|n| n == "pos_eci_ft.2").unwrap()],
            "3.25e+20"
        );
        assert_eq!(cells[names.iter().position(|n| n == "seq").unwrap()], "7");
        assert_eq!(
            cells[names.iter().position(|n| n == "stamp.sec").unwrap()],
            "-3"
        );
    }

    /// The values mode gives, leaf for leaf, the bits parsing the text row gives.
    #[test]
    fn values_are_what_the_text_row_parses_to() {
        let mut r = crate::record_types::FswRecord::default();
        r.telemetry.seq = u64::MAX - 1; // rounds to f64 the same way as its text
        r.telemetry.safe_mode = Flag::TRUE;
        r.telemetry.alpha_est_rad = -1.25e-300;
        r.command.gimbal_pitch_cmd_rad = [f64::INFINITY, -0.0, 0.1];
        r.command.stamp = zulu_msgs::Time {
            sec: -3,
            nanosec: 5,
        };
        let mut row = String::new();
        write_row(&r, &mut row).unwrap();
        let mut values = Vec::new();
        row_values(&r, &mut values).unwrap();
        let parsed: Vec<f64> = row.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(values.len(), row_names(&r).unwrap().len());
        assert_eq!(values.len(), parsed.len());
        for (i, (v, p)) in values.iter().zip(&parsed).enumerate() {
            assert_eq!(v.to_bits(), p.to_bits(), "leaf {i}: {v} vs {p}");
        }
    }

    /// Every float written reads back as the same bits: a sweep over magnitudes and signs,
    /// subnormals, the extremes and the specials.
    #[test]
    fn floats_round_trip_bit_exactly() {
        let mut values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1,
            1.0 / 3.0,
            1e15,
            1e16,
            1e17,
            123456789012345680.0,
        ];
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            // xorshift: bit patterns across the whole f64 range.
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push(f64::from_bits(x));
        }
        let mut row = String::new();
        write_row(&values, &mut row).unwrap();
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), values.len());
        for (c, v) in cells.iter().zip(&values) {
            let back: f64 = c.parse().unwrap();
            if v.is_nan() {
                assert!(back.is_nan(), "{c}");
            } else {
                assert_eq!(back.to_bits(), v.to_bits(), "{c} for {v:?}");
            }
        }
    }
}
