//! The harness's errors, one enum per area: each variant carries the facts (file, line,
//! column, row) and the error it comes from (`source`), and says in its message what a user
//! reads on stderr or in `summary.json`'s `error`. They reach the binary's edge typed:
//! `launcher::FlyError` decides the exit code (`main.rs`).

use std::num::{ParseFloatError, ParseIntError};
use std::path::PathBuf;

use plotters::prelude::{BitMapBackend, DrawingAreaErrorKind, DrawingBackend};
use zulu_runtime::record_file::RecordError;
use zulu_runtime::record_row::RowError;

/// A CSV record file read back ([`crate::table::Table`]), or a column looked up in one.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A cell of line `line` (1 is the header) is not a number.
    #[error("{} line {line}: {source}", path.display())]
    Number {
        path: PathBuf,
        line: usize,
        #[source]
        source: ParseFloatError,
    },
    /// A sequence-number cell is not an unsigned integer.
    #[error("{} line {line}: `{column}` = {cell:?} is not a sequence number: {source}", path.display())]
    Seq {
        path: PathBuf,
        line: usize,
        column: String,
        cell: String,
        #[source]
        source: ParseIntError,
    },
    #[error("{} line {line}: {cells} cells, header has {header}", path.display())]
    Width {
        path: PathBuf,
        line: usize,
        cells: usize,
        header: usize,
    },
    #[error("record has no column `{0}`")]
    NoColumn(String),
    #[error("record column `{0}` is not a sequence number")]
    NotSeq(String),
}

/// `flight.csv` read back ([`crate::output::flight_table::FlightTable`]).
#[derive(Debug, thiserror::Error)]
pub enum FlightTableError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A problem of the text of the file `path` (what [`FlightTable::parse`] found).
    ///
    /// [`FlightTable::parse`]: crate::output::flight_table::FlightTable::parse
    #[error("{}: {source}", path.display())]
    InFile {
        path: PathBuf,
        #[source]
        source: Box<FlightTableError>,
    },
    #[error("empty file")]
    Empty,
    /// Line `line` (1 is the header) has `cells` cells.
    #[error("line {line}: {cells} cells, header has {header}")]
    Width {
        line: usize,
        cells: usize,
        header: usize,
    },
    #[error("line {line} column `{column}`: {source}")]
    Number {
        line: usize,
        column: String,
        #[source]
        source: ParseFloatError,
    },
    #[error("flight.csv has no column `{0}`")]
    NoColumn(String),
    #[error("flight.csv has no rows")]
    NoRows,
}

/// `flight.csv` from the truth and FSW records (`flight::merge`).
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error(transparent)]
    Table(#[from] TableError),
    #[error("cannot write flight.csv: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// One binary record file into its CSV (`record_csv`).
#[derive(Debug, thiserror::Error)]
pub enum RecordCsvError {
    /// The file could not be read or is not a record file of this build (names the file).
    #[error(transparent)]
    Record(#[from] RecordError),
    /// Its rows do not decode as the record's row type.
    #[error("{}: {source}", bin.display())]
    Decode {
        bin: PathBuf,
        #[source]
        source: RecordError,
    },
    /// A decoded row did not flatten into CSV cells.
    #[error("{}: {source}", bin.display())]
    Row {
        bin: PathBuf,
        #[source]
        source: RowError,
    },
    /// The row type's column names could not be made.
    #[error(transparent)]
    Columns(RowError),
    /// A sequence-number cell `write_row` wrote is not an unsigned integer.
    #[error("{}: `{column}` = {cell:?}: {source}", bin.display())]
    Seq {
        bin: PathBuf,
        column: String,
        cell: String,
        #[source]
        source: ParseIntError,
    },
    #[error("{}: {source}", csv.display())]
    Write {
        csv: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{stem}: converter panicked")]
    Panicked { stem: &'static str },
}

/// Every conversion of a run that failed, file by file (their binaries are kept).
#[derive(Debug, thiserror::Error)]
#[error("record conversion failed (binary records kept): {}", join(.0))]
pub struct ConversionFailed(pub Vec<RecordCsvError>);

/// The messages of one record file for `flight.mcap`.
#[derive(Debug, thiserror::Error)]
pub enum MessagesError {
    /// Part `part` of each row is `found` (`None`: the rows have no such part).
    #[error("part {part} of its rows is {}, expected {expected}", found.as_deref().unwrap_or("missing"))]
    PartType {
        part: usize,
        found: Option<String>,
        expected: &'static str,
    },
    /// The file's row layout is not the ground-command record's.
    #[error("{0}")]
    Layout(#[source] RecordError),
    /// Row `row` (from 0) does not decode.
    #[error("row {row}: {source}")]
    Row {
        row: usize,
        #[source]
        source: RecordError,
    },
}

/// `flight.mcap` (`output::mcap_record`).
#[derive(Debug, thiserror::Error)]
pub enum McapError {
    /// A record file a channel needs is missing or unreadable.
    #[error("no record of {topic}: {source}")]
    NoRecord {
        topic: String,
        #[source]
        source: RecordError,
    },
    /// The ground-command record is there but unreadable.
    #[error(transparent)]
    GroundRecord(RecordError),
    /// The messages of topic `topic` in `file`.
    #[error("{}: {topic}: {source}", file.display())]
    Source {
        file: PathBuf,
        topic: String,
        #[source]
        source: Box<MessagesError>,
    },
    /// The ground-command record's messages.
    #[error("{}: {source}", file.display())]
    Ground {
        file: PathBuf,
        #[source]
        source: Box<MessagesError>,
    },
    /// Creating, writing or measuring the file.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("flight.mcap writer panicked")]
    Panicked,
    #[error("flight.mcap: finished twice")]
    FinishedTwice,
}

/// What plotters reports for a PNG.
pub type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// `plots/*.png` and the timing histograms.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: {source}", path.display())]
    Dir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Table(#[from] FlightTableError),
    #[error("{}: {source:?}", path.display())]
    Draw {
        path: PathBuf,
        #[source]
        source: DrawError,
    },
}

/// `envelope.md` (`output::envelope`).
#[derive(Debug, thiserror::Error)]
pub enum EnvelopeError {
    #[error(transparent)]
    Flight(#[from] FlightTableError),
    #[error(transparent)]
    Record(#[from] TableError),
    #[error("{}: {source}", path.display())]
    SummaryRead {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("summary.json: {0}")]
    SummaryJson(#[source] serde_json::Error),
    #[error("the envelope thread panicked")]
    Panicked,
}

/// The golden-run comparison (`output::golden`).
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    #[error(transparent)]
    Run(#[from] FlightTableError),
    #[error("golden history: {0}")]
    History(#[source] FlightTableError),
    #[error("golden summary has no maxq_psf")]
    NoGoldenMaxq,
    #[error("the run ends at {run_end_s:.2} s, the golden at {golden_end_s:.2} s")]
    RunTooShort { run_end_s: f64, golden_end_s: f64 },
}

/// The run's derived outputs (`output::finish_run_outputs`).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Flight(#[from] FlightTableError),
    #[error(transparent)]
    Plots(#[from] PlotError),
    #[error(transparent)]
    Mcap(#[from] McapError),
}

/// The `plant` or `fsw` executable next to `zulu` (`launcher::sibling_binary`).
#[derive(Debug, thiserror::Error)]
pub enum BinaryError {
    #[error("cannot locate zulu itself: {0}")]
    CurrentExe(#[source] std::io::Error),
    #[error("zulu has no parent directory")]
    NoParent,
    #[error(
        "`{name}` is not built: expected {} next to zulu. Build everything first: \
         cargo build --release --workspace",
        path.display()
    )]
    NotBuilt { name: String, path: PathBuf },
}

/// `items` in words, `; ` between them.
pub(crate) fn join<T: std::fmt::Display>(items: &[T]) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// `zulu campaign` and `zulu campaign merge`: a spec refused, a flight's config out of range,
/// or the campaign's own files.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("{}: cannot read: {source}", file.display())]
    SpecRead {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {message}", file.display())]
    SpecParse { file: PathBuf, message: String },
    #[error("{}: key `{key}` = {value}: allowed {allowed}", file.display())]
    SpecRange {
        file: PathBuf,
        key: String,
        value: String,
        allowed: String,
    },
    #[error("{}: {at} = {key:?}: {reason}", file.display())]
    SpecKey {
        file: PathBuf,
        at: String,
        key: String,
        reason: String,
    },
    #[error("base config: {0}")]
    Base(#[source] Box<zulu_runtime::config::ConfigError>),
    #[error("flight {flight} ({inputs}): {source}; narrow or clip the distribution (min, max)")]
    FlightConfig {
        flight: u64,
        inputs: String,
        #[source]
        source: Box<zulu_runtime::config::ConfigError>,
    },
    #[error("--shard {arg:?}: expected I/N with 0 <= I < N <= 1000000 (flights whose index modulo N is I)")]
    Shard { arg: String },
    #[error("the resolved base config does not read back: {0}")]
    BaseReparse(#[source] toml::de::Error),
    #[error("flight {flight}: its config is not serialisable: {source}")]
    FlightSerialise {
        flight: u64,
        #[source]
        source: toml::ser::Error,
    },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// A resumed or merged directory holds another campaign's flights.
    #[error("{}: {what} differs from this campaign's: not the same campaign (use a new --out directory)", dir.display())]
    OtherCampaign { dir: PathBuf, what: &'static str },
    #[error("{}: not a campaign directory (no campaign_spec.toml)", dir.display())]
    NotCampaign { dir: PathBuf },
    #[error("--out {}: exists and is not a directory", path.display())]
    OutNotDirectory { path: PathBuf },
    #[error("flight {flight}: the directories disagree on its result ({} and {})", a.display(), b.display())]
    MergeConflict { flight: u64, a: PathBuf, b: PathBuf },
    #[error("cannot start the async runtime: {0}")]
    Runtime(#[source] std::io::Error),
    #[error("cannot find the zulu binary to run flights: {0}")]
    Exe(#[source] std::io::Error),
    #[error("{0}")]
    Figures(#[from] PlotError),
    #[error("the base config's vehicle data set: {0}")]
    Vehicle(#[source] Box<zulu_vehicle::VehicleDataError>),
}

impl CampaignError {
    /// 2 for refused input (the spec, its base config, a draw out of range, a shard, a
    /// directory of another campaign or not a campaign's), 1 otherwise (the campaign's own
    /// files, the runtime).
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::OtherCampaign { .. }
            | Self::NotCampaign { .. }
            | Self::OutNotDirectory { .. }
            | Self::MergeConflict { .. }
            | Self::SpecRead { .. }
            | Self::SpecParse { .. }
            | Self::SpecRange { .. }
            | Self::SpecKey { .. }
            | Self::Base(_)
            | Self::FlightConfig { .. }
            | Self::Shard { .. }
            | Self::Vehicle(_) => 2,
            _ => 1,
        }
    }
}
