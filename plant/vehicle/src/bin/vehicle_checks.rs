//! Prints the data set's check table against the seed (the table of `plant/data/README.md`)
//! and exits non-zero if a check fails.
//!
//! Usage: `cargo run -p zulu_vehicle --bin vehicle_checks [DATA_DIR]`.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(zulu_vehicle::VehicleData::source_dir);
    let v = match zulu_vehicle::VehicleData::load(&dir) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("vehicle_checks: {e}");
            return ExitCode::FAILURE;
        }
    };
    let checks = zulu_vehicle::checks::seed_checks(&v);
    print!("{}", zulu_vehicle::checks::markdown_table(&checks));
    if checks.iter().all(|c| c.passes()) {
        ExitCode::SUCCESS
    } else {
        eprintln!("vehicle_checks: some checks fail");
        ExitCode::FAILURE
    }
}
