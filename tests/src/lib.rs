//! The Zulu SIL/HIL harness: launch configs, run records, and the `zulu` launcher.

pub mod config;
pub mod exit_watch;
pub mod flight;
pub mod launcher;
pub mod output;
pub mod proc;
pub mod record;
pub mod record_csv;
pub mod record_file;
mod record_row;
pub mod record_types;
pub mod timing_plots;
