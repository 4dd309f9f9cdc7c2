//! iceoryx2 bus subscribers obey their pinned peer only ("Peers" in the zulu_bus docs): the
//! first pin needs exactly one publisher, a pinned publisher that is there is never replaced,
//! and a re-pin happens only once it is gone (its port dropped, or its process killed: iceoryx2's
//! node monitor says its node is dead). Every sample of another publisher is dropped and counted.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use zulu_bus::iox2::{Iox2Node, Iox2Publisher, Iox2Subscriber, RunPrefix};
use zulu_bus::{BusNode, PeerPin, Publisher, Received, Subscriber, Topic};
use zulu_msgs::{GroundCommand, Health, SensorFrame};

fn frame(seq: u64) -> SensorFrame {
    SensorFrame {
        seq,
        ..Default::default()
    }
}

/// Waits (bounded, generously) until `cond` holds.
fn wait_until(what: &str, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(20), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn drain(sub: &mut Iox2Subscriber<SensorFrame>) -> Vec<u64> {
    std::iter::from_fn(|| sub.try_recv().unwrap().and_then(Received::message))
        .map(|f| f.seq)
        .collect()
}

/// A publisher of `topic` on its own node `name` (a process of its own would be the same to
/// the subscriber: a node is a process's membership of the run).
fn publisher(prefix: &RunPrefix, name: &str) -> (Iox2Node, Iox2Publisher<SensorFrame>) {
    let mut node = Iox2Node::open(prefix, name).unwrap();
    let p = node.publisher::<SensorFrame>(Topic::SensorFrame).unwrap();
    (node, p)
}

#[test]
fn nothing_is_taken_before_a_peer_is_pinned() {
    let prefix = RunPrefix::unique();
    {
        let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut sub = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let (_n, mut plant) = publisher(&prefix, "plant");
        wait_until("connected", || plant.subscriber_count() > 0);
        plant.publish(&frame(1)).unwrap();
        assert_eq!(sub.try_recv().unwrap(), None, "unpinned: nothing taken");
        assert_eq!(sub.foreign(), 1, "and the sample counted");
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        plant.publish(&frame(2)).unwrap();
        assert_eq!(drain(&mut sub), [2]);
    }
    prefix.remove_files();
}

/// A forger on another node, even one that calls itself "plant", is not the pinned publisher:
/// its samples are dropped and counted, however many and whenever, and the peer's arrive
/// intact and in order.
#[test]
fn every_sample_of_another_publisher_is_dropped_and_counted() {
    let prefix = RunPrefix::unique();
    {
        let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut sub = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let (_n, mut plant) = publisher(&prefix, "plant");
        wait_until("connected", || plant.subscriber_count() > 0);
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        let pinned = sub.pinned_publisher();
        let (_f, mut forger) = publisher(&prefix, "plant");
        wait_until("the forger connected", || sub.publisher_count() == 2);
        // The forger's frames go first, ahead of the plant's (the attack: frames that arrive
        // first would be flown and the genuine ones then refused as duplicates).
        for seq in 0..5 {
            forger.publish(&frame(seq)).unwrap();
        }
        for seq in 0..5 {
            plant.publish(&frame(seq)).unwrap();
            forger.publish(&frame(seq + 100)).unwrap();
        }
        assert_eq!(drain(&mut sub), [0, 1, 2, 3, 4]);
        assert_eq!(sub.foreign(), 10);
        // Another pin while the plant's publisher is there changes nothing.
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: false });
        assert_eq!(sub.pinned_publisher(), pinned);
    }
    prefix.remove_files();
}

#[test]
fn two_publishers_at_the_first_pin_pin_none_until_one_is_left() {
    let prefix = RunPrefix::unique();
    {
        let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut sub = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let (_a, mut a) = publisher(&prefix, "plant");
        let (b_node, b) = publisher(&prefix, "plant");
        wait_until("both connected", || sub.publisher_count() == 2);
        assert_eq!(sub.pin_peer(), PeerPin::Unpinned { candidates: 2 });
        a.publish(&frame(1)).unwrap();
        assert_eq!(
            drain(&mut sub),
            Vec::<u64>::new(),
            "no guess: nothing taken"
        );
        drop((b, b_node));
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        a.publish(&frame(2)).unwrap();
        assert_eq!(drain(&mut sub), [2]);
    }
    prefix.remove_files();
}

/// The restart case in one process: the pinned publisher leaves (its port dropped, as a
/// process that ends does), a new one is the only candidate and is pinned at the next pin;
/// from then on the old one's successor is the peer and a later publisher is foreign.
#[test]
fn a_publisher_that_left_is_replaced_by_the_one_candidate_at_the_next_pin() {
    let prefix = RunPrefix::unique();
    {
        let mut plant = Iox2Node::open(&prefix, "plant").unwrap();
        let mut sub = plant.subscriber::<Health>(Topic::FswHealth).unwrap();
        let mut fsw1 = Iox2Node::open(&prefix, "fsw").unwrap();
        let p1 = fsw1.publisher::<Health>(Topic::FswHealth).unwrap();
        wait_until("fsw 1 connected", || sub.publisher_count() == 1);
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        drop((p1, fsw1));
        assert_eq!(
            sub.pin_peer(),
            PeerPin::Pinned { new: false },
            "gone, but nobody to take its place: the pin stays (nothing can come from it)"
        );
        let mut fsw2 = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut p2 = fsw2.publisher::<Health>(Topic::FswHealth).unwrap();
        wait_until("fsw 2 connected", || sub.publisher_count() == 1);
        p2.publish(&Health::default()).unwrap();
        assert_eq!(
            sub.try_recv().unwrap(),
            None,
            "not pinned before a pin call"
        );
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        let beat = Health {
            seq: 7,
            ..Default::default()
        };
        p2.publish(&beat).unwrap();
        assert_eq!(sub.try_recv().unwrap(), Some(Received::Message(beat)));
        let mut forger_node = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut forger = forger_node.publisher::<Health>(Topic::FswHealth).unwrap();
        wait_until("the forger connected", || sub.publisher_count() == 2);
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: false });
        forger.publish(&Health::default()).unwrap();
        assert_eq!(sub.try_recv().unwrap(), None);
        assert_eq!(sub.foreign(), 2);
    }
    prefix.remove_files();
}

/// Env var that makes this test binary a publishing child (see `publisher_child`).
const CHILD_PREFIX_ENV: &str = "ZULU_IOX2_PEERS_CHILD_PREFIX";

/// Not a test of its own: run by `a_killed_peer_process_is_replaced...` as a child process
/// (this binary, this test only, the env var set), it publishes sensor frames on the run
/// until it is killed.
#[test]
fn publisher_child() {
    let Ok(prefix) = std::env::var(CHILD_PREFIX_ENV) else {
        return;
    };
    let prefix = RunPrefix::new(&prefix).unwrap();
    let (_node, mut p) = publisher(&prefix, "plant");
    let t0 = Instant::now();
    let mut seq = 0;
    // Bounded: a child its parent forgot ends by itself.
    while t0.elapsed() < Duration::from_secs(60) {
        let _ = p.publish(&frame(seq));
        seq += 1;
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn spawn_child(prefix: &RunPrefix) -> Child {
    Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "publisher_child", "--nocapture"])
        .env(CHILD_PREFIX_ENV, prefix.as_str())
        .stdout(Stdio::null())
        .spawn()
        .unwrap()
}

/// The restart case across processes: the pinned publisher's process is killed (`kill -9`:
/// its port stays registered with the service, nobody removed it). While it lives, a second
/// publisher is never pinned; once it is dead (iceoryx2's node monitor), the one live
/// candidate is, at the next pin.
#[test]
fn a_killed_peer_process_is_replaced_at_the_next_pin_and_not_before() {
    let prefix = RunPrefix::unique();
    {
        let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut sub = fsw.subscriber::<SensorFrame>(Topic::SensorFrame).unwrap();
        let mut child = spawn_child(&prefix);
        wait_until("the child's frames", || {
            sub.pin_peer();
            sub.try_recv().unwrap().is_some()
        });
        let (_n, mut next) = publisher(&prefix, "plant");
        wait_until("the second publisher connected", || {
            sub.publisher_count() == 2
        });
        assert_eq!(
            sub.pin_peer(),
            PeerPin::Pinned { new: false },
            "the child lives: not replaced"
        );
        next.publish(&frame(1_000_000)).unwrap();
        let foreign_before = sub.foreign();
        wait_until("the second publisher's frame dropped", || {
            while sub.try_recv().unwrap().is_some() {}
            sub.foreign() > foreign_before
        });
        child.kill().unwrap();
        child.wait().unwrap();
        assert_eq!(
            sub.publisher_count(),
            2,
            "a killed process's port stays registered (the case the node monitor decides)"
        );
        assert_eq!(sub.pin_peer(), PeerPin::Pinned { new: true });
        while sub.try_recv().unwrap().is_some() {}
        next.publish(&frame(7)).unwrap();
        assert_eq!(drain(&mut sub), [7]);
    }
    prefix.remove_files();
}

/// Only the ground station's topic is open on the bus, and an open subscriber (monitors,
/// tests) takes every publisher's samples.
#[test]
fn the_ground_command_subscriber_and_open_subscribers_take_everyone() {
    let prefix = RunPrefix::unique();
    {
        let mut fsw = Iox2Node::open(&prefix, "fsw").unwrap();
        let mut ground = fsw
            .subscriber::<GroundCommand>(Topic::GroundCommand)
            .unwrap();
        assert_eq!(ground.pin_peer(), PeerPin::Open);
        let mut watch = fsw
            .open_subscriber::<SensorFrame>(Topic::SensorFrame)
            .unwrap();
        assert_eq!(watch.pin_peer(), PeerPin::Open);
        let (_a, mut a) = publisher(&prefix, "plant");
        let (_b, mut b) = publisher(&prefix, "other");
        wait_until("both connected", || watch.publisher_count() == 2);
        a.publish(&frame(1)).unwrap();
        b.publish(&frame(2)).unwrap();
        let mut got = drain(&mut watch);
        got.sort();
        assert_eq!(got, [1, 2]);
        assert_eq!(watch.foreign(), 0);
    }
    prefix.remove_files();
}
