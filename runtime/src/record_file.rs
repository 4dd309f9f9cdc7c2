//! The binary record files the processes write in flight (`*.rec`), decoded on the ground by
//! the launcher (the PX4 ulog pattern): the recorder thread only CDR-encodes each message
//! (cheap, no text formatting), the CSV text is made after the flight (`record_csv.rs`).
//!
//! Layout (all integers little-endian; documented in `docs/flight_records.md`):
//!
//! ```text
//! magic      8 bytes  "ZULUREC\n"
//! version    u32      FORMAT_VERSION
//! row type   u32 n + n bytes UTF-8   ("zulu_msgs/msg/PlantTruth", "zulu/FswRecord")
//! parts      u32 k, then k x (u32 n + n bytes UTF-8): the message type of each part of a row
//! columns    u32 n + n bytes UTF-8   the CSV header line of the row (layout check)
//! messages   u32 n + n bytes, repeated: one ROS 2 serialized message each (CDR_LE
//!            encapsulation header 00 01 00 00, then little-endian CDR, cdr-encoding 0.11:
//!            the bytes a ROS 2 subscriber receives); a row is k consecutive messages
//! ```
//!
//! A process killed mid-write leaves a partial last message (or a row missing its last
//! parts): the reader drops it, as `Table::read` drops a partial last CSV line.

use std::io::Write;
use std::path::Path;

use serde::{de::DeserializeOwned, Serialize};

/// The first 8 bytes of every record file.
pub const MAGIC: [u8; 8] = *b"ZULUREC\n";

/// Version of the framing above; a reader refuses any other.
pub const FORMAT_VERSION: u32 = 1;

/// CDR_LE encapsulation header (RTPS RepresentationIdentifier 0x0001, options 0).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// One row type of a record file: what the loop pushes, recorded as one or more messages
/// (the FSW's row pairs the telemetry and the command it sent; each is its own ROS 2
/// message, so `flight.mcap` takes the payloads as they are).
pub trait RecordRow: Serialize + DeserializeOwned + Default + Send + 'static {
    /// Names the row type in the file header.
    const ROW_TYPE: &'static str;
    /// The message type of each part of a row, in recording order.
    const PARTS: &'static [&'static str];
    /// Appends the row's parts to `out`, each framed by [`append_message`].
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), RecordError>;
    /// The row back from its parts' payloads (`parts.len() == PARTS.len()`).
    fn decode(parts: &[&[u8]]) -> Result<Self, RecordError>;
}

/// Why a record could not be encoded, or a record file read back.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("CDR: {0}")]
    Cdr(#[from] cdr_encoding::Error),
    #[error("message of {0} bytes, over the 4 GiB a frame can hold")]
    TooLong(usize),
    #[error("message without the CDR_LE encapsulation header")]
    NoEncapsulation,
    #[error("CDR: {left} bytes left over after the message ({used} of {total})")]
    LeftOver {
        left: usize,
        used: usize,
        total: usize,
    },
    #[error("columns: {0}")]
    Columns(#[from] crate::record_row::RowError),
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("not a Zulu record file (no ZULUREC header)")]
    NotARecordFile,
    #[error("record header cut short")]
    ShortHeader,
    #[error("record format version {0}, this build reads version {FORMAT_VERSION}")]
    Version(u32),
    #[error("holds {found} rows ({found_parts}), expected {expected} ({expected_parts})")]
    RowType {
        found: String,
        found_parts: String,
        expected: &'static str,
        expected_parts: String,
    },
    #[error("{row_type} recorded with another layout ({difference})")]
    Layout {
        row_type: &'static str,
        difference: String,
    },
    #[error("{part}: {source}")]
    Part {
        part: &'static str,
        #[source]
        source: Box<RecordError>,
    },
    #[error("row {row}: {source}")]
    Row {
        row: usize,
        #[source]
        source: Box<RecordError>,
    },
    #[error("{path}: {source}")]
    File {
        path: std::path::PathBuf,
        #[source]
        source: Box<RecordError>,
    },
}

impl RecordError {
    /// This error, said of part `part` of a row.
    pub fn in_part(self, part: &'static str) -> Self {
        Self::Part {
            part,
            source: Box::new(self),
        }
    }
    /// This error, said of row `row` of a file.
    pub fn in_row(self, row: usize) -> Self {
        Self::Row {
            row,
            source: Box::new(self),
        }
    }
}

/// The CSV header line of `T` (its leaves, as `record_row::row_names` names them).
pub fn column_line<T: RecordRow>() -> Result<String, RecordError> {
    Ok(crate::record_row::row_names(&T::default())?.join(","))
}

/// Appends `msg` as a ROS 2 serialized message (CDR_LE header + little-endian CDR), unframed.
/// CDR alignment counts from the byte after the encapsulation header, as on the wire.
pub fn append_cdr<P: Serialize>(out: &mut Vec<u8>, msg: &P) -> Result<(), RecordError> {
    out.extend_from_slice(&CDR_LE_HEADER);
    Ok(cdr_encoding::to_writer::<P, byteorder::LittleEndian, _>(
        &mut *out, msg,
    )?)
}

/// Appends `msg` framed: u32 length, then the serialized message. Writes into `out`'s
/// spare capacity: no allocation once `out` has grown to a message's size.
pub fn append_message<P: Serialize>(out: &mut Vec<u8>, msg: &P) -> Result<(), RecordError> {
    let at = out.len();
    out.extend_from_slice(&[0; 4]);
    append_cdr(out, msg)?;
    let n = out.len() - at - 4;
    let len = u32::try_from(n).map_err(|_| RecordError::TooLong(n))?;
    out[at..at + 4].copy_from_slice(&len.to_le_bytes());
    Ok(())
}

/// One serialized message (with its encapsulation header) back into `P`; every byte must
/// be used (a layout mismatch shows as leftover or missing bytes).
pub fn decode_message<P: DeserializeOwned>(payload: &[u8]) -> Result<P, RecordError> {
    let body = payload
        .strip_prefix(&CDR_LE_HEADER)
        .ok_or(RecordError::NoEncapsulation)?;
    let (msg, used) = cdr_encoding::from_bytes::<P, byteorder::LittleEndian>(body)?;
    if used != body.len() {
        return Err(RecordError::LeftOver {
            left: body.len() - used,
            used,
            total: body.len(),
        });
    }
    Ok(msg)
}

fn put_str(out: &mut impl Write, s: &str) -> std::io::Result<()> {
    out.write_all(&(s.len() as u32).to_le_bytes())?;
    out.write_all(s.as_bytes())
}

/// Writes the header of a record file of `T` rows.
pub fn write_header<T: RecordRow>(out: &mut impl Write) -> std::io::Result<()> {
    let columns = column_line::<T>().map_err(std::io::Error::other)?;
    out.write_all(&MAGIC)?;
    out.write_all(&FORMAT_VERSION.to_le_bytes())?;
    put_str(out, T::ROW_TYPE)?;
    out.write_all(&(T::PARTS.len() as u32).to_le_bytes())?;
    for p in T::PARTS {
        put_str(out, p)?;
    }
    put_str(out, &columns)
}

/// What a record file's header says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordHeader {
    pub version: u32,
    pub row_type: String,
    pub parts: Vec<String>,
    pub columns: String,
}

/// A record file read into memory: its header and its complete messages.
pub struct RecordFile {
    pub header: RecordHeader,
    bytes: Vec<u8>,
    /// Where the messages start.
    body: usize,
}

/// A cursor over a byte slice, for the header.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.bytes.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn str(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        self.take(n)
            .map(|b| String::from_utf8_lossy(b).into_owned())
    }
}

impl RecordFile {
    /// Reads and checks the header of `path`; errors name the file.
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(bytes).map_err(|e| RecordError::File {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    fn from_bytes(bytes: Vec<u8>) -> Result<Self, RecordError> {
        let mut c = Cursor {
            bytes: &bytes,
            at: 0,
        };
        if c.take(MAGIC.len()) != Some(&MAGIC[..]) {
            return Err(RecordError::NotARecordFile);
        }
        let short = RecordError::ShortHeader;
        let version = c.u32().ok_or(short)?;
        if version != FORMAT_VERSION {
            return Err(RecordError::Version(version));
        }
        let row_type = c.str().ok_or(RecordError::ShortHeader)?;
        let k = c.u32().ok_or(RecordError::ShortHeader)?;
        let parts = (0..k)
            .map(|_| c.str().ok_or(RecordError::ShortHeader))
            .collect::<Result<Vec<_>, _>>()?;
        let columns = c.str().ok_or(RecordError::ShortHeader)?;
        let body = c.at;
        Ok(Self {
            header: RecordHeader {
                version,
                row_type,
                parts,
                columns,
            },
            bytes,
            body,
        })
    }

    /// Checks that the file holds rows of `T` as this build lays them out.
    pub fn expect<T: RecordRow>(&self) -> Result<(), RecordError> {
        let h = &self.header;
        if h.row_type != T::ROW_TYPE || h.parts != T::PARTS {
            return Err(RecordError::RowType {
                found: h.row_type.clone(),
                found_parts: h.parts.join(", "),
                expected: T::ROW_TYPE,
                expected_parts: T::PARTS.join(", "),
            });
        }
        let want = column_line::<T>()?;
        if h.columns != want {
            let first = h
                .columns
                .split(',')
                .zip(want.split(','))
                .find(|(a, b)| a != b)
                .map(|(a, b)| format!("`{a}` where this build has `{b}`"))
                .unwrap_or_else(|| "a different number of columns".into());
            return Err(RecordError::Layout {
                row_type: T::ROW_TYPE,
                difference: first,
            });
        }
        Ok(())
    }

    /// The complete messages, in file order, and whether a partial last one was dropped.
    pub fn messages(&self) -> (Vec<&[u8]>, bool) {
        let mut out = Vec::new();
        let mut rest = &self.bytes[self.body..];
        while rest.len() >= 4 {
            let n = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
            let Some(payload) = rest.get(4..4 + n) else {
                return (out, true);
            };
            out.push(payload);
            rest = &rest[4 + n..];
        }
        (out, !rest.is_empty())
    }

    /// The messages of the complete rows (a row is `parts.len()` consecutive messages), and
    /// whether a partial last message or row was dropped.
    pub fn row_messages(&self) -> (Vec<&[u8]>, bool) {
        let (mut msgs, cut) = self.messages();
        let k = self.header.parts.len().max(1);
        let partial_row = msgs.len() % k != 0;
        msgs.truncate(msgs.len() / k * k);
        (msgs, cut || partial_row)
    }

    /// Decodes every complete row as `T` (checked with [`Self::expect`] first); the bool
    /// says a partial last message or row was dropped.
    pub fn decode_rows<T: RecordRow>(&self) -> Result<(Vec<T>, bool), RecordError> {
        self.expect::<T>()?;
        let (msgs, cut) = self.row_messages();
        let rows = msgs
            .chunks_exact(T::PARTS.len())
            .enumerate()
            .map(|(i, parts)| T::decode(parts).map_err(|e| e.in_row(i)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((rows, cut))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::PlantTruth;

    fn file_of(rows: &[PlantTruth]) -> Vec<u8> {
        let mut out = Vec::new();
        write_header::<PlantTruth>(&mut out).unwrap();
        for r in rows {
            r.encode(&mut out).unwrap();
        }
        out
    }

    #[test]
    fn header_round_trips_and_names_the_type() {
        let f = RecordFile::from_bytes(file_of(&[])).unwrap();
        assert_eq!(f.header.version, FORMAT_VERSION);
        assert_eq!(f.header.row_type, "zulu_msgs/msg/PlantTruth");
        assert_eq!(f.header.parts, ["zulu_msgs/msg/PlantTruth"]);
        assert!(f.header.columns.starts_with("seq,stamp.sec,stamp.nanosec,"));
        assert!(f.expect::<PlantTruth>().is_ok());
        assert_eq!(f.messages(), (vec![], false));
    }

    #[test]
    fn framed_payload_is_the_ros2_serialized_message() {
        let m = PlantTruth {
            seq: 3,
            alt_ft: 1.25,
            ..Default::default()
        };
        let mut framed = Vec::new();
        append_message(&mut framed, &m).unwrap();
        let n = u32::from_le_bytes(framed[..4].try_into().unwrap()) as usize;
        assert_eq!(n, framed.len() - 4);
        let body = cdr_encoding::to_vec::<PlantTruth, byteorder::LittleEndian>(&m).unwrap();
        assert_eq!(&framed[4..8], &CDR_LE_HEADER);
        assert_eq!(&framed[8..], &body[..]);
        let back: PlantTruth = decode_message(&framed[4..]).unwrap();
        assert_eq!(format!("{back:?}"), format!("{m:?}"));
        // One byte short or one too many is a layout mismatch, not a message.
        assert!(decode_message::<PlantTruth>(&framed[4..framed.len() - 1]).is_err());
        let mut long = framed[4..].to_vec();
        long.extend_from_slice(&[0; 8]);
        assert!(matches!(
            decode_message::<PlantTruth>(&long),
            Err(RecordError::LeftOver { left: 8, .. })
        ));
    }
}
