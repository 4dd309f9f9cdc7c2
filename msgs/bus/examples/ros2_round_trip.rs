//! Bench binary: what the ROS 2 transport costs a lockstep loop, side by side.
//!
//! Two nodes (`/zulu/plant`, `/zulu/fsw`: two DDS participants in this process, over UDP
//! loopback like two processes) play lockstep: the plant publishes a `SensorFrame`, the FSW
//! busy-polls it and answers with an `ActuatorCommand`, the plant busy-polls the answer.
//! Reports the round trip and the cost of one `publish()` call (matched and unmatched), as
//! median / p99 / max, and their ratios.
//!
//! ```text
//! cargo run --release -p zulu_bus --example ros2_round_trip -- [--domain N] [--frames N]
//! ```

use std::time::Instant;

use zulu_bus::ros2::{Ros2Config, Ros2Node};
use zulu_bus::{BusNode, Publisher, Subscriber, Topic};
use zulu_msgs::{ActuatorCommand, SensorFrame, Time};

#[path = "../benches/support/mod.rs"]
mod support;
use support::{arg, poll, stats, valid};

fn main() -> Result<(), zulu_bus::BusError> {
    let domain = arg("--domain", 99) as u16;
    let frames = arg("--frames", 5000).max(100) as usize;
    let mut plant = Ros2Node::open(Ros2Config::new("plant").with_domain_id(domain))?;
    let mut fsw = Ros2Node::open(Ros2Config::new("fsw").with_domain_id(domain))?;
    let mut frames_out = plant.publisher::<SensorFrame>(Topic::SensorFrame)?;
    let mut frames_in = fsw.subscriber::<SensorFrame>(Topic::SensorFrame)?;
    let mut cmds_out = fsw.publisher::<ActuatorCommand>(Topic::ActuatorCommand)?;
    let mut cmds_in = plant.subscriber::<ActuatorCommand>(Topic::ActuatorCommand)?;
    let matched = Instant::now();
    poll("match", || {
        (frames_out.subscriber_count() > 0
            && frames_in.pin_peer().is_ready()
            && cmds_out.subscriber_count() > 0
            && cmds_in.pin_peer().is_ready())
        .then_some(())
    });
    let match_time = matched.elapsed();

    let mut round_trips = Vec::with_capacity(frames);
    let mut publish_matched = Vec::with_capacity(frames);
    for k in 0..frames as u64 {
        let frame = SensorFrame {
            seq: k,
            stamp: Time::from_secs_f64(k as f64 * 0.01),
            ..SensorFrame::default()
        };
        let t0 = Instant::now();
        frames_out.publish(&frame)?;
        publish_matched.push(t0.elapsed());
        let got = poll("frame", || {
            frames_in.try_recv().expect("receive").map(valid)
        });
        let cmd = ActuatorCommand {
            seq: got.seq,
            stamp: got.stamp,
            ..ActuatorCommand::default()
        };
        cmds_out.publish(&cmd)?;
        let answer = poll("command", || {
            cmds_in.try_recv().expect("receive").map(valid)
        });
        assert_eq!(answer.seq, k);
        round_trips.push(t0.elapsed());
    }

    // The same publish with nobody listening (a topic no one subscribes).
    let mut lonely = plant.ros_publisher::<SensorFrame>("bench/unmatched")?;
    let mut publish_unmatched = Vec::with_capacity(frames);
    for k in 0..frames as u64 {
        let t0 = Instant::now();
        lonely.send(SensorFrame {
            seq: k,
            ..SensorFrame::default()
        })?;
        publish_unmatched.push(t0.elapsed());
    }

    let rt = stats(round_trips);
    let pm = stats(publish_matched);
    let pu = stats(publish_unmatched);
    println!(
        "ros2_round_trip: {frames} lockstep frames, domain {domain}, endpoints matched in {:.0} ms",
        match_time.as_secs_f64() * 1e3
    );
    println!(
        "{:<34} {:>10} {:>10} {:>10}",
        "", "median us", "p99 us", "max us"
    );
    for (name, s) in [
        ("round trip (frame + command)", &rt),
        ("publish(), reader matched", &pm),
        ("publish(), no reader", &pu),
    ] {
        println!(
            "{name:<34} {:>10.1} {:>10.1} {:>10.1}",
            s.median_us, s.p99_us, s.max_us
        );
    }
    println!(
        "ratios: round trip / publish (median) = {:.1}; publish matched / unmatched (median) = {:.2}",
        rt.median_us / pm.median_us,
        pm.median_us / pu.median_us
    );
    println!(
        "dropped: frames {}, commands {}, unmatched {}",
        frames_out.dropped(),
        cmds_out.dropped(),
        lonely.dropped()
    );
    Ok(())
}
