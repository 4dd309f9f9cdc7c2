//! What a run leaves behind: flight.csv, summary.json, timing.json.

pub mod merge;
pub mod orbit;
pub mod outcome;
pub mod percentiles;
pub mod timing;
