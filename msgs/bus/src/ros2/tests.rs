//! Two ROS 2 nodes in one process carry every bus message and every standard mirror with
//! values intact. Each test runs in its own DDS domain (see [`test_domain`]) so parallel tests
//! never cross-deliver.

use std::time::{Duration, Instant};

use serde::{de::DeserializeOwned, Serialize};
use zulu_msgs::{
    ActuatorCommand, Flag, FswTelemetry, GroundCommand, Health, PlantTruth, SensorFrame, Time,
};

use super::standard::{
    Clock, DiagnosticArray, DiagnosticStatus, Header, Imu, KeyValue, Quaternion, Vector3,
    Vector3Stamped,
};
use super::*;
use crate::{BusMessage, BusNode, PeerPin, Publisher, Subscriber, Topic};

/// A domain id for test `index` (0..18) of this test process: tests of one process differ by
/// index, concurrent test processes (parallel `cargo test` of several crates) by their pid.
/// Range 10..=189, below the pytest suite's 210..=232.
fn test_domain(index: u16) -> u16 {
    assert!(index < 18);
    10 + (std::process::id() % 10) as u16 * 18 + index
}

/// `T::default()` with every number replaced by a distinct value (counter-based, small enough
/// for a `u8`) and every bool set, so a field lost or swapped in transit shows.
fn distinct<T: Serialize + DeserializeOwned + Default>(salt: u64) -> T {
    fn fill(v: &mut serde_json::Value, k: &mut u64) {
        use serde_json::Value;
        match v {
            Value::Number(n) => {
                *k += 1;
                *v = if n.is_f64() {
                    serde_json::json!(*k as f64 * 1.25 + 0.123_456_789)
                } else {
                    serde_json::json!(*k % 200 + 1)
                };
            }
            Value::Bool(b) => *b = true,
            Value::Array(items) => items.iter_mut().for_each(|i| fill(i, k)),
            Value::Object(map) => map.values_mut().for_each(|i| fill(i, k)),
            Value::String(s) => {
                *k += 1;
                *s = format!("s{k}");
            }
            Value::Null => {}
        }
    }
    let mut value = serde_json::to_value(T::default()).unwrap();
    let mut k = salt;
    fill(&mut value, &mut k);
    serde_json::from_value(value).unwrap()
}

/// The message of a sample; the tests' publishers send only valid messages.
fn valid<M: core::fmt::Debug>(r: crate::Received<M>) -> M {
    match r {
        crate::Received::Message(m) => m,
        crate::Received::Rejected(why) => panic!("a valid message was refused: {why:?}"),
    }
}

/// Polls `cond` until it holds, or panics after `timeout` saying what it waited for.
fn wait_for(what: &str, timeout: Duration, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_micros(100));
    }
}

const DISCOVERY_TIMEOUT: Duration = Duration::from_secs(20);

fn open_pair(domain: u16) -> (Ros2Node, Ros2Node) {
    let a = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
    let b = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    (a, b)
}

/// Sends three distinct messages of type `M` on `topic` from one node to the other and checks
/// they arrive equal and in order.
fn bus_round_trip<M: BusMessage + PartialEq>(domain: u16, topic: Topic) {
    // The topic's owner publishes (a bus subscriber takes samples only from it).
    let (plant, fsw) = open_pair(domain);
    let (mut tx_node, mut rx_node) = if topic_source(topic) == Some("plant") {
        (plant, fsw)
    } else {
        (fsw, plant)
    };
    let mut tx = tx_node.publisher::<M>(topic).unwrap();
    let mut rx = rx_node.subscriber::<M>(topic).unwrap();
    wait_for(&format!("{topic:?} to match"), DISCOVERY_TIMEOUT, || {
        tx.subscriber_count() > 0 && rx.pin_peer().is_ready()
    });
    let sent: Vec<M> = (0..3).map(|i| distinct::<M>(i * 1000)).collect();
    assert_ne!(sent[0], M::default());
    for m in &sent {
        tx.publish(m).unwrap();
    }
    let mut got = Vec::new();
    wait_for(
        &format!("3 samples on {topic:?}"),
        DISCOVERY_TIMEOUT,
        || {
            while let Some(m) = rx.try_recv().unwrap().map(valid) {
                got.push(m);
            }
            got.len() >= 3
        },
    );
    assert_eq!(
        got,
        sent,
        "{topic:?} ({}) changed values in transit",
        M::ROS_TYPE
    );
    assert_eq!(tx.dropped(), 0);
}

#[test]
fn sensor_frame_crosses_intact() {
    bus_round_trip::<SensorFrame>(test_domain(0), Topic::SensorFrame);
}

#[test]
fn actuator_command_crosses_intact() {
    bus_round_trip::<ActuatorCommand>(test_domain(1), Topic::ActuatorCommand);
}

#[test]
fn fsw_telemetry_crosses_intact() {
    bus_round_trip::<FswTelemetry>(test_domain(2), Topic::FswTelemetry);
}

#[test]
fn plant_truth_crosses_intact() {
    bus_round_trip::<PlantTruth>(test_domain(3), Topic::PlantTruth);
}

#[test]
fn health_crosses_intact_on_both_health_topics() {
    bus_round_trip::<Health>(test_domain(4), Topic::FswHealth);
    bus_round_trip::<Health>(test_domain(4), Topic::PlantHealth);
}

/// Separate domains do not see each other: a subscriber in another domain never matches.
#[test]
fn domains_isolate_runs() {
    let mut a = Ros2Node::open(Ros2Config::new("plant").with_domain_id(test_domain(5))).unwrap();
    let mut b = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(test_domain(6))).unwrap();
    let mut c = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(test_domain(5))).unwrap();
    let mut tx = a.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut rx_other = b.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut rx_same = c.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
    // Once the same-domain reader has matched, discovery has run; the other domain's must not.
    wait_for("same-domain match", DISCOVERY_TIMEOUT, || {
        rx_same.pin_peer().is_ready()
    });
    wait_for("writer sees the reader", DISCOVERY_TIMEOUT, || {
        tx.subscriber_count() > 0
    });
    tx.publish(&distinct::<SensorFrame>(1)).unwrap();
    wait_for("the same-domain sample", DISCOVERY_TIMEOUT, || {
        rx_same.try_recv().unwrap().map(valid).is_some()
    });
    assert_eq!(rx_other.publisher_count(), 0);
    assert_eq!(rx_other.pin_peer(), PeerPin::Unpinned { candidates: 0 });
    assert_eq!(tx.subscriber_count(), 1);
    assert_eq!(rx_other.try_recv().unwrap().map(valid), None);
}

fn mirror_round_trip<M: RosType + Clone + PartialEq + core::fmt::Debug>(
    domain: u16,
    topic: &'static str,
    msg: M,
) {
    let (mut tx_node, mut rx_node) = open_pair(domain);
    let mut tx = tx_node.ros_publisher::<M>(topic).unwrap();
    let mut rx = rx_node.ros_subscriber::<M>(topic).unwrap();
    wait_for(&format!("{topic} to match"), DISCOVERY_TIMEOUT, || {
        tx.matched_subscribers() > 0 && rx.matched_publishers() > 0
    });
    tx.send(msg.clone()).unwrap();
    let mut got = None;
    wait_for(&format!("a sample on {topic}"), DISCOVERY_TIMEOUT, || {
        got = rx.take().unwrap().map(valid);
        got.is_some()
    });
    assert_eq!(
        got.unwrap(),
        msg,
        "{topic} ({}) changed in transit",
        M::ROS_TYPE
    );
}

fn header(t: f64, frame: &str) -> Header {
    Header {
        stamp: Time::from_secs_f64(t),
        frame_id: frame.to_string(),
    }
}

#[test]
fn standard_mirrors_cross_intact() {
    let domain = test_domain(7);
    let mut imu = Imu {
        header: header(12.5, "zulu_body"),
        orientation: Quaternion {
            x: 0.1,
            y: -0.2,
            z: 0.3,
            w: 0.927,
        },
        angular_velocity: Vector3 {
            x: 0.01,
            y: -0.02,
            z: 0.03,
        },
        linear_acceleration: Vector3 {
            x: 9.0,
            y: -0.5,
            z: 1.25,
        },
        ..Imu::default()
    };
    imu.orientation_covariance[0] = -1.0;
    imu.angular_velocity_covariance[4] = 1e-6;
    imu.linear_acceleration_covariance[8] = 2e-4;
    mirror_round_trip(domain, "imu", imu);
    mirror_round_trip(
        domain,
        "nav/velocity_ned",
        Vector3Stamped {
            header: header(3.0, "ned"),
            vector: [1.0, -2.0, 3.5].into(),
        },
    );
    mirror_round_trip(
        domain,
        "/diagnostics",
        DiagnosticArray {
            header: header(4.0, ""),
            status: vec![DiagnosticStatus {
                level: DiagnosticStatus::LEVEL_WARN,
                name: "zulu/fsw".into(),
                message: "peer lost".into(),
                hardware_id: "fsw".into(),
                values: vec![KeyValue {
                    key: "frames_rejected".into(),
                    value: "3".into(),
                }],
            }],
        },
    );
    mirror_round_trip(
        domain,
        "/clock",
        Clock {
            clock: Time::from_secs_f64(91.2),
        },
    );
}

#[test]
fn nodes_live_under_zulu_in_their_domain() {
    let node = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(test_domain(8))).unwrap();
    assert_eq!(node.fully_qualified_name(), "/zulu/fsw");
    assert_eq!(node.domain_id(), test_domain(8));
    assert_eq!(topic_path(Topic::FswHealth.name()), "/zulu/fsw/health");
}

#[test]
fn publishing_with_no_reader_succeeds_without_waiting_for_one() {
    let mut node = Ros2Node::open(Ros2Config::new("plant").with_domain_id(test_domain(9))).unwrap();
    let mut tx = node.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    for i in 0..50 {
        tx.publish(&distinct::<SensorFrame>(i)).unwrap();
    }
    assert_eq!(tx.dropped(), 0);
}

#[test]
fn bad_names_are_refused_with_a_reason() {
    let e = Ros2Node::open(Ros2Config::new("bad name").with_domain_id(test_domain(9)))
        .err()
        .expect("a node name with a space must be refused");
    assert!(e.to_string().contains("bad node name"), "{e}");
    let e = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(MAX_DOMAIN_ID + 1))
        .err()
        .expect("domain 233 must be refused");
    assert!(e.to_string().contains("out of range"), "{e}");
}

#[test]
fn endpoints_can_move_to_another_thread() {
    fn assert_send<T: Send>() {}
    assert_send::<Ros2Publisher<SensorFrame>>();
    assert_send::<Ros2Subscriber<ActuatorCommand>>();
    assert_send::<Ros2Publisher<Imu>>();
    assert_send::<Ros2Node>();
}

/// A lockstep-like exchange: one frame out, the answer back, as fast as possible. The reliable
/// window must keep draining (acknowledgments keep up), or `publish` would start dropping.
#[test]
fn lockstep_ping_pong_never_fills_the_window() {
    let (mut plant, mut fsw) = open_pair(test_domain(8));
    let mut frames = plant.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut frames_in = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut cmds = fsw
        .publisher::<ActuatorCommand>(Topic::ActuatorCommand)
        .unwrap();
    let mut cmds_in = plant
        .subscriber::<ActuatorCommand>(Topic::ActuatorCommand)
        .unwrap();
    wait_for("both topics to match", DISCOVERY_TIMEOUT, || {
        frames.subscriber_count() > 0
            && frames_in.pin_peer().is_ready()
            && cmds.subscriber_count() > 0
            && cmds_in.pin_peer().is_ready()
    });
    for k in 0..2000u64 {
        let frame = SensorFrame {
            seq: k,
            ..SensorFrame::default()
        };
        frames
            .publish(&frame)
            .unwrap_or_else(|e| panic!("frame {k}: {e}"));
        let mut got = None;
        wait_for(&format!("frame {k}"), DISCOVERY_TIMEOUT, || {
            got = frames_in.try_recv().unwrap().map(valid);
            got.is_some()
        });
        assert_eq!(got.unwrap().seq, k);
        cmds.publish(&ActuatorCommand {
            seq: k,
            ..ActuatorCommand::default()
        })
        .unwrap_or_else(|e| panic!("command {k}: {e}"));
        let mut answer = None;
        wait_for(&format!("command {k}"), DISCOVERY_TIMEOUT, || {
            answer = cmds_in.try_recv().unwrap().map(valid);
            answer.is_some()
        });
        assert_eq!(answer.unwrap().seq, k);
    }
    assert_eq!((frames.dropped(), cmds.dropped()), (0, 0));
}

/// Another node publishing on a bus topic from the start (a ground tool, `ros2 topic pub`) is
/// no candidate for the pin, and after the pin no writer but the pinned one reaches the
/// subscriber, a later node that calls itself `/zulu/plant` included: their samples are
/// dropped and counted, the plant's still arrive in order.
#[test]
fn bus_subscribers_take_only_the_pinned_writers_samples() {
    let domain = test_domain(10);
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut intruder = Ros2Node::open(Ros2Config::new("ground").with_domain_id(domain)).unwrap();
    let mut rx = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
    let mut forged = intruder
        .publisher::<SensorFrame>(Topic::SensorFrame)
        .unwrap();
    wait_for("the intruder to match", DISCOVERY_TIMEOUT, || {
        forged.subscriber_count() > 0
    });
    // Matched, but not under the owner's name: no candidate.
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(rx.publisher_count(), 0);
    assert_eq!(rx.pin_peer(), PeerPin::Unpinned { candidates: 0 });
    let bogus = SensorFrame {
        seq: 1_000_000_000,
        ..SensorFrame::default()
    };
    forged.publish(&bogus).unwrap();

    let mut plant = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
    let mut tx = plant.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    wait_for("the plant's writer pinned", DISCOVERY_TIMEOUT, || {
        rx.pin_peer().is_ready() && tx.subscriber_count() > 0
    });
    let pinned = rx.pinned_writer();
    assert!(pinned.is_some());
    // A node that merely names itself /zulu/plant, after the pin.
    let mut impostor_node =
        Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
    let mut impostor = impostor_node
        .publisher::<SensorFrame>(Topic::SensorFrame)
        .unwrap();
    wait_for(
        "the impostor identified as /zulu/plant",
        DISCOVERY_TIMEOUT,
        || rx.publisher_count() == 2 && impostor.subscriber_count() > 0,
    );
    assert_eq!(rx.pin_peer(), PeerPin::Pinned { new: false });
    assert_eq!(rx.pinned_writer(), pinned, "a live pinned writer is kept");
    let mut got = Vec::new();
    for k in 0..5u64 {
        impostor.publish(&SensorFrame { seq: k, ..bogus }).unwrap();
        tx.publish(&SensorFrame {
            seq: k,
            ..SensorFrame::default()
        })
        .unwrap();
        forged.publish(&bogus).unwrap();
    }
    wait_for("5 frames from the plant", DISCOVERY_TIMEOUT, || {
        while let Some(m) = rx.try_recv().unwrap().map(valid) {
            got.push(m);
        }
        got.len() >= 5 && rx.foreign() >= 11
    });
    assert_eq!(
        got.iter().map(|m| m.seq).collect::<Vec<_>>(),
        vec![0, 1, 2, 3, 4]
    );
    assert!(got.iter().all(|m| m.nav_alt_ft == 0.0 && m.seq < 5));
    assert_eq!(
        rx.foreign(),
        11,
        "the first forged frame, five more and the impostor's five"
    );
}

/// Two writers under the owner's name at the first pin: none is pinned (no guess) until one
/// is left; then that one, and after it has gone (its node closed) the one new writer is
/// pinned at the next pin.
#[test]
fn the_pin_needs_one_candidate_and_a_gone_writer_is_replaced() {
    let domain = test_domain(14);
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut rx = fsw.subscriber::<Health>(Topic::PlantHealth).unwrap();
    let open_plant = || {
        let mut n = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
        let p = n.publisher::<Health>(Topic::PlantHealth).unwrap();
        (n, p)
    };
    let (a_node, a) = open_plant();
    let (b_node, mut b) = open_plant();
    wait_for("two plant writers identified", DISCOVERY_TIMEOUT, || {
        rx.publisher_count() == 2
    });
    assert_eq!(rx.pin_peer(), PeerPin::Unpinned { candidates: 2 });
    drop((a, a_node));
    wait_for("one plant writer left pinned", DISCOVERY_TIMEOUT, || {
        rx.pin_peer() == PeerPin::Pinned { new: true }
    });
    wait_for("b sees the reader", DISCOVERY_TIMEOUT, || {
        b.subscriber_count() > 0
    });
    let beat = |seq| Health {
        seq,
        ..Health::default()
    };
    b.publish(&beat(1)).unwrap();
    let mut got = None;
    wait_for("b's heartbeat", DISCOVERY_TIMEOUT, || {
        got = rx.try_recv().unwrap();
        got.is_some()
    });
    assert_eq!(got, Some(crate::Received::Message(beat(1))));
    drop((b, b_node));
    let (_c_node, mut c) = open_plant();
    wait_for(
        "the new writer pinned in b's place",
        DISCOVERY_TIMEOUT,
        || rx.pin_peer() == PeerPin::Pinned { new: true },
    );
    wait_for("c sees the reader", DISCOVERY_TIMEOUT, || {
        c.subscriber_count() > 0
    });
    c.publish(&beat(2)).unwrap();
    let mut got = None;
    wait_for("c's heartbeat", DISCOVERY_TIMEOUT, || {
        got = rx.try_recv().unwrap();
        got.is_some()
    });
    assert_eq!(got, Some(crate::Received::Message(beat(2))));
}

/// The ground-command topic is the one a foreign node publishes by design: the FSW's
/// subscriber takes the ground station's commands intact and in order (the FSW validates them),
/// counts none as foreign, and counts the ground station as its publisher.
#[test]
fn ground_commands_come_from_a_foreign_node() {
    let domain = test_domain(11);
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut ground = Ros2Node::open(Ros2Config::new("ground").with_domain_id(domain)).unwrap();
    let mut rx = fsw
        .subscriber::<GroundCommand>(Topic::GroundCommand)
        .unwrap();
    let mut tx = ground
        .publisher::<GroundCommand>(Topic::GroundCommand)
        .unwrap();
    wait_for("the ground station to match", DISCOVERY_TIMEOUT, || {
        tx.subscriber_count() > 0 && rx.publisher_count() > 0
    });
    assert_eq!(rx.pin_peer(), PeerPin::Open);
    let sent: Vec<GroundCommand> = (0..3).map(|i| distinct::<GroundCommand>(i * 100)).collect();
    for m in &sent {
        tx.publish(m).unwrap();
    }
    let mut got = Vec::new();
    wait_for("3 ground commands", DISCOVERY_TIMEOUT, || {
        while let Some(m) = rx.try_recv().unwrap().map(valid) {
            got.push(m);
        }
        got.len() >= 3
    });
    assert_eq!(got, sent);
    assert_eq!(rx.foreign(), 0);
    assert_eq!(rx.topic(), "ground_command");
}

/// The CDR payload (after the 4-byte encapsulation header) of `m`, little-endian.
fn cdr_payload<M: Serialize>(m: &M) -> Vec<u8> {
    cdr_encoding::to_vec::<M, byteorder::LittleEndian>(m).unwrap()
}

/// Takes from `rx` until `want` outcomes arrived (or panics after the discovery timeout).
fn take_outcomes<M: BusMessage>(
    rx: &mut Ros2Subscriber<M>,
    want: usize,
) -> Vec<crate::Received<M>> {
    let mut got = Vec::new();
    wait_for(&format!("{want} samples"), DISCOVERY_TIMEOUT, || {
        while let Some(r) = rx.try_recv().unwrap() {
            got.push(r);
        }
        got.len() >= want
    });
    got
}

/// Malformed samples on a bus topic never fail the subscriber. From the pinned peer (the
/// one writer of `/zulu/plant` on the topic, of another Rust type under the topic's type
/// name), a truncated payload and a flag byte of 2 are handed over as rejections with their
/// cause, between the peer's valid frames; from a bare DDS writer, a sample in an
/// encapsulation other than CDR is refused by RustDDS before decoding and handed over as such
/// (no writer to check); a truncated sample from another writer is foreign, dropped by the
/// peer check before it is decoded into anything counted against the topic.
#[test]
fn malformed_samples_on_a_bus_topic_are_refused_by_cause_and_the_flow_goes_on() {
    use crate::{Received, RejectCause};
    use raw::{RawCdrWriter, RawXmlWriter};
    let domain = test_domain(12);
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut plant = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
    let mut rx = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
    // The owner's one writer of the topic (the subscriber pins it), whose bytes are whatever
    // the test says: valid frames and malformed ones from the pinned peer itself.
    let mut owner_raw = plant
        .ros_publisher::<RawFrame>(Topic::SensorFrame.name())
        .unwrap();
    let xml = RawXmlWriter::open(
        domain,
        Topic::SensorFrame.name(),
        <SensorFrame as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    let stranger = RawCdrWriter::open(
        domain,
        Topic::SensorFrame.name(),
        <SensorFrame as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    wait_for(
        "every writer to match, the owner's pinned",
        DISCOVERY_TIMEOUT,
        || {
            rx.publisher_count() == 1
                && rx.pin_peer().is_ready()
                && owner_raw.matched_subscribers() > 0
                && xml.matched() > 0
                && stranger.matched() > 0
        },
    );
    let frame = |seq| SensorFrame {
        seq,
        stage: 1,
        engine_on: [Flag::TRUE, Flag::FALSE, Flag::FALSE],
        ..SensorFrame::default()
    };
    let valid = cdr_payload(&frame(1));
    let mut flag_two = valid.clone();
    // engine_on[1]: 200 bytes of seq, stamp and f64 fields, then the flags.
    assert_eq!(flag_two[200..203], [1, 0, 0]);
    flag_two[201] = 2;

    owner_raw.send(RawFrame(cdr_payload(&frame(0)))).unwrap();
    owner_raw.send(RawFrame(valid[..50].to_vec())).unwrap();
    owner_raw.send(RawFrame(flag_two)).unwrap();
    owner_raw.send(RawFrame(cdr_payload(&frame(2)))).unwrap();
    let got = take_outcomes(&mut rx, 4);
    let messages: Vec<_> = got.iter().filter_map(|r| r.message()).collect();
    assert_eq!(messages, [frame(0), frame(2)], "{got:?}");
    let refused: Vec<_> = got
        .iter()
        .filter_map(|r| match r {
            Received::Rejected(why) => Some(*why),
            Received::Message(_) => None,
        })
        .collect();
    assert_eq!(
        refused,
        [RejectCause::CdrTruncated, RejectCause::InvalidFlag],
        "{got:?}"
    );
    xml.write(&valid).unwrap();
    assert!(xml.acknowledged(DISCOVERY_TIMEOUT), "the reader has it");
    assert_eq!(
        take_outcomes(&mut rx, 1),
        [Received::Rejected(RejectCause::CdrEncapsulation)]
    );
    // A stranger's truncated sample: not the pinned writer's, so foreign before it is decoded.
    stranger.write(&valid[..7]).unwrap();
    wait_for(
        "the stranger's sample to be foreign",
        DISCOVERY_TIMEOUT,
        || {
            assert_eq!(
                rx.try_recv().unwrap(),
                None,
                "nothing of the stranger's is handed over"
            );
            rx.foreign() == 1
        },
    );
    owner_raw.send(RawFrame(cdr_payload(&frame(3)))).unwrap();
    assert_eq!(take_outcomes(&mut rx, 1), [Received::Message(frame(3))]);
}

/// The ground-command subscriber takes any node's samples (the ground station is foreign by
/// design): a truncated one is refused as such at once, and the next valid command arrives.
#[test]
fn a_truncated_ground_command_is_refused_and_the_next_one_arrives() {
    use crate::{Received, RejectCause};
    let domain = test_domain(13);
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)).unwrap();
    let mut rx = fsw
        .subscriber::<GroundCommand>(Topic::GroundCommand)
        .unwrap();
    let garbage = raw::RawCdrWriter::open(
        domain,
        Topic::GroundCommand.name(),
        <GroundCommand as BusMessage>::ROS_TYPE,
    )
    .unwrap();
    let mut ground = Ros2Node::open(Ros2Config::new("ground").with_domain_id(domain)).unwrap();
    let mut tx = ground
        .publisher::<GroundCommand>(Topic::GroundCommand)
        .unwrap();
    wait_for("both writers to match", DISCOVERY_TIMEOUT, || {
        garbage.matched() > 0 && tx.subscriber_count() > 0
    });
    let cmd = distinct::<GroundCommand>(5);
    garbage.write(&cdr_payload(&cmd)[..20]).unwrap();
    assert!(garbage.acknowledged(DISCOVERY_TIMEOUT));
    assert_eq!(
        take_outcomes(&mut rx, 1),
        [Received::Rejected(RejectCause::CdrTruncated)]
    );
    tx.publish(&cmd).unwrap();
    assert_eq!(take_outcomes(&mut rx, 1), [Received::Message(cmd)]);
}

/// Bytes sent as they are under the sensor frame's type name: another type on the same topic
/// as far as DDS can tell (its CDR payload is the vector's bytes, no length).
#[derive(Debug, Clone, Default)]
struct RawFrame(Vec<u8>);

impl Serialize for RawFrame {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(self.0.len())?;
        for b in &self.0 {
            t.serialize_element(b)?;
        }
        t.end()
    }
}

impl<'de> serde::Deserialize<'de> for RawFrame {
    fn deserialize<D: serde::Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        Err(serde::de::Error::custom("RawFrame is only ever written"))
    }
}

impl zulu_msgs::WireCheck for RawFrame {
    fn wire_check(&self) -> Result<(), zulu_msgs::WireFault> {
        Ok(())
    }
}

impl RosType for RawFrame {
    const ROS_TYPE: &'static str = <SensorFrame as BusMessage>::ROS_TYPE;
}

/// Without the `dds-security` feature a keystore is refused at open, never ignored.
#[cfg(not(feature = "dds-security"))]
#[test]
fn a_keystore_without_dds_security_is_refused() {
    let cfg = Ros2Config::new("fsw")
        .with_domain_id(test_domain(15))
        .with_keystore("/nonexistent/keystore");
    let e = Ros2Node::open(cfg).err().expect("refused").to_string();
    assert!(e.contains("cargo feature dds-security"), "{e}");
}

/// DDS Security (feature `dds-security`), with a keystore made by make_keystore.sh: the
/// plant's and the FSW's authenticated participants carry the bus; a participant without
/// security (whatever node name it claims) is never matched and delivers nothing; a
/// participant of another keystore (another CA) neither; and an authenticated node that is
/// not the plant may not even create a sensor-frame publisher (its signed permissions).
#[cfg(feature = "dds-security")]
mod dds_security {
    use super::*;
    use std::path::{Path, PathBuf};

    fn keystore(name: &str, nodes: &[&str]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("zulu_keystore_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("security/make_keystore.sh");
        let out = std::process::Command::new("bash")
            .arg(&script)
            .arg(&dir)
            .args(nodes)
            .output()
            .expect("run make_keystore.sh");
        assert!(
            out.status.success(),
            "make_keystore.sh: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    }

    fn secure(node: &str, domain: u16, ks: &Path) -> Ros2Node {
        Ros2Node::open(
            Ros2Config::new(node)
                .with_domain_id(domain)
                .with_keystore(ks),
        )
        .unwrap_or_else(|e| panic!("secure node {node}: {e}"))
    }

    #[test]
    fn only_authenticated_permitted_participants_reach_the_bus() {
        let domain = test_domain(16);
        let ks = keystore("main", &["plant", "fsw", "intruder"]);
        let other_ks = keystore("other", &["plant"]);
        let mut fsw = secure("fsw", domain, &ks);
        let mut plant = secure("plant", domain, &ks);
        let mut rx = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut tx = plant.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        // Without security, and with another CA's identity, both calling themselves plant.
        let mut plain = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)).unwrap();
        let mut plain_tx = plain.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut alien = secure("plant", domain, &other_ks);
        let mut alien_tx = alien.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        wait_for("the secure plant pinned", DISCOVERY_TIMEOUT, || {
            rx.pin_peer().is_ready() && tx.subscriber_count() > 0
        });
        let sent: Vec<SensorFrame> = (0..3).map(|i| distinct::<SensorFrame>(i * 100)).collect();
        for m in &sent {
            tx.publish(m).unwrap();
            let _ = plain_tx.publish(m);
            let _ = alien_tx.publish(m);
        }
        let mut got = Vec::new();
        wait_for("3 frames over DDS Security", DISCOVERY_TIMEOUT, || {
            while let Some(m) = rx.try_recv().unwrap() {
                got.push(super::valid(m));
            }
            got.len() >= 3
        });
        assert_eq!(got, sent, "encrypted and intact");
        // Given time to match, the unauthenticated ones never did: nothing of theirs arrived.
        std::thread::sleep(Duration::from_secs(2));
        for m in &sent {
            let _ = plain_tx.publish(m);
            let _ = alien_tx.publish(m);
        }
        std::thread::sleep(Duration::from_millis(500));
        assert_eq!(rx.try_recv().unwrap(), None);
        assert_eq!(
            rx.foreign(),
            0,
            "their samples never even reached the reader"
        );
        assert_eq!(
            rx.publisher_count(),
            1,
            "only the authenticated plant matched"
        );
        assert_eq!(plain_tx.subscriber_count(), 0);
        assert_eq!(alien_tx.subscriber_count(), 0);
        // Authenticated, but its permissions deny publishing the plant's topics.
        let mut intruder = secure("intruder", domain, &ks);
        let refused = intruder
            .publisher::<SensorFrame>(Topic::SensorFrame)
            .err()
            .expect("a node the permissions deny created a sensor-frame publisher")
            .to_string();
        assert!(refused.contains("security"), "{refused}");
        // What it is allowed: watching.
        assert!(intruder
            .subscriber::<SensorFrame>(Topic::SensorFrame)
            .is_ok());
        let _ = std::fs::remove_dir_all(ks);
        let _ = std::fs::remove_dir_all(other_ks);
    }

    #[test]
    fn a_missing_enclave_is_refused_with_its_path() {
        let ks = keystore("partial", &["plant"]);
        let e = Ros2Node::open(
            Ros2Config::new("fsw")
                .with_domain_id(test_domain(17))
                .with_keystore(&ks),
        )
        .err()
        .expect("refused")
        .to_string();
        assert!(e.contains("enclaves/zulu/fsw"), "{e}");
        let _ = std::fs::remove_dir_all(ks);
    }
}
