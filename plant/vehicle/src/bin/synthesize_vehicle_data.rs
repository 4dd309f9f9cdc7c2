//! Regenerates the synthesized tables of `plant/data/` (aero, mass properties, thrust, Isp)
//! from `plant/data/synthesis.toml` and `plant/data/vehicle.toml`.
//!
//! Usage: `cargo run -p zulu_vehicle --bin synthesize_vehicle_data [DATA_DIR]`.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(zulu_vehicle::VehicleData::source_dir);
    match zulu_vehicle::synthesis::synthesize(&dir)
        .and_then(|s| zulu_vehicle::synthesis::write(&dir, &s).map(|_| s))
    {
        Ok(s) => {
            for (name, _) in &s.files {
                println!("wrote {}", dir.join(name).display());
            }
            println!(
                "stage-1 Isp {:.3} s, stage-2 {:.3} s, stage-3 {:.3} s",
                s.propulsion.isp_s[0], s.propulsion.isp_s[1], s.propulsion.isp_s[2]
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("synthesize_vehicle_data: {e}");
            ExitCode::FAILURE
        }
    }
}
