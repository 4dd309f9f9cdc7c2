//! The Zulu SIL/HIL harness: everything on the ground side of a run. Launch configs and their
//! resolution into one file per process, the `zulu` launcher and its supervision of the
//! processes, record decoding, flight.csv, summary, envelope, golden, MCAP and plots.
//!
//! The processes do not depend on this crate: they share the runtime (`zulu_runtime`) with it.

pub mod campaign;
pub mod config;
pub mod error;
pub mod exit_watch;
pub mod flight;
pub mod launcher;
pub mod output;
pub mod record_csv;
pub mod table;
pub mod timing_plots;

/// The commit `zulu` was built from (`-dirty` when a tracked file differed from it), or
/// `unknown` outside a git work tree: captured at build time by `build.rs`
/// (`build_git_commit.rs`), so an installed binary reports its own build, never the state of
/// whatever source tree is around at run time.
pub const GIT_COMMIT: &str = env!("ZULU_GIT_COMMIT");

/// `zulu --version`: the crate version and [`GIT_COMMIT`].
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("ZULU_GIT_COMMIT"),
    ")"
);
