//! End-to-end flights through the real binaries: `zulu fly` starts `plant` and `fsw` over
//! iceoryx2. Short flights (`--set run.duration_s=...`) keep the suite fast.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::{config, stderr, summary, zulu};

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("flight", name)
}

fn fly(cfg: &str, out: &Path, sets: &[&str]) -> Output {
    common::fly(&config(cfg), out, sets)
}

/// Asserts that runs `a` and `b` wrote the same flight.csv, byte for byte; `why`: what it
/// means if they did not.
fn assert_same_flight_csv(a: &Path, b: &Path, why: &str) {
    let read = |d: &Path| std::fs::read(d.join("flight.csv")).unwrap();
    assert!(read(a) == read(b), "{why}");
}

/// flight.csv has exactly the documented columns, one row per FSW cycle.
fn check_flight_csv(out: &Path, duration_s: f64) {
    let text = std::fs::read_to_string(out.join("flight.csv")).expect("flight.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wanted = "t_s, phase, alt_ft, vel_ft_s, vel_inertial_ft_s, mach, qbar_psf, qalpha_psf_deg, alpha_deg, beta_deg, gamma_deg, heading_deg, phi_deg, theta_deg, psi_deg, p_deg_s, q_deg_s, r_deg_s, lat_deg, lon_deg, downrange_nmi, crossrange_nmi, mass_slug, xcg_ft, ixx_slug_ft2, iyy_slug_ft2, izz_slug_ft2, thrust1_lbf, thrust2_lbf, thrust3_lbf, dy1_deg, dz1_deg, dy2_deg, dz2_deg, dy3_deg, dz3_deg, rcs1_lbf, rcs2_lbf, alpha_est_deg, beta_est_deg, accel_x_ft_s2, accel_y_ft_s2, accel_z_ft_s2";
    for (i, w) in wanted.split(", ").enumerate() {
        assert_eq!(header[i], w, "column {i}");
    }
    let rows = lines.count();
    let expected = (duration_s * 100.0).round() as usize;
    assert_eq!(
        rows, expected,
        "one row per 100 Hz FSW cycle over {duration_s} s"
    );
}

#[test]
fn lockstep_flight_is_deterministic_byte_for_byte() {
    let (a, b) = (out_dir("det_a"), out_dir("det_b"));
    let oa = fly("nominal_iox2.toml", &a, &["run.duration_s=12"]);
    common::assert_short_flight(&oa, &a);
    let ob = fly("nominal_iox2.toml", &b, &["run.duration_s=12"]);
    common::assert_short_flight(&ob, &b);
    check_flight_csv(&a, 12.0);
    assert_same_flight_csv(
        &a,
        &b,
        "two lockstep runs of one config gave different flight.csv",
    );
    let s = summary(&a);
    assert_eq!(s["rejected_frames"], 0, "{s}");
    assert_eq!(s["completed"], false, "12 s is not an orbit");
    assert!(s["final_alt_ft"].as_f64().unwrap() > 0.0);
    assert!(s["git_commit"].as_str().unwrap().len() >= 7);
    assert_eq!(s["config"]["run"]["duration_s"], 12.0);
    assert!(a.join("config.toml").is_file());
    // Progress on stderr: sim time, altitude, phase.
    let err = stderr(&oa);
    assert!(
        err.contains("t =") && err.contains("alt =") && err.contains("phase ="),
        "{err}"
    );
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// An FSW descheduled past the plant's watchdog (here a 1 s stall against a 100 ms watchdog)
/// finds the frame it answered late offered again, once per watchdog period, queued behind
/// it: it answers each copy again with the command it sent (counted) instead of rejecting it
/// as a duplicate, a bad cycle, and so no safe mode; the plant passes over the repeated
/// answers (counted) and never integrates a frame without its answer, so the flight is byte
/// for byte the one without the stall.
#[test]
fn a_lockstep_fsw_stalled_past_the_watchdog_flies_the_same_flight() {
    let (calm, stalled) = (out_dir("stall_calm"), out_dir("stall_stalled"));
    let watchdog = [
        "run.duration_s=8",
        "run.lockstep_frame_timeout_ms=50",
        "run.peer_timeout_frames=2",
    ];
    let o = fly("nominal_iox2.toml", &calm, &watchdog);
    common::assert_short_flight(&o, &calm);
    let stall = ["timing.inject_stall_at_s=5", "timing.inject_stall_ms=1000"];
    let o = fly(
        "nominal_iox2.toml",
        &stalled,
        &[&watchdog[..], &stall[..]].concat(),
    );
    let err = stderr(&o);
    common::assert_short_flight(&o, &stalled);
    let stats = |who: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(stalled.join(format!("{who}_stats.json"))).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (fsw, plant) = (stats("fsw"), stats("plant"));
    assert!(
        plant["peer_timeouts"].as_u64().unwrap() >= 1,
        "the stall did not outlast the watchdog: {plant}\n{err}"
    );
    let reoffered = fsw["frames_reoffered"].as_u64().unwrap();
    assert!(reoffered >= 5, "copies passed over: {reoffered}\n{err}");
    assert!(err.contains("offered again"), "{err}");
    let repeated = plant["answers_repeated"].as_u64().unwrap();
    assert!(
        (1..=reoffered).contains(&repeated),
        "repeated answers passed over by the plant: {repeated} of {reoffered}"
    );
    let s = summary(&stalled);
    assert_eq!(s["fsw_safe_mode_cycles"], 0, "{s}");
    assert_eq!(s["rejected_frames"], 0, "{s}");
    assert_same_flight_csv(
        &calm,
        &stalled,
        "the stalled flight differs from the calm one",
    );
    for d in [calm, stalled] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_paced_lockstep_flight_is_the_unpaced_flight_at_its_capped_speed() {
    // `run.lockstep_speedup_max`: 8 s of flight at no more than 4x real time (2 s of wall
    // clock at the least, against ~0.5 s unpaced with everything around the flight), with a
    // 200 ms stall of the FSW at t = 5 s: behind its pace by more than
    // LockstepPace::CATCH_UP_NS, the schedule restarts instead of bursting.
    let (unpaced, paced) = (out_dir("pace_unpaced"), out_dir("pace_paced"));
    let o = fly("nominal_iox2.toml", &unpaced, &["run.duration_s=8"]);
    common::assert_short_flight(&o, &unpaced);
    let started = Instant::now();
    let o = fly(
        "nominal_iox2.toml",
        &paced,
        &[
            "run.duration_s=8",
            "run.lockstep_speedup_max=4",
            "timing.inject_stall_at_s=5",
            "timing.inject_stall_ms=200",
        ],
    );
    let wall = started.elapsed();
    common::assert_short_flight(&o, &paced);
    // 800 frames, each released at least 2.5 ms after the one before: a lower bound that
    // holds however loaded the machine is (pacing only ever waits).
    assert!(
        wall >= Duration::from_micros(799 * 2500),
        "8 s at 4x flew in {wall:?}"
    );
    let text = std::fs::read_to_string(paced.join("plant_stats.json")).unwrap();
    let plant: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(plant["pace_period_ns"], 2_500_000, "{plant}");
    assert!(
        plant["pace_reanchors"].as_u64().unwrap() >= 1,
        "the 200 ms stall did not restart the pace: {plant}"
    );
    assert_same_flight_csv(
        &unpaced,
        &paced,
        "the paced flight differs from the unpaced one",
    );
    // Out of range: refused before anything flies, naming the key and what is allowed.
    let o = fly(
        "nominal_iox2.toml",
        &paced,
        &["run.lockstep_speedup_max=0.02"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run.lockstep_speedup_max") && err.contains("lockstep_frame_timeout_ms"),
        "{err}"
    );
    for d in [unpaced, paced] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn lockstep_processes_run_at_the_configured_nice_value() {
    // `[cores] lockstep_nice` (default -10) for both processes, recorded in their stats; 0
    // leaves the nice they were started with. Without CAP_SYS_NICE the processes say so and
    // fly at the inherited nice.
    // SAFETY: plain getpriority(2) of this thread.
    let inherited = unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
    for (set, wanted) in [
        ("cores.lockstep_nice=-10", -10),
        ("cores.lockstep_nice=0", inherited),
    ] {
        let d = out_dir("nice");
        let o = fly("nominal_iox2.toml", &d, &["run.duration_s=0.5", set]);
        common::assert_short_flight(&o, &d);
        let refused = stderr(&o).contains("not permitted");
        let s = summary(&d);
        for who in ["plant", "fsw"] {
            let nice = s["run"][who]["rt"]["nice"].as_i64().unwrap();
            let expect = if refused { inherited } else { wanted };
            assert_eq!(
                nice, expect as i64,
                "{who} with {set}: {}",
                s["run"][who]["rt"]
            );
        }
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn parallel_runs_do_not_interfere() {
    let dirs: Vec<PathBuf> = (0..3).map(|i| out_dir(&format!("par{i}"))).collect();
    let children: Vec<_> = dirs
        .iter()
        .map(|d| {
            Command::new(zulu())
                .arg("fly")
                .arg(config("nominal_iox2.toml"))
                .arg("--out")
                .arg(d)
                .args([
                    "--set",
                    "run.duration_s=8",
                    "--set",
                    "cores.fsw_core=-1",
                    "--set",
                    "cores.plant_core=-1",
                ])
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for (c, d) in children.into_iter().zip(&dirs) {
        let o = c.wait_with_output().unwrap();
        common::assert_short_flight(&o, d);
    }
    let first = std::fs::read(dirs[0].join("flight.csv")).unwrap();
    for d in &dirs {
        let s = summary(d);
        assert_eq!(
            s["rejected_frames"], 0,
            "a run saw another run's frames: {s}"
        );
        assert_eq!(s["run"]["plant"]["held_frames"], 0, "{s}");
        assert!(
            std::fs::read(d.join("flight.csv")).unwrap() == first,
            "parallel runs differ"
        );
        let prefix = s["run"]["prefix"].as_str().unwrap().to_string();
        let left: Vec<_> = std::fs::read_dir("/dev/shm")
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
            .collect();
        assert!(left.is_empty(), "run {prefix} left {left:?} in /dev/shm");
    }
    for d in dirs {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn killing_the_plant_puts_the_fsw_in_safe_mode_and_the_flight_fails_loudly() {
    use std::io::BufRead;
    let out = out_dir("kill");
    let mut child = Command::new(zulu())
        .arg("fly")
        .arg(config("nominal_iox2.toml"))
        .arg("--out")
        .arg(&out)
        .args([
            "--set",
            "run.duration_s=300",
            "--set",
            "run.lockstep_frame_timeout_ms=20",
        ])
        .args(["--set", "run.progress_period_s=5"])
        // Paced (the same flight, a wall-clock pace only): unpaced, a loaded machine's test
        // thread could read the first progress line after the plant had already finished.
        .args(["--set", "run.lockstep_speedup_max=5"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read the launcher's stderr as it comes; kill the plant once the flight is under way.
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let reader = std::io::BufReader::new(child.stderr.take().unwrap());
    let pump = std::thread::spawn(move || {
        for line in reader.lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let mut err = String::new();
    let t0 = Instant::now();
    loop {
        let line = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("the flight never got going");
        err.push_str(&line);
        err.push('\n');
        if line.contains("zulu: t =") && !line.contains("t =    0.00") {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "{err}");
    }
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("pids.json")).unwrap()).unwrap();
    let plant = p["plant"].as_i64().unwrap().to_string();
    assert!(Command::new("kill")
        .args(["-9", &plant])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    pump.join().unwrap();
    err.extend(rx.try_iter().map(|l| l + "\n"));
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(
        err.contains("plant was killed by SIGKILL (signal 9)"),
        "{err}"
    );
    assert!(err.contains("flight failed"), "{err}");
    let line = err
        .lines()
        .find(|l| l.contains("entering SAFE MODE"))
        .unwrap_or_else(|| panic!("no safe-mode report: {err}"));
    // "plant silent for N frames": the watchdog fires at the 3rd silent frame length.
    let n: u32 = line
        .split("silent for ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((3..=4).contains(&n), "detected after {n} frames: {line}");
    let fsw_stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fsw_stats.json")).unwrap())
            .unwrap();
    assert_eq!(fsw_stats["safe_mode_entries"], 1, "{fsw_stats}");
    let s = summary(&out);
    assert_eq!(s["completed"], false);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn iceoryx2_and_ros2_lockstep_flights_are_identical() {
    let (a, b) = (out_dir("x_iox2"), out_dir("x_ros2"));
    let oa = fly("nominal_iox2.toml", &a, &["run.duration_s=6"]);
    common::assert_short_flight(&oa, &a);
    // A domain of its own, so parallel ROS 2 tests never cross-deliver.
    let domain = format!("ros2.domain_id={}", 100 + std::process::id() % 100);
    let ob = fly(
        "nominal_ros2.toml",
        &b,
        &[
            "run.duration_s=6",
            &domain,
            "ros2.telemetry_rate_hz=25",
            "ros2.truth_rate_hz=20",
        ],
    );
    let err = stderr(&ob);
    common::assert_short_flight(&ob, &b);
    assert_eq!(summary(&b)["run"]["transport"], "ros2");
    // On the ROS 2 bus the ROS 2 side (on the bus node) publishes telemetry and truth at
    // their rates and the mirrors; the heartbeats stay the loop's (control traffic), so the
    // side publishes no /zulu/<node>/health of its own.
    let fsw = side_line(&err, "fsw");
    assert!(fsw.contains("/zulu/fsw_telemetry 150,"), "{fsw}");
    assert!(!fsw.contains("/health"), "{fsw}");
    let plant = side_line(&err, "plant");
    for want in ["/zulu/plant_truth 120,", "/zulu/imu 600,", "/clock 600,"] {
        assert!(plant.contains(want), "{want} not in {plant}");
    }
    assert!(!plant.contains("/health"), "{plant}");
    check_flight_csv(&b, 6.0);
    assert_same_flight_csv(
        &a,
        &b,
        "the same lockstep flight differs between iceoryx2 and ROS 2",
    );
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The two processes started by hand (no launcher, which would stop the run when one dies):
/// `kill -9` the FSW mid-flight, start a new one, and the plant picks it up again and
/// finishes the flight.
#[test]
fn a_restarted_fsw_is_picked_up_again() {
    use std::io::BufRead;
    let dir = out_dir("restart");
    let (out1, out2) = (dir.join("fsw1"), dir.join("fsw2"));
    std::fs::create_dir_all(&out1).unwrap();
    std::fs::create_dir_all(&out2).unwrap();
    // Long enough that the plant cannot finish before the kill: at lockstep speed a simulated
    // second takes ~1 ms, and the plant's progress line reaches stderr up to the event log's
    // idle wait (10 ms) late; a 12 s flight was often over by the time `t = 4.00` was read.
    let sets: Vec<String> = [
        "run.duration_s=120",
        "run.lockstep_frame_timeout_ms=30",
        "run.progress_period_s=4",
        "cores.fsw_core=-1",
        "cores.plant_core=-1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cfg = zulu_harness::config::ZuluConfig::load(&config("nominal_iox2.toml"), &sets).unwrap();
    // Each process reads its own resolved file, as `zulu fly` writes them.
    let fsw_cfg = dir.join("fsw_config.toml");
    std::fs::write(&fsw_cfg, cfg.fsw_process().to_toml().unwrap()).unwrap();
    let plant_cfg = dir.join("plant_config.toml");
    std::fs::write(&plant_cfg, cfg.plant_process().to_toml().unwrap()).unwrap();
    let prefix = zulu_bus::iox2::RunPrefix::unique();
    let bin = |name: &str| zulu().with_file_name(name);
    let start = |name: &str, out: &Path| {
        let cfg_path = if name == "fsw" { &fsw_cfg } else { &plant_cfg };
        Command::new(bin(name))
            .arg("--config")
            .arg(cfg_path)
            .arg("--out")
            .arg(out)
            .args(["--prefix", prefix.as_str()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let mut fsw1 = start("fsw", &out1);
    let mut plant = start("plant", &dir);
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let reader = std::io::BufReader::new(plant.stderr.take().unwrap());
    let pump = std::thread::spawn(move || {
        for line in reader.lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let mut log = String::new();
    let wait_for = |pat: &str, log: &mut String| loop {
        let line = rx
            .recv_timeout(Duration::from_secs(30))
            .unwrap_or_else(|_| panic!("no `{pat}` in: {log}"));
        log.push_str(&line);
        log.push('\n');
        if line.contains(pat) {
            break;
        }
    };
    wait_for("t =    4.00", &mut log);
    fsw1.kill().unwrap();
    let _ = fsw1.wait();
    wait_for("FSW silent", &mut log);
    let mut fsw2 = start("fsw", &out2);
    wait_for("FSW back", &mut log);
    let status = plant.wait().unwrap();
    pump.join().unwrap();
    let fsw2_status = fsw2.wait().unwrap();
    let fsw2_err = String::from_utf8_lossy(
        &fsw2
            .stderr
            .take()
            .map(|mut e| {
                let mut s = Vec::new();
                std::io::Read::read_to_end(&mut e, &mut s).unwrap();
                s
            })
            .unwrap_or_default(),
    )
    .into_owned();
    prefix.remove_files();
    assert!(status.success(), "{log}");
    assert!(fsw2_status.success(), "{fsw2_err}");
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plant_stats.json")).unwrap())
            .unwrap();
    assert_eq!(stats["peer_timeouts"], 1, "{stats}");
    assert_eq!(stats["peer_recoveries"], 1, "{stats}");
    assert_eq!(
        stats["frames"], 12000,
        "the whole flight was flown: {stats}"
    );
    assert_eq!(
        stats["held_frames"], 0,
        "lockstep never integrates without an answer: {stats}"
    );
    // The new FSW's command and heartbeat publishers were pinned in place of the dead one's
    // (iceoryx2's node monitor: its process is gone), once each.
    assert_eq!(stats["peer_repins"], 2, "{stats}");
    assert!(
        log.contains("its one successor is pinned (a restarted FSW)"),
        "{log}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The line in which `who`'s ROS 2 side says what it published.
fn side_line<'a>(err: &'a str, who: &str) -> &'a str {
    let head = format!("{who}: ROS 2 side published");
    err.lines()
        .find(|l| l.starts_with(&head))
        .unwrap_or_else(|| panic!("no '{head}' line in:\n{err}"))
}

#[test]
fn the_ros2_monitor_publishes_at_its_rates_and_changes_nothing() {
    let (a, b) = (out_dir("mon_off"), out_dir("mon_on"));
    let oa = fly("nominal_iox2.toml", &a, &["run.duration_s=4"]);
    common::assert_short_flight(&oa, &a);
    let domain = format!("ros2.domain_id={}", 10 + std::process::id() % 80);
    let ob = fly(
        "nominal_iox2.toml",
        &b,
        &[
            "run.duration_s=4",
            "ros2.monitor=true",
            "ros2.telemetry_rate_hz=25",
            "ros2.truth_rate_hz=20",
            "ros2.imu_rate_hz=50",
            "ros2.clock_rate_hz=100",
            &domain,
        ],
    );
    let err = stderr(&ob);
    common::assert_short_flight(&ob, &b);
    // 400 frames of 10 ms: each rate's count of sim-time periods, exactly (decimation is by
    // sim time); heartbeats every 10 frames plus the start and finish ones.
    let fsw = side_line(&err, "fsw");
    assert!(fsw.contains("/zulu/fsw_telemetry 100,"), "{fsw}");
    assert!(fsw.contains("(0 refused, 0 dropped at the tap)"), "{fsw}");
    let plant = side_line(&err, "plant");
    for want in [
        "/zulu/imu 200,",
        "/zulu/nav/velocity_ned 200,",
        "/clock 400,",
        "/zulu/plant_truth 80,",
        "(0 refused, 0 dropped at the tap)",
    ] {
        assert!(plant.contains(want), "{want} not in {plant}");
    }
    for line in [fsw, plant] {
        let health = line
            .split("/health ")
            .nth(1)
            .and_then(|s| s.split(',').next());
        let diagnostics = line
            .split("/diagnostics ")
            .nth(1)
            .and_then(|s| s.split(' ').next());
        assert_eq!(
            health, diagnostics,
            "one /diagnostics per heartbeat: {line}"
        );
        let n: u64 = health.unwrap().parse().unwrap();
        assert!((40..=45).contains(&n), "{line}");
    }
    assert_same_flight_csv(&a, &b, "the monitor changed the flight");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// What a forger in the test process sent into a flight, per topic.
#[derive(Debug, Default, Clone, Copy)]
struct Forged {
    frames: u64,
    plant_health: u64,
    commands: u64,
    fsw_health: u64,
}

/// Frames and commands forged per batch, numbered ahead of the flight.
const FORGED_AHEAD: u64 = 5;
/// Batches a forger sends, one per frame of the flight it sees go by.
const FORGED_BATCHES: u32 = 20;

/// Forges into a running lockstep flight from the test process, on nodes named like the
/// genuine ones (`plant_node` "plant", `fsw_node` "fsw"), once `watch` (an open subscriber on
/// the plant's heartbeats: watching a topic a handshake counts subscribers of would let that
/// side start early) has seen the flight at frame `from_seq`. Per heartbeat it sees go by:
/// sensor frames numbered ahead of the plant's (so they arrive before the genuine ones),
/// pitched 0.3 rad nose-up (flown, they would steer the vehicle into a Q-alpha far beyond its
/// limits), the plant's `Health { state: FINISHED }` as from the plant node (would end the
/// FSW's mission), actuator commands for those frames with `cutoff` (would end the flight at
/// once) and the FSW's FINISHED as from the FSW node. Returns what it sent and its endpoints (to be kept open until the flight is
/// over); `None` if the flight never reached `from_seq`.
fn forge<N: zulu_bus::BusNode>(
    plant_node: &mut N,
    fsw_node: &mut N,
    mut watch: impl FnMut() -> Option<zulu_msgs::Health>,
    from_seq: u64,
) -> Option<(Forged, Box<dyn std::any::Any>)>
where
    N::Pub<zulu_msgs::SensorFrame>: 'static,
    N::Pub<zulu_msgs::Health>: 'static,
    N::Pub<zulu_msgs::ActuatorCommand>: 'static,
{
    use zulu_bus::{Publisher, Topic};
    use zulu_msgs::{ActuatorCommand, Health, NodeId, NodeState, SensorFrame, Time};
    const FRAME_S: f64 = 0.01;
    // The frame the flight is at, from the newest heartbeat stamped after frame `after` (the
    // forger's own FINISHED heartbeats, stamped at the frame they were sent in, come back to
    // its watch too).
    let mut now = |timeout: Duration, after: Option<u64>| -> Option<u64> {
        let t0 = Instant::now();
        let mut newest = None;
        while t0.elapsed() < timeout {
            while let Some(h) = watch() {
                let k = (h.stamp.as_secs_f64() / FRAME_S).round() as u64;
                newest = newest.max(Some(k));
            }
            if newest > after {
                return newest;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        None
    };
    // The pins are made at the handshake: publish nothing before the flight is under way.
    let mut at = now(Duration::from_secs(60), None)?;
    while at < from_seq {
        at = now(Duration::from_secs(10), Some(at))?;
    }
    let mut frames = plant_node
        .publisher::<SensorFrame>(Topic::SensorFrame)
        .ok()?;
    let mut plant_health = plant_node.publisher::<Health>(Topic::PlantHealth).ok()?;
    let mut commands = fsw_node
        .publisher::<ActuatorCommand>(Topic::ActuatorCommand)
        .ok()?;
    let mut fsw_health = fsw_node.publisher::<Health>(Topic::FswHealth).ok()?;
    let finished = |node: NodeId, k: u64| Health {
        seq: 1 << 40,
        stamp: Time::from_secs_f64(k as f64 * FRAME_S),
        node: node as u8,
        state: NodeState::Finished as u8,
        ..Health::default()
    };
    let mut sent = Forged::default();
    for _ in 0..FORGED_BATCHES {
        for i in 1..=FORGED_AHEAD {
            let seq = at + i;
            let stamp = Time::from_secs_f64(seq as f64 * FRAME_S);
            let mut f = SensorFrame {
                seq,
                stamp,
                stage: 1,
                nav_alt_ft: 43_000.0,
                nav_vel_ned_ft_s: [800.0, 0.0, 0.0],
                ..SensorFrame::default()
            };
            f.nav_euler_rad[1] = 0.3;
            sent.frames += u64::from(frames.publish(&f).is_ok());
            let cmd = ActuatorCommand {
                seq,
                stamp,
                cutoff: zulu_msgs::Flag::TRUE,
                gimbal_pitch_cmd_rad: [0.1; 3],
                phase: 5,
                ..ActuatorCommand::default()
            };
            sent.commands += u64::from(commands.publish(&cmd).is_ok());
        }
        let beat = finished(NodeId::Plant, at);
        sent.plant_health += u64::from(plant_health.publish(&beat).is_ok());
        let beat = finished(NodeId::Fsw, at);
        sent.fsw_health += u64::from(fsw_health.publish(&beat).is_ok());
        // The next batch once the flight has moved on (its end ends the forging).
        match now(Duration::from_secs(5), Some(at)) {
            Some(k) => at = k,
            None => break,
        }
    }
    Some((sent, Box::new((frames, plant_health, commands, fsw_health))))
}

/// Starts `zulu fly` on `cfg` with `sets`, its output collected by a thread (so a full pipe
/// never stalls the flight while the test forges).
fn fly_in_background(cfg: &str, out: &Path, sets: &[String]) -> std::thread::JoinHandle<Output> {
    let mut cmd = Command::new(zulu());
    cmd.arg("fly").arg(config(cfg)).arg("--out").arg(out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    let child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run zulu");
    std::thread::spawn(move || child.wait_with_output().expect("zulu's output"))
}

fn stats_json(out: &Path, who: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join(format!("{who}_stats.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Each forged topic was counted as foreign by its receiver, at least once (every forged
/// sample that reached it; a receiver's buffer of 16 per publisher may drop the oldest under
/// load) and never more than the forger sent.
fn assert_foreign_counted(out: &Path, sent: Forged) {
    let (fsw, plant) = (stats_json(out, "fsw"), stats_json(out, "plant"));
    for (stats, topic, n) in [
        (&fsw, "sensor_frame", sent.frames),
        (&fsw, "plant_health", sent.plant_health),
        (&plant, "actuator_command", sent.commands),
        (&plant, "fsw_health", sent.fsw_health),
    ] {
        let counted = stats["foreign_samples"][topic].as_u64().unwrap();
        assert!(
            (1..=n).contains(&counted),
            "{topic}: {counted} foreign samples counted of {n} forged: {stats}"
        );
    }
    assert_eq!(plant["rejected_total"], 0, "{plant}");
    assert_eq!(plant["insertion_time_s"], serde_json::Value::Null);
    assert_eq!(fsw["end_reason"], "plant finished the flight", "{fsw}");
    let s = summary(out);
    assert_eq!(s["rejected_frames"], 0, "{s}");
    assert_eq!(s["fsw_safe_mode_cycles"], 0, "{s}");
}

/// The flight forged into is paced (10x real time: 3 s of wall clock for the forger to act
/// in; pacing changes nothing in a lockstep flight) and as long as the untouched one.
const FORGED_FLIGHT_SETS: [&str; 2] = ["run.duration_s=30", "run.lockstep_speedup_max=10"];

/// Forged samples from another process on the iceoryx2 bus (the test process, on nodes named
/// "plant" and "fsw", after the start-up handshake) change nothing: flight.csv is byte for
/// byte the untouched flight's, and each forged topic is counted as foreign.
#[test]
fn forged_samples_from_another_process_change_nothing_over_iceoryx2() {
    let (calm, forged) = (out_dir("forged_calm_iox2"), out_dir("forged_iox2"));
    let o = fly("nominal_iox2.toml", &calm, &["run.duration_s=30"]);
    common::assert_short_flight(&o, &calm);
    let prefix = zulu_bus::iox2::RunPrefix::unique();
    let mut sets: Vec<String> = FORGED_FLIGHT_SETS.iter().map(|s| s.to_string()).collect();
    sets.push(format!("run.prefix={}", prefix.as_str()));
    let mut plant_node = zulu_bus::iox2::Iox2Node::open(&prefix, "plant").unwrap();
    let mut fsw_node = zulu_bus::iox2::Iox2Node::open(&prefix, "fsw").unwrap();
    let mut watch = plant_node
        .open_subscriber::<zulu_msgs::Health>(zulu_bus::Topic::PlantHealth)
        .unwrap();
    let flight = fly_in_background("nominal_iox2.toml", &forged, &sets);
    let forging = forge(
        &mut plant_node,
        &mut fsw_node,
        || {
            zulu_bus::Subscriber::try_recv(&mut watch)
                .ok()
                .flatten()
                .and_then(zulu_bus::Received::message)
        },
        200,
    );
    let o = flight.join().unwrap();
    let err = stderr(&o);
    let sent = forging.map(|(sent, endpoints)| {
        drop(endpoints);
        sent
    });
    drop((watch, plant_node, fsw_node));
    prefix.remove_files();
    common::assert_short_flight(&o, &forged);
    let sent = sent.expect("the flight never reached frame 200");
    assert_same_flight_csv(&calm, &forged, "the forged samples changed the flight");
    assert_foreign_counted(&forged, sent);
    assert!(
        err.contains("from a publisher other than the plant's pinned one was dropped"),
        "{err}"
    );
    assert!(
        err.contains("were dropped, never obeyed (fsw sensor_frame "),
        "{err}"
    );
    for d in [calm, forged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The same over the ROS 2 bus: after the handshake, nodes that merely call themselves
/// `/zulu/plant` and `/zulu/fsw` (the test process) publish forged frames, heartbeats and
/// commands; the pinned writers' GUIDs are not theirs, so nothing of it is obeyed and the
/// flight is byte for byte the untouched one (over iceoryx2: the same flight).
#[test]
fn forged_samples_from_nodes_named_like_the_peers_change_nothing_over_ros2() {
    use zulu_bus::ros2::{Ros2Config, Ros2Node};
    let (calm, forged) = (out_dir("forged_calm_ros2"), out_dir("forged_ros2"));
    let o = fly("nominal_iox2.toml", &calm, &["run.duration_s=30"]);
    common::assert_short_flight(&o, &calm);
    // A domain of its own (the other ROS 2 flights here use 100..=199).
    let domain = 202 + (std::process::id() % 8) as u16;
    let mut sets: Vec<String> = FORGED_FLIGHT_SETS.iter().map(|s| s.to_string()).collect();
    sets.push(format!("ros2.domain_id={domain}"));
    let mut plant_node = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
    let mut fsw_node = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut watch = plant_node
        .ros_subscriber::<zulu_msgs::Health>(zulu_bus::Topic::PlantHealth.name())
        .unwrap();
    let flight = fly_in_background("nominal_ros2.toml", &forged, &sets);
    let forging = forge(
        &mut plant_node,
        &mut fsw_node,
        || {
            watch
                .take()
                .ok()
                .flatten()
                .and_then(zulu_bus::Received::message)
        },
        200,
    );
    let o = flight.join().unwrap();
    let err = stderr(&o);
    common::assert_short_flight(&o, &forged);
    let (sent, endpoints) = forging.expect("the flight never reached frame 200");
    drop((endpoints, watch, plant_node, fsw_node));
    assert_same_flight_csv(&calm, &forged, "the forged samples changed the flight");
    assert_foreign_counted(&forged, sent);
    assert!(
        err.contains("were dropped, never obeyed (fsw sensor_frame "),
        "{err}"
    );
    for d in [calm, forged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// DDS Security (build with `--features zulu_tests/dds-security`): a lockstep flight over ROS 2 with
/// a keystore from make_keystore.sh, every participant authenticated and its traffic
/// encrypted, is byte for byte the same flight as over iceoryx2.
#[cfg(feature = "dds-security")]
#[test]
fn a_ros2_flight_over_dds_security_is_the_same_flight() {
    let (a, b) = (out_dir("sec_iox2"), out_dir("sec_ros2"));
    let ks = out_dir("sec_keystore");
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../msgs/bus/security/make_keystore.sh");
    let made = Command::new("bash").arg(&script).arg(&ks).output().unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let oa = fly("nominal_iox2.toml", &a, &["run.duration_s=6"]);
    common::assert_short_flight(&oa, &a);
    let domain = format!("ros2.domain_id={}", 100 + std::process::id() % 100);
    let keystore = format!("ros2.keystore={}", ks.display());
    let ob = fly(
        "nominal_ros2.toml",
        &b,
        &["run.duration_s=6", &domain, &keystore],
    );
    common::assert_short_flight(&ob, &b);
    assert_same_flight_csv(
        &a,
        &b,
        "the lockstep flight over DDS Security differs from the iceoryx2 one",
    );
    for d in [a, b, ks] {
        let _ = std::fs::remove_dir_all(d);
    }
}
