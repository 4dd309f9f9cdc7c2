//! Hostile bytes on the bus of a running flight: a foreign writer in this test process puts
//! malformed samples on the flight's own topics, and the flight must complete, count each one
//! by topic and cause (`fsw_stats.json` / `plant_stats.json` `bus_rejected`, `summary.json`),
//! and fly exactly the flight without them (flight.csv byte for byte): a refused sample is
//! never used, and in lockstep it cannot displace a genuine one (one genuine sample per
//! topic is in flight at a time; the subscriber buffers hold 16).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use zulu_bus::iox2::{Iox2Node, RunPrefix};
use zulu_bus::ros2::raw::{RawCdrWriter, RawXmlWriter};
use zulu_bus::{accept, BusMessage, BusNode, Publisher, Received, RejectCause, Topic};
use zulu_msgs::{ActuatorCommand, Flag, GroundCommand, Health, SensorFrame, Time};

mod common;
use common::{config, stderr, summary, zulu};

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("hostile", name)
}

/// `zulu fly` started, not waited for: the test injects while it flies.
fn spawn_fly(cfg: &str, out: &Path, sets: &[String]) -> Child {
    let mut cmd = Command::new(zulu());
    cmd.arg("fly").arg(config(cfg)).arg("--out").arg(out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    cmd.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start zulu")
}

fn stats(out: &Path, who: &str) -> serde_json::Value {
    let p = out.join(format!("{who}_stats.json"));
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}

/// Polls `cond` every millisecond until it holds; panics after `timeout` saying what for.
fn wait_for(what: &str, timeout: Duration, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Generous on a loaded 2-core machine: a subscriber of a starting process, a DDS match.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(60);

/// `m`'s bytes with byte `at` set to `v`, as a message (every byte pattern is one).
fn with_byte<M: BusMessage>(m: &M, at: usize, v: u8) -> M {
    let mut bytes = m.as_bytes().to_vec();
    bytes[at] = v;
    M::read_from_bytes(&bytes).unwrap()
}

/// A seeded splitmix64's bytes.
fn garbage<M: BusMessage>(seed: u64) -> M {
    let mut s = seed;
    let bytes: Vec<u8> = (0..size_of::<M>())
        .map(|_| {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            (z ^ (z >> 31)) as u8
        })
        .collect();
    M::read_from_bytes(&bytes).unwrap()
}

/// Why the bus refuses `m` (the test's own expectation, from the same check).
fn cause<M: BusMessage>(m: M) -> RejectCause {
    match accept(m) {
        Received::Rejected(why) => why,
        Received::Message(_) => panic!("the injected sample would be accepted: {m:?}"),
    }
}

fn count(stats: &serde_json::Value, topic: &str, cause: RejectCause) -> u64 {
    stats["bus_rejected"][topic][cause.name()]
        .as_u64()
        .unwrap_or_else(|| panic!("no bus_rejected.{topic}.{} in {stats}", cause.name()))
}

fn finish(child: Child) -> Output {
    child.wait_with_output().expect("zulu ran")
}

/// A lockstep flight over iceoryx2 with a foreign publisher on its sensor-frame, actuator-
/// command and plant-heartbeat services, opened once the flight is under way (its peers
/// pinned): sensor frames with an `engine_on` byte of 2 and of 3 and one of random bytes, a
/// command with a `cutoff` byte of 2, a heartbeat with a non-zero padding byte. None is the
/// pinned peer's, so each is dropped before its bytes are read and counted as foreign where it
/// arrived (not as a malformed sample of the peer: `bus_loops` sends those through the peer's
/// own publisher); the flight completes and flight.csv is the untouched flight's.
#[test]
fn foreign_iceoryx2_samples_with_bad_flags_or_garbage_are_dropped_counted_and_change_nothing() {
    let (calm, hit) = (out_dir("iox2_calm"), out_dir("iox2_hit"));
    let duration = "run.duration_s=12".to_string();
    let o = common::fly(&config("nominal_iox2.toml"), &calm, &[&duration]);
    common::assert_short_flight(&o, &calm);

    let prefix = RunPrefix::unique();
    // Paced, so the flight is still on when the injection is delivered (the same flight bit
    // for bit as unpaced: tests/tests/flights.rs).
    let sets = [
        duration,
        format!("run.prefix={}", prefix.as_str()),
        "run.lockstep_speedup_max=6".to_string(),
    ];
    let child = spawn_fly("nominal_iox2.toml", &hit, &sets);
    let frame = SensorFrame {
        seq: 3,
        stamp: Time::from_secs_f64(0.03),
        nav_alt_ft: 43_000.0,
        stage: 1,
        ..Default::default()
    };
    // engine_on at byte 200 (msgs/tests/wire.rs pins the layout).
    let frames = [
        with_byte(&frame, 200, 2),
        with_byte(&frame, 202, 3),
        garbage::<SensorFrame>(0xbad5eed),
    ];
    let command = with_byte(
        &ActuatorCommand {
            seq: 5,
            phase: 2,
            ..Default::default()
        },
        85, // cutoff
        2,
    );
    let heartbeat = with_byte(&Health::default(), 26, 0x5a); // padding after `state`
    assert_eq!(cause(command), RejectCause::InvalidFlag);
    assert_eq!(cause(heartbeat), RejectCause::NonZeroPadding);
    {
        let mut intruder = Iox2Node::open(&prefix, "intruder").unwrap();
        // The pins are made at the start-up handshake: a publisher there then would stop the
        // start (two candidates). The plant's first heartbeat says the flight is under way.
        let mut watch = intruder
            .open_subscriber::<Health>(Topic::PlantHealth)
            .unwrap();
        wait_for("the plant's first heartbeat", CONNECT_TIMEOUT, || {
            matches!(zulu_bus::Subscriber::try_recv(&mut watch), Ok(Some(_)))
        });
        let mut frames_out = intruder
            .publisher::<SensorFrame>(Topic::SensorFrame)
            .unwrap();
        let mut commands_out = intruder
            .publisher::<ActuatorCommand>(Topic::ActuatorCommand)
            .unwrap();
        let mut health_out = intruder.publisher::<Health>(Topic::PlantHealth).unwrap();
        wait_for(
            "the FSW's and the plant's subscribers",
            CONNECT_TIMEOUT,
            || {
                frames_out.subscriber_count() > 0
                    && commands_out.subscriber_count() > 0
                    && health_out.subscriber_count() > 0
            },
        );
        for f in &frames {
            frames_out.publish(f).unwrap();
        }
        commands_out.publish(&command).unwrap();
        health_out.publish(&heartbeat).unwrap();
        // The publishers stay until the flight is over (their samples are read while they
        // are connected).
        let o = finish(child);
        common::assert_short_flight(&o, &hit);
    }
    prefix.remove_files();

    let (fsw, plant) = (stats(&hit, "fsw"), stats(&hit, "plant"));
    assert_eq!(fsw["foreign_samples"]["sensor_frame"], 3, "{fsw}");
    assert_eq!(fsw["foreign_samples"]["plant_health"], 1, "{fsw}");
    assert_eq!(plant["foreign_samples"]["actuator_command"], 1, "{plant}");
    // Dropped before their bytes were read: no malformed sample of a peer, no value refused.
    assert_eq!(fsw["bus_rejected_total"], 0, "{fsw}");
    assert_eq!(plant["bus_rejected_total"], 0, "{plant}");
    assert_eq!(plant["rejected_total"], 0, "{plant}");
    let s = summary(&hit);
    assert_eq!(s["rejected_frames"], 0, "{s}");
    assert_eq!(s["fsw_safe_mode_cycles"], 0, "{s}");
    let read = |d: &Path| std::fs::read(d.join("flight.csv")).unwrap();
    assert!(
        read(&calm) == read(&hit),
        "the foreign samples changed the flight"
    );
    for d in [calm, hit] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A lockstep flight over ROS 2 with ground commands on, and malformed samples from a bare
/// DDS participant: ground commands cut short (CDR truncated: the ground-command subscriber
/// takes any writer's samples, so they are decoded and refused), and sensor frames and
/// actuator commands in an encapsulation other than CDR (refused by RustDDS before decoding,
/// without a writer to check: counted on the topic). The flight completes, each is counted,
/// and flight.csv is the iceoryx2 flight's (the same lockstep flight).
#[test]
fn malformed_ros2_samples_are_refused_counted_and_the_flight_goes_on() {
    let (calm, hit) = (out_dir("ros2_calm"), out_dir("ros2_hit"));
    let duration = "run.duration_s=12".to_string();
    let o = common::fly(&config("nominal_iox2.toml"), &calm, &[&duration]);
    common::assert_short_flight(&o, &calm);

    // A domain of its own (192..=209: below the pytest suite's, apart from flights.rs').
    let domain = 192 + (std::process::id() % 18) as u16;
    let sets = [
        duration,
        format!("ros2.domain_id={domain}"),
        "ros2.ground_commands=true".to_string(),
        "run.lockstep_speedup_max=2".to_string(),
    ];
    let child = spawn_fly("nominal_ros2.toml", &hit, &sets);
    let ground = RawCdrWriter::open(
        domain,
        Topic::GroundCommand.name(),
        <GroundCommand as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    let frames = RawXmlWriter::open(
        domain,
        Topic::SensorFrame.name(),
        <SensorFrame as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    let commands = RawXmlWriter::open(
        domain,
        Topic::ActuatorCommand.name(),
        <ActuatorCommand as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    wait_for("the FSW's and the plant's readers", CONNECT_TIMEOUT, || {
        ground.matched() > 0 && frames.matched() > 0 && commands.matched() > 0
    });
    let cmd = GroundCommand {
        seq: 1,
        code: 1,
        ..Default::default()
    };
    let cdr = cdr_encoding::to_vec::<GroundCommand, byteorder::LittleEndian>(&cmd).unwrap();
    // Cut short of the 32 bytes by more than the RTPS padding to 4 bytes (a 31-byte payload
    // goes out as 32, the last byte zero: a valid command).
    for len in [0, 9, 20] {
        assert!(usize::next_multiple_of(len, 4) < cdr.len());
        ground.write(&cdr[..len]).unwrap();
    }
    let frame_cdr = cdr_encoding::to_vec::<SensorFrame, byteorder::LittleEndian>(&SensorFrame {
        engine_on: [Flag::TRUE; 3],
        stage: 1,
        ..Default::default()
    })
    .unwrap();
    frames.write(&frame_cdr).unwrap();
    commands.write(&frame_cdr[..88]).unwrap();
    for (w, what) in [
        (ground.acknowledged(CONNECT_TIMEOUT), "ground commands"),
        (frames.acknowledged(CONNECT_TIMEOUT), "frames"),
        (commands.acknowledged(CONNECT_TIMEOUT), "commands"),
    ] {
        assert!(
            w,
            "the {what} were not acknowledged by the flight's readers"
        );
    }
    let o = finish(child);
    let err = stderr(&o);
    common::assert_short_flight(&o, &hit);
    drop((ground, frames, commands));

    let (fsw, plant) = (stats(&hit, "fsw"), stats(&hit, "plant"));
    assert_eq!(
        count(&fsw, "ground_command", RejectCause::CdrTruncated),
        3,
        "{fsw}\n{err}"
    );
    assert_eq!(
        count(&fsw, "sensor_frame", RejectCause::CdrEncapsulation),
        1,
        "{fsw}"
    );
    assert_eq!(
        count(&plant, "actuator_command", RejectCause::CdrEncapsulation),
        1,
        "{plant}"
    );
    assert_eq!(summary(&hit)["bus_rejected_total"], 5);
    assert!(
        err.contains("refused a sample (cdr_truncated)"),
        "said on stderr: {err}"
    );
    // Nothing reached the flight software: no ground command was taken.
    assert_eq!(
        summary(&hit)["fsw_ground_safe_mode_cycles"],
        0,
        "{}",
        summary(&hit)
    );
    let read = |d: &Path| std::fs::read(d.join("flight.csv")).unwrap();
    assert!(
        read(&calm) == read(&hit),
        "the refused samples changed the flight"
    );
    for d in [calm, hit] {
        let _ = std::fs::remove_dir_all(d);
    }
}
