//! On the ground, after the flight: every binary record file of a run (`*.rec`, written by
//! the processes' recorder threads, `record_file.rs`) decoded into the CSV record file the
//! rest of the launcher, the tests and the pytests read (`plant_truth.csv`, ...), one thread
//! per file. The CSV text is `record_row::write_row`'s, row for row, with the header line
//! `record_row::row_names` gives: the bytes the processes used to write themselves.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use zulu_msgs::{GroundCommandCode, GroundVerdictCode, Health, PlantTruth, SensorFrame};

use crate::table::Table;

pub use crate::error::{ConversionFailed, RecordCsvError};
use zulu_runtime::record_file::{RecordFile, RecordRow};
use zulu_runtime::record_types::{FswRecord, FswTiming, GroundCommandRecord, PlantTiming};

use zulu_runtime::record_types::stem;
pub use zulu_runtime::record_types::RECORD_EXT;

/// One kind of record file of a run: `<stem>.rec` in flight, `<stem>.csv` on the ground.
#[derive(Clone, Copy)]
pub struct RecordKind {
    pub stem: &'static str,
    convert: fn(&Path, &Path) -> Result<Converted, RecordCsvError>,
}

impl RecordKind {
    /// `dir/<stem>.rec`.
    pub fn binary(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.{RECORD_EXT}", self.stem))
    }
    /// `dir/<stem>.csv`.
    pub fn csv(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.csv", self.stem))
    }
}

/// The plant's truth record (the merge reads it: [`RunTables::truth`]).
pub const PLANT_TRUTH_STEM: &str = stem::PLANT_TRUTH;

/// The FSW's record, telemetry and command per cycle (the merge and the envelope read it:
/// [`RunTables::fsw`]).
pub const FSW_RECORD_STEM: &str = stem::FSW_RECORD;

/// The FSW's ground-command record: written only with `[ros2] ground_commands = true` (the
/// FSW then has an inbox); without, there is no such file, no CSV and no mcap channel.
pub const GROUND_COMMANDS_STEM: &str = stem::GROUND_COMMANDS;

/// Every record file a process writes (the timing ones only in real time, the ground
/// commands only when the FSW takes them).
pub const RECORDS: [RecordKind; 8] = [
    RecordKind {
        stem: PLANT_TRUTH_STEM,
        convert: record_to_csv_and_table::<PlantTruth>,
    },
    RecordKind {
        stem: stem::PLANT_SENSORS,
        convert: record_to_csv::<SensorFrame>,
    },
    RecordKind {
        stem: stem::PLANT_HEALTH,
        convert: record_to_csv::<Health>,
    },
    RecordKind {
        stem: FSW_RECORD_STEM,
        convert: record_to_csv_and_table::<FswRecord>,
    },
    RecordKind {
        stem: stem::FSW_HEALTH,
        convert: record_to_csv::<Health>,
    },
    RecordKind {
        stem: stem::FSW_TIMING,
        convert: record_to_csv::<FswTiming>,
    },
    RecordKind {
        stem: stem::PLANT_TIMING,
        convert: record_to_csv::<PlantTiming>,
    },
    RecordKind {
        stem: GROUND_COMMANDS_STEM,
        convert: ground_commands_to_csv,
    },
];

/// Text columns a conversion appends after the row's own, for a human reading the CSV (what
/// a numeric code means); derived from the row, so the binary record does not hold them.
pub struct ReadableColumns<T> {
    /// The column names, comma-separated.
    pub names: &'static str,
    /// Appends the cells, comma-separated, without a leading comma.
    pub write: fn(&T, &mut String),
}

/// `command_name,verdict_name,applied_t_s`: the command's `CODE_*` name, the verdict's
/// `VERDICT_*` name (`UNKNOWN` for a value that is none), the application time in seconds.
pub const GROUND_READABLE: ReadableColumns<GroundCommandRecord> = ReadableColumns {
    names: "command_name,verdict_name,applied_t_s",
    write: |r, out| {
        let command = GroundCommandCode::from_u8(r.command.code).map_or("UNKNOWN", |c| c.name());
        let verdict = GroundVerdictCode::from_u8(r.verdict.code).map_or("UNKNOWN", |c| c.name());
        out.push_str(command);
        out.push(',');
        out.push_str(verdict);
        out.push(',');
        out.push_str(zmij::Buffer::new().format(r.verdict.stamp.as_secs_f64()));
    },
};

/// `fsw_ground_commands.rec` into `fsw_ground_commands.csv`, with [`GROUND_READABLE`].
pub fn ground_commands_to_csv(bin: &Path, csv: &Path) -> Result<Converted, RecordCsvError> {
    rows_to_csv::<GroundCommandRecord>(bin, csv, Some(&GROUND_READABLE), false)
}

/// What one conversion did.
#[derive(Debug, Clone)]
pub struct Converted {
    pub file: PathBuf,
    pub rows: u64,
    /// A partial last message (or row) was dropped: its process stopped mid-write.
    pub dropped_partial: bool,
    /// The CSV's rows as numbers, as [`Table::read`] of it would give them, for the records
    /// the launcher reads next (`plant_truth`, `fsw_record`: the merge), so that it does not
    /// parse the text it has just written; `None` for the others.
    pub table: Option<Table>,
}

/// Decodes the record file `bin` (rows of `T`) and writes them to `csv` as CSV; errors name
/// `bin`. A file of no rows gives an empty CSV (no header), as the recorder wrote before.
pub fn record_to_csv<T: RecordRow>(bin: &Path, csv: &Path) -> Result<Converted, RecordCsvError> {
    rows_to_csv::<T>(bin, csv, None, false)
}

/// As [`record_to_csv`], keeping the rows as a [`Table`] too ([`Converted::table`]).
pub fn record_to_csv_and_table<T: RecordRow>(
    bin: &Path,
    csv: &Path,
) -> Result<Converted, RecordCsvError> {
    rows_to_csv::<T>(bin, csv, None, true)
}

/// As [`record_to_csv`], with `readable`'s columns after the row's own, and the table when
/// `keep_table`.
fn rows_to_csv<T: RecordRow>(
    bin: &Path,
    csv: &Path,
    readable: Option<&ReadableColumns<T>>,
    keep_table: bool,
) -> Result<Converted, RecordCsvError> {
    let file = RecordFile::read(bin)?;
    let (rows, dropped_partial) =
        file.decode_rows::<T>()
            .map_err(|source| RecordCsvError::Decode {
                bin: bin.to_path_buf(),
                source,
            })?;
    let write_err = |source: std::io::Error| RecordCsvError::Write {
        csv: csv.to_path_buf(),
        source,
    };
    let row_err = |source| RecordCsvError::Row {
        bin: bin.to_path_buf(),
        source,
    };
    let mut out = BufWriter::with_capacity(1 << 20, std::fs::File::create(csv).map_err(write_err)?);
    let names = match rows.first() {
        Some(first) => {
            zulu_runtime::record_row::row_names(first).map_err(RecordCsvError::Columns)?
        }
        None => Vec::new(),
    };
    if !rows.is_empty() {
        let extra = readable.map_or(String::new(), |x| format!(",{}", x.names));
        writeln!(out, "{}{extra}", names.join(",")).map_err(write_err)?;
    }
    let mut line = String::with_capacity(4096);
    let mut table_rows = Vec::with_capacity(if keep_table { rows.len() } else { 0 });
    // The sequence numbers exactly, from their text cells (integers, as `write_row` writes
    // them), beside the `f64`s `row_values` gives.
    let seq_cols = crate::table::seq_columns(&names);
    let mut seqs: Vec<Vec<u64>> = vec![Vec::new(); if keep_table { seq_cols.len() } else { 0 }];
    for r in &rows {
        line.clear();
        zulu_runtime::record_row::write_row(r, &mut line).map_err(row_err)?;
        if keep_table {
            let mut values = Vec::with_capacity(names.len());
            zulu_runtime::record_row::row_values(r, &mut values).map_err(row_err)?;
            table_rows.push(values);
            // `write_row` writes one cell per column name: a missing one is a sequence
            // number that did not parse (the empty cell), named.
            let cells: Vec<&str> = line.split(',').collect();
            for (k, &c) in seq_cols.iter().enumerate() {
                let cell = cells.get(c).copied().unwrap_or_default();
                let v = cell.parse::<u64>().map_err(|source| RecordCsvError::Seq {
                    bin: bin.to_path_buf(),
                    column: names[c].clone(),
                    cell: cell.to_string(),
                    source,
                })?;
                seqs[k].push(v);
            }
        }
        if let Some(x) = readable {
            line.push(',');
            (x.write)(r, &mut line);
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(write_err)?;
    }
    out.flush().map_err(write_err)?;
    // No rows: an empty table, as `Table::read` of the empty CSV gives.
    let table = keep_table.then(|| {
        let seqs = seq_cols.into_iter().zip(seqs).collect();
        Table::with_seqs(names, table_rows, seqs)
    });
    Ok(Converted {
        file: bin.to_path_buf(),
        rows: rows.len() as u64,
        dropped_partial,
        table,
    })
}

/// The tables a run's conversion kept ([`Converted::table`]) for the merge.
#[derive(Debug, Default)]
pub struct RunTables {
    /// `plant_truth`.
    pub truth: Option<Table>,
    /// `fsw_record`.
    pub fsw: Option<Table>,
}

impl From<Vec<Converted>> for RunTables {
    fn from(done: Vec<Converted>) -> Self {
        let mut t = Self::default();
        for c in done {
            let stem = c.file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if stem == PLANT_TRUTH_STEM {
                t.truth = c.table;
            } else if stem == FSW_RECORD_STEM {
                t.fsw = c.table;
            }
        }
        t
    }
}

/// Converts every record file present in `dir`, in parallel (one thread per file). Any
/// failure is reported, file by file, and leaves that file's binary in place.
pub fn convert_run_records(dir: &Path) -> Result<Vec<Converted>, ConversionFailed> {
    let present: Vec<RecordKind> = RECORDS
        .into_iter()
        .filter(|k| k.binary(dir).is_file())
        .collect();
    let results: Vec<Result<Converted, RecordCsvError>> = std::thread::scope(|s| {
        let jobs: Vec<_> = present
            .iter()
            .map(|k| {
                let (bin, csv) = (k.binary(dir), k.csv(dir));
                std::thread::Builder::new()
                    .name(format!("csv {}", k.stem))
                    .spawn_scoped(s, move || (k.convert)(&bin, &csv))
            })
            .collect();
        jobs.into_iter()
            .zip(&present)
            .map(|(j, k)| match j {
                Ok(h) => h
                    .join()
                    .unwrap_or(Err(RecordCsvError::Panicked { stem: k.stem })),
                // No thread to be had: convert on this one.
                Err(_) => (k.convert)(&k.binary(dir), &k.csv(dir)),
            })
            .collect()
    });
    let mut done = Vec::with_capacity(results.len());
    let mut failed = Vec::new();
    for r in results {
        match r {
            Ok(c) => done.push(c),
            Err(e) => failed.push(e),
        }
    }
    if failed.is_empty() {
        Ok(done)
    } else {
        Err(ConversionFailed(failed))
    }
}

/// Removes the binary record files of `dir` (after a successful conversion and
/// `flight.mcap`: the CSVs and the mcap hold every value they held).
pub fn remove_binary_records(dir: &Path) {
    for k in RECORDS {
        let _ = std::fs::remove_file(k.binary(dir));
    }
}

/// Removes every record file of `dir`, binary and CSV: what an earlier run left there.
pub fn remove_run_records(dir: &Path) {
    remove_binary_records(dir);
    for k in RECORDS {
        let _ = std::fs::remove_file(k.csv(dir));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zulu_msgs::Flag;
    use zulu_msgs::{ActuatorCommand, FswTelemetry, Time};
    use zulu_runtime::record::RecordSink;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("zulu_record_csv_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// xorshift bit patterns over the whole f64 range (specials and subnormals included).
    fn bits(x: &mut u64) -> f64 {
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        f64::from_bits(*x)
    }

    /// What the recorder thread wrote before the binary records: the header line, then one
    /// `write_row` line per message.
    fn old_csv<T: serde::Serialize>(rows: &[T]) -> String {
        let mut text = String::new();
        if let Some(first) = rows.first() {
            text = zulu_runtime::record_row::row_names(first)
                .unwrap()
                .join(",")
                + "\n";
        }
        for r in rows {
            zulu_runtime::record_row::write_row(r, &mut text).unwrap();
            text.push('\n');
        }
        text
    }

    fn record<T: RecordRow + Copy>(path: &Path, rows: &[T]) {
        let mut sink = RecordSink::<T>::spawn(path, 8, true).unwrap();
        rows.iter().for_each(|r| assert!(sink.push(*r)));
        assert_eq!(sink.finish().unwrap(), rows.len() as u64);
    }

    /// Messages -> RecordSink -> binary file -> decode -> CSV gives, byte for byte, the text
    /// the old `write_row` recorder wrote for the same messages: a single-message row with
    /// random float bits, and the FSW's two-message row.
    #[test]
    fn an_earlier_runs_records_are_all_removed_binary_and_csv() {
        let d = tmp("stale");
        for k in RECORDS {
            std::fs::write(k.binary(&d), b"old").unwrap();
            std::fs::write(k.csv(&d), b"old").unwrap();
        }
        std::fs::write(d.join("flight.csv"), b"kept").unwrap();
        remove_run_records(&d);
        for k in RECORDS {
            assert!(!k.binary(&d).exists() && !k.csv(&d).exists(), "{}", k.stem);
        }
        assert!(
            d.join("flight.csv").exists(),
            "only record files are removed"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn round_trip_csv_is_byte_identical_to_write_row() {
        let d = tmp("round_trip");
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let truth: Vec<PlantTruth> = (0..500)
            .map(|k| {
                let mut t = PlantTruth {
                    seq: k,
                    stamp: Time::from_secs_f64(k as f64 * 0.01),
                    stage: (k % 3) as u8 + 1,
                    ..Default::default()
                };
                t.alt_ft = bits(&mut x);
                t.pos_eci_ft = [bits(&mut x), -0.0, f64::NAN];
                t.quat_body_to_eci = [bits(&mut x), 1e-310, f64::INFINITY, 0.1 + 0.2];
                t
            })
            .collect();
        record(&d.join("plant_truth.rec"), &truth);
        let fsw: Vec<FswRecord> = (0..300)
            .map(|k| FswRecord {
                telemetry: FswTelemetry {
                    seq: k,
                    stamp: Time::from_secs_f64(k as f64 * 0.01),
                    alpha_est_rad: bits(&mut x),
                    safe_mode: Flag::new(k % 7 == 0),
                    ..Default::default()
                },
                command: ActuatorCommand {
                    seq: k,
                    gimbal_pitch_cmd_rad: [bits(&mut x), 0.5, -1e300],
                    cutoff: Flag::new(k == 299),
                    ..Default::default()
                },
            })
            .collect();
        record(&d.join("fsw_record.rec"), &fsw);
        let timing: Vec<PlantTiming> = (0..50)
            .map(|k| PlantTiming {
                seq: k,
                publish_late_ns: k * 1000,
                sensor_to_command_ns: if k % 5 == 0 { -1 } else { k as i64 * 77 },
                deadline_miss: k % 5 == 0,
            })
            .collect();
        record(&d.join("plant_timing.rec"), &timing);
        record::<Health>(&d.join("plant_health.rec"), &[]);

        let done = convert_run_records(&d).unwrap();
        assert_eq!(done.len(), 4, "{done:?}");
        assert!(done.iter().all(|c| !c.dropped_partial));
        let read = |f: &str| std::fs::read_to_string(d.join(f)).unwrap();
        assert!(
            read("plant_truth.csv") == old_csv(&truth),
            "plant_truth.csv differs"
        );
        assert!(
            read("fsw_record.csv") == old_csv(&fsw),
            "fsw_record.csv differs"
        );
        assert!(
            read("plant_timing.csv") == old_csv(&timing),
            "plant_timing.csv differs"
        );
        assert_eq!(
            read("plant_health.csv"),
            "",
            "no rows: an empty file, as before"
        );
        assert!(read("fsw_record.csv").starts_with("telemetry.seq,telemetry.stamp.sec,"));
        // The tables kept for the merge are what reading the CSVs back gives, bit for bit
        // (NaN for NaN); the other records keep none.
        let tables = RunTables::from(done.clone());
        for (kept, csv) in [
            (tables.truth, "plant_truth.csv"),
            (tables.fsw, "fsw_record.csv"),
        ] {
            let (kept, back) = (kept.unwrap(), Table::read(&d.join(csv)).unwrap());
            assert_eq!(kept.names, back.names, "{csv}");
            assert_eq!(kept.rows.len(), back.rows.len(), "{csv}");
            for (a, b) in kept.rows.iter().zip(&back.rows) {
                let same =
                    |(x, y): (&f64, &f64)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
                assert!(
                    a.len() == b.len() && a.iter().zip(b).all(same),
                    "{csv}: {a:?} vs {b:?}"
                );
            }
        }
        assert!(done
            .iter()
            .filter(|c| !c.file.ends_with("plant_truth.rec") && !c.file.ends_with("fsw_record.rec"))
            .all(|c| c.table.is_none()));
        remove_binary_records(&d);
        assert!(!d.join("plant_truth.rec").exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// `fsw_ground_commands.csv`: each row's own columns as `write_row` writes them (the
    /// command as received, the verdict), then the readable names and the application time
    /// in seconds; an unknown code reads `UNKNOWN`.
    #[test]
    fn ground_commands_csv_has_the_row_and_readable_columns() {
        use zulu_msgs::{GroundCommand, GroundCommandVerdict};
        let d = tmp("ground");
        let rows: Vec<GroundCommandRecord> = [(1u8, 0u8), (3, 6), (42, 2)]
            .into_iter()
            .enumerate()
            .map(|(k, (code, verdict))| GroundCommandRecord {
                command: GroundCommand {
                    seq: 10 + k as u64,
                    stamp: Time::from_secs_f64(19.5),
                    code,
                    heading_change_rad: -0.05,
                    ..Default::default()
                },
                verdict: GroundCommandVerdict {
                    seq: 1 + k as u64,
                    stamp: Time::from_secs_f64(20.01),
                    command_seq: 10 + k as u64,
                    command_code: code,
                    code: verdict,
                    ..Default::default()
                },
            })
            .collect();
        record(&d.join(format!("{GROUND_COMMANDS_STEM}.rec")), &rows);
        let done = convert_run_records(&d).unwrap();
        assert_eq!(done.len(), 1);
        let text = std::fs::read_to_string(d.join(format!("{GROUND_COMMANDS_STEM}.csv"))).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "command.seq,command.stamp.sec,command.stamp.nanosec,command.code,\
             command.heading_change_rad,verdict.seq,verdict.stamp.sec,verdict.stamp.nanosec,\
             verdict.command_seq,verdict.command_code,verdict.code,\
             command_name,verdict_name,applied_t_s"
        );
        let own = old_csv(&rows);
        for (i, (line, own)) in lines[1..].iter().zip(own.lines().skip(1)).enumerate() {
            let names = [
                "SAFE_MODE_ENTER,ACCEPTED",
                "HEADING_CHANGE,STALE",
                "UNKNOWN,UNKNOWN_CODE",
            ];
            assert_eq!(*line, format!("{own},{},20.01", names[i]));
        }
        assert_eq!(lines.len(), 4);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A process killed mid-write: the partial last message is dropped (and said), the rows
    /// before it are all there; a two-message row missing its second message is dropped too.
    #[test]
    fn truncated_record_drops_the_partial_last_message() {
        let d = tmp("truncated");
        let rows: Vec<PlantTruth> = (0..10)
            .map(|k| PlantTruth {
                seq: k,
                alt_ft: k as f64 * 1.5,
                ..Default::default()
            })
            .collect();
        let bin = d.join("plant_truth.rec");
        record(&bin, &rows);
        let full = std::fs::read(&bin).unwrap();
        let csv = d.join("plant_truth.csv");
        for cut in [1, 5, 100] {
            std::fs::write(&bin, &full[..full.len() - cut]).unwrap();
            let c = record_to_csv::<PlantTruth>(&bin, &csv).unwrap();
            assert_eq!((c.rows, c.dropped_partial), (9, true), "cut {cut}");
            assert!(std::fs::read_to_string(&csv).unwrap() == old_csv(&rows[..9]));
        }
        let fsw: Vec<FswRecord> = (0..4)
            .map(|k| FswRecord {
                command: ActuatorCommand {
                    seq: k,
                    ..Default::default()
                },
                ..Default::default()
            })
            .collect();
        let fbin = d.join("fsw_record.rec");
        record(&fbin, &fsw);
        let full = std::fs::read(&fbin).unwrap();
        // The last row's command (4 + 4 + 88 bytes) cut off whole: its telemetry stays alone.
        let cmd_len = 4 + crate::output::mcap_record::cdr_bytes(&fsw[3].command)
            .unwrap()
            .len();
        std::fs::write(&fbin, &full[..full.len() - cmd_len]).unwrap();
        let c = record_to_csv::<FswRecord>(&fbin, &d.join("fsw_record.csv")).unwrap();
        assert_eq!((c.rows, c.dropped_partial), (3, true));
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A file of another row type, another format version, another layout, or no record at
    /// all: a clear error naming the file; nothing converted from it.
    #[test]
    fn wrong_type_or_version_is_refused_naming_the_file() {
        let d = tmp("wrong");
        let bin = d.join("plant_truth.rec");
        record::<Health>(&bin, &[Health::default()]);
        let e = record_to_csv::<PlantTruth>(&bin, &d.join("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plant_truth.rec")
                && e.contains("zulu_msgs/msg/Health")
                && e.contains("expected zulu_msgs/msg/PlantTruth"),
            "{e}"
        );
        record::<PlantTruth>(&bin, &[PlantTruth::default()]);
        let mut bytes = std::fs::read(&bin).unwrap();
        bytes[8..12].copy_from_slice(&7u32.to_le_bytes());
        std::fs::write(&bin, &bytes).unwrap();
        let e = record_to_csv::<PlantTruth>(&bin, &d.join("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plant_truth.rec") && e.contains("version 7") && e.contains("version 1"),
            "{e}"
        );
        // The same type name with one column renamed: recorded by another build.
        record::<PlantTruth>(&bin, &[PlantTruth::default()]);
        let good = std::fs::read(&bin).unwrap();
        let mut renamed = good.clone();
        let at = good.windows(8).position(|w| w == b",alt_ft,").unwrap();
        renamed[at..at + 8].copy_from_slice(b",alt_xx,");
        std::fs::write(&bin, &renamed).unwrap();
        let e = record_to_csv::<PlantTruth>(&bin, &d.join("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("another layout") && e.contains("alt_xx"), "{e}");
        std::fs::write(&bin, b"seq,alt_ft\n1,2\n").unwrap();
        let e = record_to_csv::<PlantTruth>(&bin, &d.join("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plant_truth.rec") && e.contains("not a Zulu record"),
            "{e}"
        );
        // In a run directory: the failure names the file and keeps the binaries.
        let e = convert_run_records(&d).unwrap_err();
        assert!(
            matches!(e.0.as_slice(), [RecordCsvError::Record(_)]),
            "one failure, the file's: {e:?}"
        );
        let e = e.to_string();
        assert!(e.contains("plant_truth.rec") && e.contains("kept"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
