//! The Zulu SIL/HIL harness: everything on the ground side of a run. Launch configs and their
//! resolution into one file per process, the `zulu` launcher and its supervision of the
//! processes, record decoding, flight.csv, summary, envelope, golden, MCAP and plots.
//!
//! The processes do not depend on this crate: they share the runtime (`zulu_runtime`) with it.

pub mod config;
pub mod exit_watch;
pub mod flight;
pub mod launcher;
pub mod output;
pub mod record_csv;
pub mod table;
pub mod timing_plots;
