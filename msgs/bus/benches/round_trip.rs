//! Bench binary: the sensor-to-command round trip on iceoryx2 and on ROS 2, in the
//! same run, with the two endpoints pinned to the two cores of the flight machine.
//!
//! Two threads play one real-time frame each round: the "plant" thread (pinned to core
//! `--plant-core`, default 0) stamps CLOCK_MONOTONIC, publishes a `SensorFrame`, and
//! busy-polls the answer; the "FSW" thread (pinned to `--fsw-core`, default 1) busy-polls the
//! frame and answers with the matching `ActuatorCommand` at once (no control law: this is the
//! transport's share of the flight's `sensor_to_command_us`). Each thread opens its own bus
//! node, as the two processes of a flight do; iceoryx2 goes through shared memory, ROS 2
//! through two DDS participants over UDP loopback, exactly as between two processes.
//!
//! Prints median / p99 / p99.9 / max of both transports and the ROS 2 / iceoryx2 ratios.
//!
//! ```text
//! cargo bench -p zulu_bus --bench round_trip -- [--frames N] [--warmup N] [--domain N]
//!                                               [--plant-core C] [--fsw-core C]
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use zulu_bus::iox2::{Iox2Node, RunPrefix};
use zulu_bus::ros2::{Ros2Config, Ros2Node};
use zulu_bus::{BusError, BusNode, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, SensorFrame, Time};

mod support;
use support::{arg, poll, stats, valid};

/// Pins the calling thread; says so when the machine does not have that core.
fn pin(core: usize, who: &str) {
    let ids = core_affinity::get_core_ids().unwrap_or_default();
    match ids.into_iter().find(|c| c.id == core) {
        Some(id) if core_affinity::set_for_current(id) => {}
        _ => eprintln!("round_trip: warning: {who} thread could not be pinned to core {core}"),
    }
}

/// Runs `warmup + frames` round trips between a plant thread on `plant_core` and an FSW
/// thread on `fsw_core`, each opening its own node; returns the timed `frames`.
fn round_trips<N, P, F>(
    open_plant: P,
    open_fsw: F,
    warmup: usize,
    frames: usize,
    plant_core: usize,
    fsw_core: usize,
) -> Result<Vec<Duration>, BusError>
where
    N: BusNode,
    P: FnOnce() -> Result<N, BusError> + Send + 'static,
    F: FnOnce() -> Result<N, BusError> + Send + 'static,
{
    let total = warmup + frames;
    // The FSW thread must not quit before the plant has seen its endpoints matched.
    let plant_done = Arc::new(AtomicBool::new(false));
    let done = plant_done.clone();
    let fsw = thread::spawn(move || -> Result<(), BusError> {
        pin(fsw_core, "FSW");
        let mut node = open_fsw()?;
        let mut frames_in = node.subscriber::<SensorFrame>(Topic::SensorFrame)?;
        let mut cmds_out = node.publisher::<ActuatorCommand>(Topic::ActuatorCommand)?;
        poll("plant endpoints", || {
            (frames_in.pin_peer().is_ready() && cmds_out.subscriber_count() > 0).then_some(())
        });
        for _ in 0..total {
            let frame = poll("sensor frame", || {
                frames_in.try_recv().expect("receive").map(valid)
            });
            cmds_out.publish(&ActuatorCommand {
                seq: frame.seq,
                stamp: frame.stamp,
                ..ActuatorCommand::default()
            })?;
        }
        while !done.load(Ordering::Acquire) {
            thread::sleep(Duration::from_millis(1));
        }
        Ok(())
    });

    let plant = thread::spawn(move || -> Result<Vec<Duration>, BusError> {
        pin(plant_core, "plant");
        let mut node = open_plant()?;
        let mut frames_out = node.publisher::<SensorFrame>(Topic::SensorFrame)?;
        let mut cmds_in = node.subscriber::<ActuatorCommand>(Topic::ActuatorCommand)?;
        poll("FSW endpoints", || {
            (frames_out.subscriber_count() > 0 && cmds_in.pin_peer().is_ready()).then_some(())
        });
        // ROS 2 discovery is per endpoint pair: give the reverse direction a moment too.
        thread::sleep(Duration::from_millis(200));
        let mut out = Vec::with_capacity(frames);
        for k in 0..total as u64 {
            let frame = SensorFrame {
                seq: k,
                stamp: Time::from_secs_f64(k as f64 * 0.01),
                ..SensorFrame::default()
            };
            let t0 = Instant::now(); // CLOCK_MONOTONIC, as the plant's timing record
            frames_out.publish(&frame)?;
            let cmd = poll("actuator command", || {
                cmds_in.try_recv().expect("receive").map(valid)
            });
            let rtt = t0.elapsed();
            assert_eq!(cmd.seq, k, "round_trip: the answer is for another frame");
            if k as usize >= warmup {
                out.push(rtt);
            }
        }
        plant_done.store(true, Ordering::Release);
        Ok(out)
    });
    let samples = plant.join().expect("plant thread panicked")?;
    fsw.join().expect("FSW thread panicked")?;
    Ok(samples)
}

fn main() -> Result<(), BusError> {
    let frames = arg("--frames", 20_000).max(1000) as usize;
    let warmup = arg("--warmup", 500) as usize;
    let plant_core = arg("--plant-core", 0) as usize;
    let fsw_core = arg("--fsw-core", 1) as usize;
    // A domain of its own, so flights running beside the bench are not matched with it.
    let domain = arg("--domain", 150 + u64::from(std::process::id()) % 80) as u16;

    let prefix = RunPrefix::unique();
    let (p1, p2) = (prefix.clone(), prefix.clone());
    let iox2 = round_trips(
        move || Iox2Node::open(&p1, "plant"),
        move || Iox2Node::open(&p2, "fsw"),
        warmup,
        frames,
        plant_core,
        fsw_core,
    );
    prefix.remove_files();
    let iox2 = stats(iox2?);

    let ros2 = stats(round_trips(
        move || Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain)),
        move || Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain)),
        warmup,
        frames,
        plant_core,
        fsw_core,
    )?);

    println!(
        "round_trip: sensor frame -> actuator command, {frames} timed round trips each \
         (+{warmup} warm-up), plant thread on core {plant_core}, FSW thread on core {fsw_core}, \
         busy-polling, ROS 2 domain {domain}"
    );
    println!(
        "{:<10} {:>11} {:>11} {:>11} {:>11}",
        "transport", "median us", "p99 us", "p99.9 us", "max us"
    );
    for (name, s) in [("iceoryx2", &iox2), ("ros2", &ros2)] {
        println!(
            "{name:<10} {:>11.2} {:>11.2} {:>11.2} {:>11.1}",
            s.median_us, s.p99_us, s.p999_us, s.max_us
        );
    }
    println!(
        "ratio ros2/iceoryx2: median {:.1}x, p99 {:.1}x",
        ros2.median_us / iox2.median_us,
        ros2.p99_us / iox2.p99_us
    );
    Ok(())
}
