//! The iceoryx2 transport carries every bus message intact, isolates runs by prefix and
//! removes a run's files.

use zulu_bus::iox2::{Iox2Node, RunPrefix};
use zulu_bus::{BusMessage, BusNode, PeerPin, Publisher, Received, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, FswTelemetry, Health, PlantTruth, SensorFrame};

/// The message of a sample; this test's publishers send only valid messages.
fn valid<M: std::fmt::Debug>(r: Received<M>) -> M {
    match r {
        Received::Message(m) => m,
        Received::Rejected(why) => panic!("a valid message was refused: {why:?}"),
    }
}

/// A message whose every field holds a different value (integers count up, floats carry
/// fractions, bools are true), so a dropped, swapped or truncated field shows.
fn distinct<M: BusMessage>(seed: u64) -> M {
    fn fill(v: &mut serde_json::Value, n: &mut u64) {
        match v {
            serde_json::Value::Number(num) => {
                *n += 1;
                *v = if num.is_f64() {
                    serde_json::json!(*n as f64 + 0.123_456_789_012_345)
                } else {
                    serde_json::json!(*n % 200)
                };
            }
            serde_json::Value::Bool(b) => *b = true,
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| fill(x, n)),
            serde_json::Value::Object(o) => o.values_mut().for_each(|x| fill(x, n)),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(M::default()).expect("serialise default");
    let mut n = seed;
    fill(&mut v, &mut n);
    serde_json::from_value(v).expect("deserialise filled")
}

fn wait_connected<M: BusMessage>(p: &impl Publisher<M>) {
    let t0 = std::time::Instant::now();
    while p.subscriber_count() == 0 {
        assert!(t0.elapsed().as_secs() < 5, "subscriber never connected");
        std::thread::yield_now();
    }
}

fn roundtrip<M: BusMessage + PartialEq>(a: &mut Iox2Node, b: &mut Iox2Node, topic: Topic) {
    let mut sub = b.subscriber::<M>(topic).expect("subscriber");
    let mut publ = a.publisher::<M>(topic).expect("publisher");
    wait_connected(&publ);
    assert_eq!(sub.publisher_count(), 1, "{}", M::TYPE_NAME);
    assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
    let sent: Vec<M> = (0..5).map(|k| distinct::<M>(k * 1000)).collect();
    for m in &sent {
        publ.publish(m).expect("publish");
    }
    let got: Vec<M> = std::iter::from_fn(|| sub.try_recv().expect("receive").map(valid)).collect();
    assert_eq!(got, sent, "{} changed on the way", M::TYPE_NAME);
    assert_ne!(
        got[0],
        M::default(),
        "{}: test values must differ from default",
        M::TYPE_NAME
    );
}

#[test]
fn every_message_type_arrives_intact_and_in_order() {
    let prefix = RunPrefix::unique();
    {
        let mut a = Iox2Node::open(&prefix, "sender").unwrap();
        let mut b = Iox2Node::open(&prefix, "receiver").unwrap();
        roundtrip::<SensorFrame>(&mut a, &mut b, Topic::SensorFrame);
        roundtrip::<ActuatorCommand>(&mut a, &mut b, Topic::ActuatorCommand);
        roundtrip::<FswTelemetry>(&mut a, &mut b, Topic::FswTelemetry);
        roundtrip::<PlantTruth>(&mut a, &mut b, Topic::PlantTruth);
        roundtrip::<Health>(&mut a, &mut b, Topic::FswHealth);
        roundtrip::<Health>(&mut a, &mut b, Topic::PlantHealth);
    }
    prefix.remove_files();
}

#[test]
fn lockstep_depth_never_drops_and_overflow_drops_oldest() {
    let prefix = RunPrefix::unique();
    {
        let mut a = Iox2Node::open(&prefix, "a").unwrap();
        let mut b = Iox2Node::open(&prefix, "b").unwrap();
        let mut sub = b.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut publ = a.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        wait_connected(&publ);
        assert!(sub.pin_peer().is_ready());
        let n = zulu_bus::iox2::SUBSCRIBER_BUFFER as u64 + 3;
        for seq in 0..n {
            publ.publish(&SensorFrame {
                seq,
                ..Default::default()
            })
            .unwrap();
        }
        let seqs: Vec<u64> = std::iter::from_fn(|| sub.try_recv().unwrap().map(valid))
            .map(|m| m.seq)
            .collect();
        // The buffer keeps the newest SUBSCRIBER_BUFFER samples, in order.
        assert_eq!(seqs, (3..n).collect::<Vec<_>>());
    }
    prefix.remove_files();
}

#[test]
fn runs_with_different_prefixes_never_cross_deliver() {
    let (p1, p2) = (RunPrefix::new("zulu_iso_a_").unwrap(), RunPrefix::unique());
    {
        let mut a1 = Iox2Node::open(&p1, "plant").unwrap();
        let mut a2 = Iox2Node::open(&p2, "plant").unwrap();
        let mut b2 = Iox2Node::open(&p2, "fsw").unwrap();
        let mut pub1 = a1.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut sub2 = b2.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut pub2 = a2.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
        wait_connected(&pub2);
        assert_eq!(pub1.subscriber_count(), 0, "run 1 sees run 2's subscriber");
        assert_eq!(sub2.publisher_count(), 1, "run 2 sees run 1's publisher");
        assert!(sub2.pin_peer().is_ready());
        pub1.publish(&SensorFrame {
            seq: 1,
            ..Default::default()
        })
        .unwrap();
        pub2.publish(&SensorFrame {
            seq: 2,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(sub2.try_recv().unwrap().map(|m| valid(m).seq), Some(2));
        assert_eq!(sub2.try_recv().unwrap(), None);
    }
    p1.remove_files();
    p2.remove_files();
}

#[test]
fn a_finished_run_leaves_no_files() {
    let prefix = RunPrefix::unique();
    {
        let mut a = Iox2Node::open(&prefix, "a").unwrap();
        let _p = a.publisher::<Health>(Topic::FswHealth).unwrap();
        assert!(
            !prefix.files().is_empty(),
            "a live run has files under its prefix"
        );
    }
    prefix.remove_files();
    assert_eq!(prefix.files(), Vec::<std::path::PathBuf>::new());
}

#[test]
fn bad_prefixes_are_refused() {
    assert!(RunPrefix::new("").is_err());
    assert!(RunPrefix::new("has/slash").is_err());
    assert!(RunPrefix::new(&"x".repeat(49)).is_err());
    assert!(RunPrefix::new("zulu_run-1_").is_ok());
}

/// What one side of a flight opens at start-up, in its own order (the plant and the FSW open
/// the same services in opposite orders, at the same moment). `start` is passed by both sides
/// twice: before the first endpoint, and once both are connected.
fn open_side(prefix: &RunPrefix, plant: bool, start: &std::sync::Barrier) -> Iox2Node {
    let mut node = Iox2Node::open(prefix, if plant { "plant" } else { "fsw" }).unwrap();
    start.wait();
    if plant {
        let cmd = node.subscriber::<ActuatorCommand>(Topic::ActuatorCommand);
        let fsw_health = node.subscriber::<Health>(Topic::FswHealth);
        let sensors = node.publisher::<SensorFrame>(Topic::SensorFrame);
        let truth = node.publisher::<PlantTruth>(Topic::PlantTruth);
        let health = node.publisher::<Health>(Topic::PlantHealth);
        let sensors = sensors.expect("plant: sensor publisher");
        let cmd = cmd.expect("plant: command subscriber");
        let (_h, _t, _f) = (health.unwrap(), truth.unwrap(), fsw_health.unwrap());
        let t0 = std::time::Instant::now();
        while sensors.subscriber_count() == 0 || cmd.publisher_count() == 0 {
            assert!(t0.elapsed().as_secs() < 5, "the FSW side never connected");
            std::thread::yield_now();
        }
        // Both sides keep their endpoints until both have seen the other's.
        start.wait();
    } else {
        let sensors = node.subscriber::<SensorFrame>(Topic::SensorFrame);
        let plant_health = node.subscriber::<Health>(Topic::PlantHealth);
        let cmd = node.publisher::<ActuatorCommand>(Topic::ActuatorCommand);
        let tlm = node.publisher::<FswTelemetry>(Topic::FswTelemetry);
        let health = node.publisher::<Health>(Topic::FswHealth);
        let sensors = sensors.expect("fsw: sensor subscriber");
        let cmd = cmd.expect("fsw: command publisher");
        let (_h, _t, _p) = (health.unwrap(), tlm.unwrap(), plant_health.unwrap());
        let t0 = std::time::Instant::now();
        while sensors.publisher_count() == 0 || cmd.subscriber_count() == 0 {
            assert!(t0.elapsed().as_secs() < 5, "the plant side never connected");
            std::thread::yield_now();
        }
        start.wait();
    }
    node
}

#[test]
fn two_sides_opening_the_same_services_at_the_same_moment_both_get_every_endpoint() {
    // The start-up race of every flight, many times over: each round both sides open their
    // five endpoints at once (a barrier), in opposite orders, on a fresh run. Every endpoint
    // must be made (none refused because the peer was creating it) and the two sides connect.
    for round in 0..20 {
        let prefix = RunPrefix::unique();
        let start = std::sync::Arc::new(std::sync::Barrier::new(2));
        let sides: Vec<_> = [true, false]
            .into_iter()
            .map(|plant| {
                let (prefix, start) = (prefix.clone(), start.clone());
                std::thread::spawn(move || open_side(&prefix, plant, &start))
            })
            .collect();
        let nodes: Vec<Iox2Node> = sides
            .into_iter()
            .map(|s| {
                s.join()
                    .unwrap_or_else(|_| panic!("round {round}: a side failed"))
            })
            .collect();
        drop(nodes);
        prefix.remove_files();
        assert_eq!(prefix.files(), Vec::<std::path::PathBuf>::new());
    }
}

#[test]
fn a_runs_description_files_are_on_tmpfs_under_the_zulu_root() {
    let prefix = RunPrefix::unique();
    {
        let mut a = Iox2Node::open(&prefix, "a").unwrap();
        let _p = a.publisher::<Health>(Topic::FswHealth).unwrap();
        let files = prefix.files();
        let under_root = files
            .iter()
            .filter(|f| f.starts_with(zulu_bus::iox2::ROOT_DIR))
            .count();
        assert!(
            under_root > 0,
            "no node or service description under {}: {files:?}",
            zulu_bus::iox2::ROOT_DIR
        );
        assert!(
            files.iter().all(|f| f.starts_with("/dev/shm/")),
            "a run file off tmpfs: {files:?}"
        );
        assert!(
            !std::path::Path::new("/tmp/iceoryx2")
                .read_dir()
                .map(|d| d
                    .flatten()
                    .any(|e| e.path().to_string_lossy().contains(prefix.as_str())))
                .unwrap_or(false),
            "files of this run under iceoryx2's default root /tmp/iceoryx2"
        );
    }
    prefix.remove_files();
}
