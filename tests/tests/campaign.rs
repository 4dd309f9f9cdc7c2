//! `zulu campaign` end to end (docs/campaigns.md): shards merged give the unsharded report, a
//! flight re-flies bit for bit from the command the campaign wrote, Ctrl-C stops it cleanly
//! and the same command resumes it, a hung flight times out while the campaign goes on, a
//! draw out of range refuses the campaign before anything flies, and the first 50 flights of
//! the shipped dispersion campaign.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::{config, out_dir, zulu};

/// A spec in `dir` flying `flights` short flights of the nominal config, with `extra` (more
/// `[[disperse]]` entries or top-level keys) appended.
fn write_spec(dir: &Path, flights: u64, extra: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let spec = dir.join("spec.toml");
    let text = format!(
        "base = {base:?}\nflights = {flights}\nmaster_seed = 99\n{extra}\n\
         [[disperse]]\nkey = \"plant.dispersions.thrust_scale[0]\"\ndist = \"normal\"\nmean = 1.0\nsd = 0.01\nmin = 0.97\nmax = 1.03\n\
         [[disperse]]\nkey = \"plant.dispersions.aero_scale[4]\"\ndist = \"uniform\"\nmin = 0.8\nmax = 1.2\n\
         [[disperse]]\nkey = \"plant.wind.turbulence.enabled\"\ndist = \"choice\"\nvalues = [true, false]\n\
         [[disperse]]\nkey = \"plant.wind.turbulence.seed\"\ndist = \"seed\"\n",
        base = config("nominal_iox2.toml").display().to_string(),
    );
    std::fs::write(&spec, text).unwrap();
    spec
}

/// `[[disperse]]` of a fixed flight length (s of sim time).
fn duration(s: f64) -> String {
    format!("[[disperse]]\nkey = \"run.duration_s\"\ndist = \"list\"\nvalues = [{s:?}]\n")
}

fn campaign(spec: &Path, out: &Path, args: &[&str]) -> Output {
    Command::new(zulu())
        .arg("campaign")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .expect("run zulu campaign")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(path: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&t).unwrap()
}

/// A flight's `result.json` without its wall time (execution data).
fn result_without_wall(dir: &Path, flight: u64) -> serde_json::Value {
    let mut r = json(&dir.join(format!("flights/{flight:06}/result.json")));
    r.as_object_mut().unwrap().remove("wall_time_s");
    r
}

#[test]
fn four_shards_merged_give_the_unsharded_report() {
    let d = out_dir("campaign", "shards");
    let spec = write_spec(&d, 8, &duration(20.0));
    let whole = d.join("whole");
    let o = campaign(&spec, &whole, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // Four shards as four processes, as a cluster's job array runs them.
    let shards: Vec<PathBuf> = (0..4).map(|i| d.join(format!("shard{i}"))).collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Command::new(zulu())
                .arg("campaign")
                .arg(&spec)
                .arg("--out")
                .arg(s)
                .arg("--shard")
                .arg(format!("{i}/4"))
                .arg("-j")
                .arg("1")
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    }
    // A shard's report covers its own flights.
    let s1 = json(&shards[1].join("campaign.json"));
    assert_eq!(s1["flights_planned"], 2);
    let merged = d.join("merged");
    let o = Command::new(zulu())
        .args(["campaign", "merge"])
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    for f in ["campaign.json", "campaign.md"] {
        let (a, b) = (
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(merged.join(f)).unwrap(),
        );
        assert_eq!(
            a, b,
            "{f}: merged shards differ from the unsharded campaign"
        );
    }
    for i in 0..8 {
        assert_eq!(
            result_without_wall(&whole, i),
            result_without_wall(&merged, i)
        );
    }
    let rep = json(&whole.join("campaign.json"));
    assert_eq!(rep["flights_reported"], 8);
    assert_eq!(rep["outcomes"]["burnout_before_target"]["count"], 8);
    // The flights really differ: the draws reach the flights.
    let maxq: Vec<f64> = (0..8)
        .map(|i| {
            result_without_wall(&whole, i)["metrics"]["maxq_psf"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(maxq.windows(2).any(|w| w[0] != w[1]), "{maxq:?}");
    for f in ["perigee_apogee.png", "hist_perigee_km.png"] {
        assert!(whole.join("figures").join(f).is_file(), "{f}");
    }
    // Merging a shard of another campaign is refused.
    let other_spec = write_spec(&d.join("other"), 8, &duration(10.0));
    let other = d.join("other_shard");
    let o = campaign(&other_spec, &other, &["--shard", "0/4"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let o = Command::new(zulu())
        .args(["campaign", "merge"])
        .arg(&shards[1])
        .arg(&other)
        .arg("--out")
        .arg(d.join("bad_merge"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("not the same campaign"), "{}", err(&o));
    // A merge of three of the four shards reports the missing flights and exits 1.
    let o = Command::new(zulu())
        .args(["campaign", "merge"])
        .args(&shards[..3])
        .arg("--out")
        .arg(d.join("partial"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let rep = json(&d.join("partial/campaign.json"));
    assert_eq!(rep["missing"], serde_json::json!([3, 7]));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_flight_reflies_bit_for_bit_from_the_command_the_campaign_wrote() {
    let d = out_dir("campaign", "refly");
    let spec = write_spec(&d, 3, &duration(30.0));
    let out = d.join("c");
    let o = campaign(&spec, &out, &["--keep-records"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let r = json(&out.join("flights/000002/result.json"));
    let refly = r["refly"].as_str().unwrap();
    assert_eq!(
        refly,
        "zulu fly flights/000002/flight.toml --out refly/000002"
    );
    // The command as written, from the campaign directory.
    let mut words = refly.split_whitespace();
    assert_eq!(words.next(), Some("zulu"));
    let o = Command::new(zulu())
        .args(words)
        .current_dir(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(4), "{}", err(&o));
    let (a, b) = (
        std::fs::read(out.join("flights/000002/flight.csv")).unwrap(),
        std::fs::read(out.join("refly/000002/flight.csv")).unwrap(),
    );
    assert!(a == b && !a.is_empty(), "the re-flown flight.csv differs");
    // A lean flight has no mcap and no plots; the re-fly has all outputs.
    assert!(!out.join("flights/000002/flight.mcap").exists());
    assert!(out.join("refly/000002/flight.mcap").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// Whether process `pid` still exists.
fn alive(pid: i64) -> bool {
    // SAFETY: signal 0 only checks that the process exists.
    unsafe { libc::kill(pid as libc::pid_t, 0) == 0 }
}

/// Every `plant` and `fsw` pid the flights of `dir` recorded.
fn flight_pids(dir: &Path) -> Vec<i64> {
    let mut pids = Vec::new();
    for f in flight_dirs(dir) {
        if let Ok(t) = std::fs::read_to_string(f.join("pids.json")) {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap();
            pids.extend(["plant", "fsw"].iter().filter_map(|k| v[k].as_i64()));
        }
    }
    pids
}

/// The iceoryx2 prefixes the summaries of `flight_dirs` name (a flight without a summary
/// yet names none).
fn summary_prefixes(flight_dirs: &[PathBuf]) -> Vec<String> {
    flight_dirs
        .iter()
        .filter_map(|p| {
            let s = std::fs::read_to_string(p.join("summary.json")).ok()?;
            let v: serde_json::Value = serde_json::from_str(&s).ok()?;
            v["run"]["prefix"].as_str().map(str::to_string)
        })
        .collect()
}

/// The flight directories of the campaign in `dir`.
fn flight_dirs(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir.join("flights"))
        .map(|rd| rd.filter_map(|e| Some(e.ok()?.path())).collect())
        .unwrap_or_default()
}

/// Entries of /dev/shm (and iceoryx2's directory in it) naming one of `prefixes`.
fn shm_left(prefixes: &[String]) -> Vec<String> {
    let mut left = Vec::new();
    for d in ["/dev/shm", "/dev/shm/zulu_iceoryx2"] {
        let Ok(rd) = std::fs::read_dir(d) else {
            continue;
        };
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if prefixes.iter().any(|p| name.contains(p.as_str())) {
                left.push(name);
            }
        }
    }
    left
}

#[test]
fn ctrl_c_stops_every_flight_cleanly_and_the_same_command_resumes() {
    let d = out_dir("campaign", "ctrl_c");
    // Paced flights (60 s of sim at 100x: ~0.6 s each) so that some are in flight at the
    // signal.
    let extra = format!(
        "{}[[disperse]]\nkey = \"run.lockstep_speedup_max\"\ndist = \"list\"\nvalues = [100.0]\n",
        duration(60.0)
    );
    let spec = write_spec(&d, 8, &extra);
    let out = d.join("c");
    let mut child = Command::new(zulu())
        .arg("campaign")
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let first = out.join("flights/000000/result.json");
    let t0 = Instant::now();
    while !first.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no flight finished"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: SIGINT to our own child, as Ctrl-C sends it.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let t_sig = Instant::now();
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert!(
        t_sig.elapsed() < Duration::from_secs(30),
        "took {:?} to stop",
        t_sig.elapsed()
    );
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("SIGINT received"), "{stderr}");
    assert!(stderr.contains("run the same command again"), "{stderr}");
    let rep = json(&out.join("campaign.json"));
    let missing = rep["missing"].as_array().unwrap().len();
    assert!(missing > 0 && missing < 8, "{rep}");
    // No orphans: every plant and fsw any flight started is gone, and their shared memory.
    let pids = flight_pids(&out);
    assert!(!pids.is_empty());
    for p in &pids {
        assert!(!alive(*p), "process {p} of a stopped flight still runs");
    }
    let prefixes = summary_prefixes(&flight_dirs(&out));
    assert!(shm_left(&prefixes).is_empty(), "{:?}", shm_left(&prefixes));
    let before = json(&first);
    // The same command flies only the flights left.
    let o = campaign(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("done already"), "{}", err(&o));
    let rep = json(&out.join("campaign.json"));
    assert_eq!(rep["flights_reported"], 8, "{rep}");
    assert_eq!(rep["missing"], serde_json::json!([]));
    assert_eq!(json(&first), before, "a finished flight was flown again");
    // A different spec in the same directory is refused.
    let other = write_spec(&d.join("other"), 8, &duration(5.0));
    let o = campaign(&other, &out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("not the same campaign"), "{}", err(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_hung_flight_is_stopped_at_the_timeout_and_the_campaign_goes_on() {
    let d = out_dir("campaign", "timeout");
    // Flight 0 paced at real time (20 s of sim: 20 s of wall), flight 1 unpaced.
    let extra = format!(
        "flight_timeout_s = 2.0\n{}[[disperse]]\nkey = \"run.lockstep_speedup_max\"\ndist = \"list\"\nvalues = [1.0, 0.0]\n",
        duration(20.0)
    );
    let spec = write_spec(&d, 2, &extra);
    let out = d.join("c");
    let t0 = Instant::now();
    let o = campaign(&spec, &out, &["-j", "1"]);
    assert!(t0.elapsed() < Duration::from_secs(15), "{:?}", t0.elapsed());
    // failed_runs_max (0) is broken: exit 7.
    assert_eq!(o.status.code(), Some(7), "{}", err(&o));
    let r0 = json(&out.join("flights/000000/result.json"));
    assert_eq!(r0["outcome"], "timeout", "{r0}");
    assert!(
        r0["error"].as_str().unwrap().contains("flight_timeout_s"),
        "{r0}"
    );
    let r1 = json(&out.join("flights/000001/result.json"));
    assert_eq!(r1["outcome"], "burnout_before_target", "{r1}");
    for p in flight_pids(&out) {
        assert!(!alive(p), "process {p} of the stopped flight still runs");
    }
    let rep = json(&out.join("campaign.json"));
    assert_eq!(rep["failing_flights"][0]["outcome"], "timeout");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_spec_or_a_draw_out_of_range_is_refused_before_anything_flies() {
    let d = out_dir("campaign", "refused");
    let cases = [
        // sd 1 with no clip: some flight draws a thrust scale outside 0.5 ..= 1.5.
        (
            "[[disperse]]\nkey = \"plant.dispersions.thrust_scale[1]\"\ndist = \"normal\"\nmean = 1.0\nsd = 1.0\n",
            &["plant.dispersions.thrust_scale", "allowed", "narrow or clip the distribution"][..],
        ),
        (
            "[[disperse]]\nkey = \"plant.dispersions.no_such_key\"\ndist = \"uniform\"\nmin = 0.0\nmax = 1.0\n",
            &["disperse[0].key", "not a key of the launch config", "unknown field `no_such_key`"][..],
        ),
        (
            "[[disperse]]\nkey = \"plant.dispersions.thrust_scale[7]\"\ndist = \"uniform\"\nmin = 0.9\nmax = 1.0\n",
            &["the array has 3 elements"][..],
        ),
        (
            "[[disperse]]\nkey = \"fsw.rate_hz\"\ndist = \"uniform\"\nmin = 50.0\nmax = 100.0\n",
            &["holds an integer"][..],
        ),
    ];
    for (n, (disperse, wants)) in cases.iter().enumerate() {
        let dir = d.join(format!("case{n}"));
        std::fs::create_dir_all(&dir).unwrap();
        let spec = dir.join("spec.toml");
        std::fs::write(
            &spec,
            format!(
                "base = {:?}\nflights = 200\nmaster_seed = 1\n{disperse}",
                config("nominal_iox2.toml").display().to_string()
            ),
        )
        .unwrap();
        let out = dir.join("c");
        let o = campaign(&spec, &out, &[]);
        assert_eq!(o.status.code(), Some(2), "{}", err(&o));
        for w in *wants {
            assert!(err(&o).contains(w), "case {n}: wanted {w:?} in {}", err(&o));
        }
        assert!(!out.join("flights").exists(), "case {n}: something flew");
    }
    let o = campaign(
        &d.join("case0/spec.toml"),
        &d.join("x"),
        &["--shard", "4/4"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("--shard"), "{}", err(&o));
    // An --out that is a file, and a merge of a directory that is no campaign's.
    let file = d.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let ok = write_spec(&d.join("ok"), 1, &duration(1.0));
    let o = campaign(&ok, &file, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("is not a directory"), "{}", err(&o));
    let o = Command::new(zulu())
        .args(["campaign", "merge"])
        .arg(&d)
        .arg("--out")
        .arg(d.join("m"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("not a campaign directory"), "{}", err(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// The shipped dispersion campaign at reduced size (docs/campaigns.md has the full one):
/// every flight runs to a mission outcome, none loses control, and the report is complete.
/// The orbit criterion is the guidance work's (the campaign exits 7 until it is met).
#[test]
fn the_first_50_flights_of_the_dispersion_campaign_run_to_a_report() {
    let out = out_dir("campaign", "dispersed50");
    let o = campaign(
        &config("campaigns/dispersed.toml"),
        &out,
        &["--flights", "50"],
    );
    let e = err(&o);
    assert!(matches!(o.status.code(), Some(0 | 7)), "{e}");
    let rep = json(&out.join("campaign.json"));
    assert_eq!(rep["flights_reported"], 50, "{e}");
    assert_eq!(rep["missing"], serde_json::json!([]));
    let failed_runs = rep["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "failed_runs_max")
        .unwrap();
    assert_eq!(failed_runs["met"], true, "{failed_runs}");
    assert_eq!(rep["outcomes"]["loss_of_control"]["count"], 0, "{e}");
    eprintln!("{e}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A campaign sweeps faults like any other key: a list of fault lists, one per flight.
#[test]
fn a_campaign_sweeps_faults_like_any_other_key() {
    let d = out_dir("campaign", "faults");
    let extra = format!(
        "{}[[disperse]]\nkey = \"plant.faults\"\ndist = \"list\"\nvalues = [[], [{{kind = \"engine_out\", slot = 1, start_s = 7.0}}]]\n",
        duration(12.0)
    );
    let spec = write_spec(&d, 2, &extra);
    let out = d.join("c");
    let o = campaign(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let s0 = json(&out.join("flights/000000/summary.json"));
    let s1 = json(&out.join("flights/000001/summary.json"));
    assert_eq!(s0["faults"]["injected"], serde_json::json!([]));
    assert_eq!(s1["faults"]["injected"][0]["kind"], "engine_out");
    let r1 = json(&out.join("flights/000001/result.json"));
    let drawn = r1["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["key"] == "plant.faults")
        .unwrap();
    assert_eq!(drawn["value"][0]["kind"], "engine_out");
    let _ = std::fs::remove_dir_all(&d);
}

/// A flight that fails to run (here: a real-time flight whose 1 us compute budget breaks)
/// is recorded `aborted` with what zulu fly said, the campaign goes on, and the report names
/// no directory (a merged report is byte for byte the unsharded one).
#[test]
fn a_failed_flight_is_recorded_with_its_cause_and_the_report_names_no_directory() {
    let d = out_dir("campaign", "aborted");
    let extra = format!(
        "{}[[disperse]]\nkey = \"run.mode\"\ndist = \"list\"\nvalues = [\"realtime\"]\n\
         [[disperse]]\nkey = \"timing.compute_budget_us\"\ndist = \"list\"\nvalues = [1.0]\n",
        duration(1.0)
    );
    let spec = write_spec(&d, 1, &extra);
    let out = d.join("c");
    let o = campaign(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(7), "{}", err(&o));
    assert!(err(&o).contains("one at a time"), "{}", err(&o));
    let r = json(&out.join("flights/000000/result.json"));
    assert_eq!(r["outcome"], "aborted", "{r}");
    let why = r["error"].as_str().unwrap();
    assert!(why.contains("budget"), "{why}");
    // The failed flight keeps its records.
    assert!(out.join("flights/000000/flight.csv").is_file());
    let report = std::fs::read_to_string(out.join("campaign.json")).unwrap();
    assert!(report.contains("flights/000000"), "{report}");
    assert!(!report.contains(d.to_str().unwrap()), "{report}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A campaign killed outright (SIGKILL: no handler runs) leaves no flight behind: each
/// `zulu fly` child gets its parent-death signal and stops its processes as on Ctrl-C.
#[test]
fn a_killed_campaign_leaves_no_process_and_no_shared_memory() {
    let d = out_dir("campaign", "sigkill");
    let extra = format!(
        "{}[[disperse]]\nkey = \"run.lockstep_speedup_max\"\ndist = \"list\"\nvalues = [10.0]\n",
        duration(60.0)
    );
    let spec = write_spec(&d, 4, &extra);
    let out = d.join("c");
    let mut child = Command::new(zulu())
        .arg("campaign")
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Until both running flights have started their processes.
    let t0 = Instant::now();
    while flight_pids(&out).len() < 4 {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the flights did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let pids = flight_pids(&out);
    let t1 = Instant::now();
    while pids.iter().any(|p| alive(*p)) {
        assert!(
            t1.elapsed() < Duration::from_secs(30),
            "processes of the killed campaign's flights still run: {pids:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // Each stopped `zulu fly` writes its summary (with its iceoryx2 prefix) as it ends.
    let started: Vec<PathBuf> = flight_dirs(&out)
        .into_iter()
        .filter(|p| p.join("pids.json").exists())
        .collect();
    let mut prefixes = summary_prefixes(&started);
    while prefixes.len() < started.len() {
        assert!(
            t1.elapsed() < Duration::from_secs(60),
            "the stopped flights wrote no summary"
        );
        std::thread::sleep(Duration::from_millis(50));
        prefixes = summary_prefixes(&started);
    }
    assert!(shm_left(&prefixes).is_empty(), "{:?}", shm_left(&prefixes));
    assert!(!out.join("flights/000000/result.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}
