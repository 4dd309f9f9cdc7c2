//! Full nominal flight, release to orbit insertion + 2 s (31,657 frames at 100 Hz), timed side
//! by side (the performance goal: <= 0.3 s over iceoryx2, >= 1000x real time):
//! * `in-process`: `zulu_fsw` against `zulu_plant` in this process, no bus: the compute floor;
//! * `iceoryx2` / `ros2`: `zulu fly` with the two processes in lockstep on that transport.
//!   "flight" is the launcher's supervised span (both processes start to both exit, from
//!   `summary.json`), "zulu fly" adds the merge and the outputs (`flight.csv`, mcap, plots).
//!
//! `cargo bench -p zulu_harness --bench full_flight [-- RUNS]` (default 3 runs per row; the median is
//! printed). Needs the `plant` and `fsw` binaries of the same profile (`cargo build --release
//! -p zulu_plant_app -p zulu_fsw_app`, or `cargo bench --workspace`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use zulu_fsw::{FlightSoftware, FswConfig, FswParams};
use zulu_msgs::FlightPhase;
use zulu_plant::{Plant, PlantConfig};

/// The 1-minute load average (`/proc/loadavg`): the machine is shared, so every figure is
/// printed with the load it was taken under.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// On-CPU time of the calling thread (s): on a loaded machine, what the compute itself costs.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: valid, writable timespec; CLOCK_THREAD_CPUTIME_ID always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The flight in one process; returns (sim seconds, wall seconds, on-CPU seconds).
fn in_process() -> (f64, f64, f64) {
    let cfg = FswConfig::default();
    let vehicle = zulu_vehicle::VehicleData::embedded().expect("plant/data");
    let mut plant = Plant::new(vehicle, PlantConfig::default(), cfg.period_s()).expect("plant");
    let mut fsw = FlightSoftware::new(FswParams::embedded().expect("fsw/data"), cfg).expect("fsw");
    let t0 = Instant::now();
    let cpu0 = thread_cpu_s();
    let mut cutoff_t = None;
    loop {
        // What the plant process computes each frame: the sensor frame and the truth.
        let (frame, truth) = plant.sensors_and_truth();
        let cmd = fsw.step(&frame);
        let t = truth.stamp.as_secs_f64();
        plant.step_frame(&cmd).expect("plant step");
        if cmd.cutoff.is_set() && cutoff_t.is_none() {
            cutoff_t = Some(t);
        }
        if cutoff_t.is_some_and(|c| t >= c + 2.0 - 1e-9) || t >= 330.0 {
            break;
        }
        assert_ne!(
            cmd.phase,
            FlightPhase::Safe as u8,
            "safe mode in the bench flight"
        );
    }
    let wall = t0.elapsed().as_secs_f64();
    (
        plant.truth().stamp.as_secs_f64(),
        wall,
        thread_cpu_s() - cpu0,
    )
}

/// One `zulu fly`; returns (sim s, flight wall s, zulu fly wall s).
fn fly(zulu: &Path, config: &str, out: &Path) -> (f64, f64, f64) {
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../launch_configs")
        .join(config);
    let _ = std::fs::remove_dir_all(out);
    let t0 = Instant::now();
    let o = Command::new(zulu)
        .arg("fly")
        .arg(&cfg)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run zulu");
    let total = t0.elapsed().as_secs_f64();
    assert!(
        o.status.success(),
        "zulu fly {config}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (
        s["final_t_s"].as_f64().unwrap(),
        s["run"]["wall_time_s"].as_f64().unwrap(),
        total,
    )
}

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3)
        .max(1);
    let zulu = PathBuf::from(env!("CARGO_BIN_EXE_zulu"));
    let have_procs = ["plant", "fsw"]
        .iter()
        .all(|b| zulu.with_file_name(b).is_file());
    let out = std::env::temp_dir().join(format!("zulu_bench_full_flight_{}", std::process::id()));

    println!("full nominal flight, median of {runs} run(s)");
    println!(
        "{:<12} {:>9} {:>12} {:>10} {:>14} {:>10} {:>6}",
        "row", "sim (s)", "flight (s)", "RT factor", "zulu fly (s)", "vs in-proc", "load"
    );
    let load = load_average();
    let ip: Vec<(f64, f64, f64)> = (0..runs).map(|_| in_process()).collect();
    let ip_sim = ip[0].0;
    let ip_wall = median(ip.iter().map(|r| r.1).collect());
    let ip_cpu = median(ip.iter().map(|r| r.2).collect());
    println!(
        "{:<12} {:>9.2} {:>12.3} {:>9.0}x {:>14} {:>9.2}x {:>6}",
        "in-process",
        ip_sim,
        ip_wall,
        ip_sim / ip_wall,
        "-",
        1.0,
        load
    );
    if !have_procs {
        println!(
            "(plant/fsw not built next to {}: cargo build --release -p zulu_plant_app -p zulu_fsw_app)",
            zulu.display()
        );
        return;
    }
    for (row, config) in [
        ("iceoryx2", "nominal_iox2.toml"),
        ("ros2", "nominal_ros2.toml"),
    ] {
        let load = load_average();
        let r: Vec<(f64, f64, f64)> = (0..runs).map(|_| fly(&zulu, config, &out)).collect();
        let sim = r[0].0;
        let flight = median(r.iter().map(|x| x.1).collect());
        let total = median(r.iter().map(|x| x.2).collect());
        println!(
            "{:<12} {:>9.2} {:>12.3} {:>9.0}x {:>14.3} {:>9.2}x {:>6}",
            row,
            sim,
            flight,
            sim / flight,
            total,
            flight / ip_wall,
            load
        );
    }
    println!(
        "in-process on-CPU time {ip_cpu:.3} s ({:.1} us per frame): the compute, without the time other processes held the core",
        ip_cpu / (ip_sim / 0.01) * 1e6
    );
    println!("goal: iceoryx2 flight <= 0.3 s (>= 1000x real time); load: 1-min load average at the row's start ({} CPUs)", std::thread::available_parallelism().map_or(0, |n| n.get()));
    let _ = std::fs::remove_dir_all(&out);
}
