//! Bad launch configs are refused with the file, the key and what is allowed; the shipped
//! configs load; `--set` takes the same keys through the same checks.

mod common;

use std::path::{Path, PathBuf};

use zulu_harness::config::{ConfigError, Mode, Transport, ZuluConfig};

fn configs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch_configs")
}

fn refuse(text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match ZuluConfig::parse(text, Path::new("bad.toml"), &sets) {
        Ok(c) => panic!("accepted: {c:?}"),
        Err(e) => e.to_string(),
    }
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

#[test]
fn shipped_configs_load_and_say_what_they_are() {
    let load =
        |f: &str| ZuluConfig::load(&configs_dir().join(f), &[]).unwrap_or_else(|e| panic!("{e}"));
    let a = load("nominal_iox2.toml");
    assert_eq!(
        (a.run.transport, a.run.mode),
        (Transport::Iceoryx2, Mode::Lockstep)
    );
    let b = load("nominal_ros2.toml");
    assert_eq!(
        (b.run.transport, b.run.mode),
        (Transport::Ros2, Mode::Lockstep)
    );
    let c = load("realtime_iox2.toml");
    assert_eq!(
        (
            c.run.mode,
            c.fsw.rate_hz,
            c.cores.fsw_core,
            c.cores.plant_core
        ),
        (Mode::Realtime, 100, 1, 0)
    );
    assert!(c.cores.sched_fifo);
}

#[test]
fn unknown_keys_and_tables_are_named() {
    has(
        &refuse("[run]\ndurations_s = 3\n", &[]),
        &["bad.toml", "run.durations_s", "unknown field", "duration_s"],
    );
    has(
        &refuse("[fsw]\nrate = 100\n", &[]),
        &["bad.toml", "fsw.rate", "rate_hz"],
    );
    has(
        &refuse("[plant.wind.turbulence]\nsigma = 3\n", &[]),
        &["bad.toml", "plant.wind", "sigma"],
    );
    has(
        &refuse("[engine]\nx = 1\n", &[]),
        &[
            "bad.toml",
            "[engine]",
            "run, fsw, plant, timing, ros2, cores",
        ],
    );
}

#[test]
fn wrong_types_name_their_key() {
    has(
        &refuse("[run]\nduration_s = \"long\"\n", &[]),
        &["bad.toml", "run.duration_s", "invalid type"],
    );
    has(
        &refuse("[run]\ntransport = \"can\"\n", &[]),
        &["run.transport", "iceoryx2", "ros2"],
    );
    has(
        &refuse("[cores]\nsched_fifo = 1\n", &[]),
        &["cores.sched_fifo", "bool"],
    );
    has(&refuse("[fsw]\nrate_hz = 99.5\n", &[]), &["fsw.rate_hz"]);
}

#[test]
fn out_of_range_values_say_what_is_allowed() {
    has(
        &refuse("[run]\nduration_s = -5\n", &[]),
        &["bad.toml", "run.duration_s", "-5", "0.01 ..= 2000 s"],
    );
    has(
        &refuse("[run]\npeer_timeout_frames = 0\n", &[]),
        &["run.peer_timeout_frames", "1 ..= 1000"],
    );
    has(
        &refuse("[timing]\ninject_stall_ms = 5000\n", &[]),
        &["timing.inject_stall_ms", "0 ..= 1000 ms"],
    );
    has(
        &refuse("[timing]\nfsw_lead_us = 9000\n", &[]),
        &["timing.fsw_lead_us", "9000", "0 ..= 5000 us"],
    );
    // At 400 Hz a frame is 2.5 ms: the lead may be at most half of it.
    has(
        &refuse("[timing]\nfsw_lead_us = 2000\n", &["fsw.rate_hz=400"]),
        &[
            "timing.fsw_lead_us",
            "2000",
            "0 ..= 1250 us (at most half a frame)",
        ],
    );
    has(
        &refuse("[timing]\npoll_spin_us = -1\n", &[]),
        &["timing.poll_spin_us", "0 ..= 10000 us"],
    );
    has(
        &refuse("[cores]\nfsw_core = 64\n", &[]),
        &["cores.fsw_core", "64"],
    );
    has(
        &refuse("[cores]\nlockstep_nice = -21\n", &[]),
        &["cores.lockstep_nice", "-21", "-20 ..= 19"],
    );
    has(
        &refuse("[ros2]\ndomain_id = 300\n", &[]),
        &["ros2.domain_id", "232"],
    );
    has(
        &refuse("[ros2]\nkeystore = \"/nonexistent/zulu_keystore\"\n", &[]),
        &["ros2.keystore", "enclaves/zulu/plant", "make_keystore.sh"],
    );
    has(
        &refuse("[run]\nprefix = \"a/b\"\n", &[]),
        &["run.prefix", "[A-Za-z0-9_-]"],
    );
    has(
        &refuse("[ros2]\nground_commands = 1\n", &[]),
        &["ros2.ground_commands", "bool"],
    );
    has(
        &refuse("[fsw]\nground_command_max_age_s = 0\n", &[]),
        &["`fsw.ground_command_max_age_s` = 0", "allowed (0.0, 600.0]"],
    );
    // The libraries' own ranges, in the shape of every other table: the full dotted key,
    // the value, what is allowed.
    has(
        &refuse("[fsw]\nrate_hz = 1000\n", &[]),
        &["bad.toml", "key `fsw.rate_hz` = 1000", "allowed 50..=400"],
    );
    has(
        &refuse("[plant]\nsubstep_s = 0.5\n", &[]),
        &["bad.toml", "key `plant.substep_s` = 0.5", "0.01"],
    );
    // Nested keys by their full dotted path, and the known key an unknown one is closest to.
    has(
        &refuse("[fsw.limits]\ngyro_max_rad_s = \"fast\"\n", &[]),
        &["bad.toml", "`fsw.limits.gyro_max_rad_s`"],
    );
    has(
        &refuse("[fsw.limits]\ngyro_max = 2.0\n", &[]),
        &["`fsw.limits.gyro_max`", "did you mean `gyro_max_rad_s`?"],
    );
    has(
        &refuse("[run]\ndurations_s = 3\n", &[]),
        &["did you mean `duration_s`?"],
    );
}

#[test]
fn set_overrides_take_the_same_keys_and_checks() {
    let text = std::fs::read_to_string(configs_dir().join("nominal_iox2.toml")).unwrap();
    let file = Path::new("nominal_iox2.toml");
    let sets = [
        "run.duration_s=20".to_string(),
        "fsw.rate_hz=200".to_string(),
        "run.mode=realtime".to_string(),
    ];
    let c = ZuluConfig::parse(&text, file, &sets).unwrap();
    assert_eq!(
        (c.run.duration_s, c.fsw.rate_hz, c.run.mode),
        (20.0, 200, Mode::Realtime)
    );
    has(
        &refuse(&text, &["run.duration_s=abc"]),
        &["run.duration_s", "(from --set)", "invalid type"],
    );
    has(
        &refuse(&text, &["run.duraton_s=3"]),
        &["run.duraton_s", "(from --set)", "unknown field"],
    );
    has(
        &refuse(&text, &["run.duration_s=1e9"]),
        &["run.duration_s", "0.01 ..= 2000 s"],
    );
    has(
        &refuse(&text, &["duration_s=3"]),
        &["--set duration_s=3", "TABLE.KEY"],
    );
    has(&refuse(&text, &["run.duration_s"]), &["KEY=VALUE"]);
    // An unknown table is the argument's fault, not the file's.
    let e = refuse(&text, &["zzz.a=1"]);
    has(
        &e,
        &["--set zzz.a=1", "unknown table `zzz`", "run, fsw, plant"],
    );
    assert!(!e.contains("nominal_iox2.toml"), "{e}");
    // A number TOML cannot hold is named as such, not read as a string of the wrong type.
    for big in [
        "99999999999999999999",
        "-9223372036854775809",
        "1_000_000_000_000_000_000_000",
    ] {
        let arg = format!("plant.sensors.seed={big}");
        has(
            &refuse(&text, &[&arg]),
            &["--set plant.sensors.seed", "64-bit signed"],
        );
    }
    let c = ZuluConfig::parse(
        &text,
        file,
        &["plant.sensors.seed=9223372036854775807".into()],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.plant.sensors.seed, i64::MAX as u64);
}

#[test]
fn unreadable_or_broken_files_name_the_file() {
    let e = ZuluConfig::load(Path::new("/nonexistent/x.toml"), &[]).unwrap_err();
    assert!(matches!(e, ConfigError::Read { .. }), "{e}");
    has(&e.to_string(), &["/nonexistent/x.toml"]);
    has(&refuse("[run\n", &[]), &["bad.toml", "not valid TOML"]);
}

#[test]
fn the_resolved_config_reloads_to_the_same_config() {
    let c = ZuluConfig::load(
        &configs_dir().join("realtime_iox2.toml"),
        &["run.duration_s=20".into()],
    )
    .unwrap();
    let again = ZuluConfig::parse(&c.to_toml(), Path::new("config.toml"), &[]).unwrap();
    assert_eq!(c.to_toml(), again.to_toml());
}

#[test]
fn zulu_fly_refuses_a_bad_config_with_exit_2_before_starting_anything() {
    let dir = std::env::temp_dir().join(format!("zulu_cfg_err_{}", std::process::id()));
    let out = std::process::Command::new(common::zulu())
        .args(["fly"])
        .arg(configs_dir().join("nominal_iox2.toml"))
        .arg("--out")
        .arg(&dir)
        .args(["--set", "run.duration_s=-1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    has(
        &err,
        &[
            "config refused",
            "nominal_iox2.toml",
            "run.duration_s",
            "allowed",
        ],
    );
    assert!(!dir.exists(), "nothing is written for a refused config");
}

/// Every key of the resolved config (all tables, defaults included) is documented in
/// launch_configs/README.md, so the README cannot fall behind the types.
#[test]
fn every_key_is_documented_in_the_readme() {
    let readme = std::fs::read_to_string(configs_dir().join("README.md")).unwrap();
    let cfg = ZuluConfig::parse("", Path::new("empty.toml"), &[]).unwrap();
    let table: toml::Table = toml::from_str(&cfg.to_toml()).unwrap();
    fn keys(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) if !sub.is_empty() => keys(&key, sub, out),
                _ => out.push(key),
            }
        }
    }
    let mut all = Vec::new();
    keys("", &table, &mut all);
    assert!(all.len() > 40, "{all:?}");
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| {
            // Documented as `key` within its table's section ("run.duration_s" is listed as
            // `duration_s` under `[run]`; nested plant keys keep their dots).
            let (_, rest) = k.split_once('.').unwrap();
            !readme.contains(&format!("`{rest}`")) && !readme.contains(&format!("`{rest}`,"))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "keys missing from launch_configs/README.md: {missing:?}"
    );
}

/// The ROS 2 monitoring rates: 0.1 ..= 400 Hz (a rate above the frame rate publishes every
/// frame, so the defaults hold at any `fsw.rate_hz`); the message names the file, the key and
/// the range.
#[test]
fn ros2_rates_are_range_checked() {
    for key in [
        "telemetry_rate_hz",
        "truth_rate_hz",
        "imu_rate_hz",
        "clock_rate_hz",
    ] {
        has(
            &refuse(&format!("[ros2]\n{key} = 401.0\n"), &[]),
            &[
                "bad.toml",
                &format!("ros2.{key}"),
                "401",
                "allowed 0.1 ..= 400 Hz",
            ],
        );
        has(
            &refuse("", &[&format!("ros2.{key}=0")]),
            &["bad.toml", &format!("ros2.{key}"), "allowed 0.1 ..= 400"],
        );
        has(
            &refuse(&format!("[ros2]\n{key} = -5.0\n"), &[]),
            &[&format!("ros2.{key}"), "-5"],
        );
    }
    has(
        &refuse("[ros2]\nmonitor_wait_s = 61.0\n", &[]),
        &["bad.toml", "ros2.monitor_wait_s", "0 ..= 60"],
    );
    // The defaults hold at the slowest frame rate.
    let slow = ZuluConfig::parse("[fsw]\nrate_hz = 50\n", Path::new("ok.toml"), &[])
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(slow.ros2.imu_rate_hz, 100.0);
    let ok = ZuluConfig::parse(
        "[ros2]\ntelemetry_rate_hz = 100.0\nclock_rate_hz = 0.1\n",
        Path::new("ok.toml"),
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (
            ok.ros2.telemetry_rate_hz,
            ok.ros2.clock_rate_hz,
            ok.ros2.imu_rate_hz
        ),
        (100.0, 0.1, 100.0)
    );
}

/// Ground commands are off unless a config or `--set` turns them on (and then accepted: the
/// ground-command topic exists).
#[test]
fn ground_commands_are_off_by_default_and_can_be_enabled() {
    let parse = |text: &str, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        ZuluConfig::parse(text, Path::new("g.toml"), &sets).unwrap_or_else(|e| panic!("{e}"))
    };
    assert!(!parse("", &[]).ros2.ground_commands);
    assert!(
        parse("[ros2]\nground_commands = true\n", &[])
            .ros2
            .ground_commands
    );
    let set = parse(
        "",
        &[
            "ros2.ground_commands=true",
            "fsw.ground_command_max_age_s=30",
        ],
    );
    assert!(set.ros2.ground_commands);
    assert_eq!(set.fsw.ground_command_max_age_s, 30.0);
}

/// A `--set` value is one TOML value on one line: text after a newline (or after the value)
/// is refused, naming the argument, never added as more keys or dropped.
#[test]
fn set_values_are_one_toml_value() {
    let text = std::fs::read_to_string(configs_dir().join("nominal_iox2.toml")).unwrap();
    for bad in [
        "run.duration_s=20\nfoo",
        "run.duration_s=20\nfoo = 1",
        "run.duration_s=20\n[plant]\nsubstep_s = 1e-300",
        "run.duration_s=20\r",
        "run.duration_s=20 x = 1",
        "run.prefix=a b",
    ] {
        let e = refuse(&text, &[bad]);
        has(&e, &["--set run."]);
        assert!(
            e.contains("one TOML value") || e.contains("one line"),
            "{bad:?}: {e}"
        );
    }
    // What was accepted still is: numbers, bare words, quoted strings, booleans, arrays.
    let ok = [
        "run.duration_s=20",
        "run.mode=realtime",
        "run.prefix='zulu_x'",
        "ros2.monitor=true",
        "plant.dispersions.thrust_scale=[1.0, 1.0, 1.1]",
    ];
    let sets: Vec<String> = ok.iter().map(|s| s.to_string()).collect();
    ZuluConfig::parse(&text, Path::new("ok.toml"), &sets).unwrap_or_else(|e| panic!("{e}"));
}

/// A huge `--set` argument is refused and echoed bounded: its head, an ellipsis, its length.
#[test]
fn huge_set_arguments_are_echoed_bounded() {
    let text = std::fs::read_to_string(configs_dir().join("nominal_iox2.toml")).unwrap();
    let mb = 1 << 20;
    for arg in [
        format!("run.prefix={}", "x".repeat(mb)),
        format!("run.{}=1", "k".repeat(mb)),
        format!("run.prefix='{}'", "é".repeat(mb / 2)),
    ] {
        let e = refuse(&text, &[arg.as_str()]);
        assert!(e.len() < 600, "{} bytes echoed", e.len());
        has(&e, &["...", &format!("({} bytes)", arg.len())]);
    }
}

/// Keys each in range whose values hang or make nonsense together or at the edge.
#[test]
fn ranges_that_hang_or_make_nonsense_are_refused() {
    let text = std::fs::read_to_string(configs_dir().join("nominal_iox2.toml")).unwrap();
    has(
        &refuse(&text, &["plant.substep_s=1e-300"]),
        &["substep_s", "[0.0001, 0.01] s"],
    );
    has(
        &refuse(
            &text,
            &[
                "run.peer_timeout_frames=1000",
                "run.lockstep_frame_timeout_ms=60000",
            ],
        ),
        &["run.peer_timeout_frames", "120 s"],
    );
    let gust = "{ start_s = 10.0, duration_s = 5.0, peak_ned_ft_s = [0.0, 20.0, 0.0] }";
    let many = vec![gust; 20_000].join(", ");
    has(
        &refuse(&text, &[&format!("plant.wind.gusts=[{many}]")]),
        &["VALUE is", "bytes long"],
    );
    let file = format!("{text}\n{}", "[[plant.wind.gusts]]\nstart_s = 10.0\nduration_s = 5.0\npeak_ned_ft_s = [0.0, 20.0, 0.0]\n".repeat(20_000));
    has(&refuse(&file, &[]), &["wind.gusts", "at most 64 gusts"]);
    let file = format!("{text}\n{}", "[[plant.wind.gusts]]\nstart_s = 10.0\nduration_s = 5.0\npeak_ned_ft_s = [0.0, 20.0, 0.0]\n".repeat(20));
    has(
        &refuse(&file, &[]),
        &["wind.gusts[0].peak_ned_ft_s[1]", "overlapping gusts"],
    );
}

/// `zulu fly` with `args`, under a hard timeout: its exit code and stderr; None if it hung.
fn zulu_fly_within(args: &[&std::ffi::OsStr], secs: u64) -> Option<(Option<i32>, String)> {
    let mut child = std::process::Command::new(common::zulu())
        .arg("fly")
        .args(args)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    while std::time::Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            let o = child.wait_with_output().unwrap();
            return Some((
                o.status.code(),
                String::from_utf8_lossy(&o.stderr).into_owned(),
            ));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// A config or a vehicle table that is no regular file (a FIFO nobody writes, a device that
/// never ends, a directory) is refused at once with exit 2, never read: no hang, no memory
/// exhausted. The same for an `--out` that is a file.
#[test]
fn inputs_that_are_no_regular_file_are_refused_at_once() {
    let dir = std::env::temp_dir().join(format!("zulu_cfg_special_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let fifo = dir.join("fifo.toml");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    // A vehicle directory whose mass table is a FIFO.
    let vehicle = dir.join("vehicle");
    std::fs::create_dir_all(&vehicle).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../plant/data");
    for e in std::fs::read_dir(&data).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), vehicle.join(e.file_name())).unwrap();
    }
    std::fs::remove_file(vehicle.join("mass_properties.csv")).unwrap();
    assert!(std::process::Command::new("mkfifo")
        .arg(vehicle.join("mass_properties.csv"))
        .status()
        .unwrap()
        .success());
    let nominal = configs_dir().join("nominal_iox2.toml");
    let vehicle_set = format!("plant.vehicle_dir={}", vehicle.display());
    let cases: Vec<(Vec<std::ffi::OsString>, &str)> = vec![
        (
            vec![fifo.clone().into(), "--out".into(), out.clone().into()],
            "not a regular file",
        ),
        (
            vec!["/dev/zero".into(), "--out".into(), out.clone().into()],
            "not a regular file",
        ),
        (
            vec![dir.clone().into(), "--out".into(), out.clone().into()],
            "a directory",
        ),
        (
            vec![
                nominal.clone().into(),
                "--out".into(),
                out.clone().into(),
                "--set".into(),
                vehicle_set.into(),
            ],
            "mass_properties.csv",
        ),
        (
            vec![nominal.clone().into(), "--out".into(), fifo.clone().into()],
            "not a directory",
        ),
    ];
    for (args, says) in cases {
        let argv: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        let (code, err) = zulu_fly_within(&argv, 20).unwrap_or_else(|| panic!("hung: {args:?}"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        has(&err, &["config refused", says]);
        assert!(err.len() < 2048, "bounded: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// What an error echoes of the input is shown with its control characters escaped: a
/// terminal escape or a newline in a key or value can neither drive the terminal nor forge
/// a line of output.
#[test]
fn echoed_input_never_carries_raw_control_characters() {
    let esc = "\u{1b}]0;pwned\u{7}\u{1b}[2J";
    let e = refuse(&format!("[run]\n\"{esc}x\\nfake: orbit\" = 1\n"), &[]);
    assert!(!e.contains('\u{1b}') && !e.contains('\u{7}'), "{e:?}");
    let e = refuse("", &[&format!("run.duration_s={esc}20")]);
    assert!(!e.contains('\u{1b}') && !e.contains('\u{7}'), "{e:?}");
    let e = refuse(&format!("[run]\nprefix = \"{esc}\"\n"), &[]);
    assert!(!e.contains('\u{1b}'), "{e:?}");
    // Through zulu's own stderr too.
    let dir = std::env::temp_dir().join(format!("zulu_cfg_esc_{}", std::process::id()));
    let set = format!("run.duration_s={esc}20");
    let (code, err) = zulu_fly_within(
        &[
            configs_dir().join("nominal_iox2.toml").as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
            "--set".as_ref(),
            set.as_ref(),
        ],
        20,
    )
    .expect("no hang");
    assert_eq!(code, Some(2), "{err}");
    assert!(!err.contains('\u{1b}') && !err.contains('\u{7}'), "{err:?}");
}
