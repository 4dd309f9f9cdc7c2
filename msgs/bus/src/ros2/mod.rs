//! The ROS 2 transport (cargo feature `ros2`): the Zulu bus over DDS with `ros2-client`
//! 0.12 / RustDDS 0.15, visible to stock ROS 2 Jazzy tools (rclpy, `ros2 topic`, rqt).
//!
//! # What a ROS 2 user sees
//! * One node per process: `/zulu/fsw`, `/zulu/plant` (the `node_name` of [`Ros2Config`]).
//! * One topic per [`crate::Topic`], named `/zulu/<Topic::name()>` (`/zulu/sensor_frame`,
//!   `/zulu/actuator_command`, `/zulu/fsw_telemetry`, `/zulu/plant_truth`,
//!   `/zulu/fsw/health`, `/zulu/plant/health`), typed `zulu_msgs/msg/<Type>`
//!   ([`crate::BusMessage::ROS_TYPE`]; the `.msg` files are `msgs/msg/*.msg`).
//! * QoS reliable, volatile, keep-last 10 ([`bus_qos`]) on every topic.
//! * Standard-type mirrors (docs/ros2.md): types in [`standard`], conversions in [`mirror`]: `sensor_msgs/Imu`,
//!   `geometry_msgs/Vector3Stamped`, `diagnostic_msgs/DiagnosticArray`, `rosgraph_msgs/Clock`,
//!   published with [`Ros2Node::ros_publisher`] on any name (`"imu"` is `/zulu/imu`,
//!   `"/clock"` stays absolute).
//!
//! # Using it from a process
//! ```no_run
//! use zulu_bus::ros2::{Ros2Config, Ros2Node};
//! use zulu_bus::{BusNode, Publisher, Subscriber, Topic};
//! use zulu_msgs::{ActuatorCommand, SensorFrame};
//!
//! // Domain: `[run]` config value if any (`with_domain_id`), else ROS_DOMAIN_ID, else 0.
//! let mut node = Ros2Node::open(Ros2Config::new("plant"))?;
//! let mut frames = node.publisher::<SensorFrame>(Topic::SensorFrame)?;
//! let mut commands = node.subscriber::<ActuatorCommand>(Topic::ActuatorCommand)?;
//! // Handshake: volatile QoS, so a sample sent before the reader matched is lost; the
//! // subscriber takes nothing until it has pinned the FSW's writer.
//! while frames.subscriber_count() == 0 || !commands.pin_peer().is_ready() {
//!     std::thread::sleep(std::time::Duration::from_millis(10));
//! }
//! frames.publish(&SensorFrame::default())?;
//! if let Some(cmd) = commands.try_recv()? { /* ... */ let _ = cmd; }
//! # Ok::<(), zulu_bus::BusError>(())
//! ```
//! Endpoints are `Send`: a publisher can be moved to the thread that uses it.
//!
//! # Blocking behaviour (read before calling it from a real-time loop)
//! * [`Ros2Subscriber::take`] / `try_recv` never block.
//! * [`Ros2Publisher::send`] / `publish` serialise and enqueue without waiting for the
//!   network; when 10 samples are unacknowledged (a slow participant, or one killed with
//!   `kill -9` whose lease has not expired: bus-notes saw ~46 s of that once) they wait at most
//!   [`Ros2Config::publish_max_block`] (default zero: no wait), then drop the sample, count it
//!   ([`Ros2Publisher::dropped`]) and return `BusError::Send`. ros2-client's own default would
//!   wait 100 ms. Measured here (`examples/ros2_round_trip.rs`, release, busy 2-core VM): a
//!   matched publish costs ~18 us median, 56-87 us p99, a few ms at worst (preemption; it takes
//!   locks shared with RustDDS's threads); unmatched ~0.5 us.
//! * So: the real-time FSW loop calls `publish` only for what control needs on the bus itself
//!   (its one actuator command per cycle when `transport = "ros2"`); telemetry and health go
//!   through a bounded lock-free queue that a non-real-time thread drains into publishers.
//! * A `BusError::Send` from `publish` is a dropped sample, not a broken bus: count it and go
//!   on (the peer's staleness watchdog handles a lost frame). A lockstep run that prefers
//!   waiting over dropping can set `publish_max_block` (e.g. 50 ms): lockstep is not real time.
//! * Matched counts are kept current by a thread per node (`zulu-ros2-match`) that reads
//!   RustDDS's participant status events; it ends with the node and its last endpoint.
//!   ros2-client's `Spinner` is deliberately not run: it would add a `/clock` reader of the
//!   wrong type (`builtin_interfaces/msg/Time`) to every node's graph entry.
//!
//! # Only the pinned writer's samples
//! A subscriber from [`crate::BusNode::subscriber`] takes samples only from its pinned peer, one
//! DDS writer identified by its GUID ("Peers" in the crate docs). The writer pinned is the one
//! matched writer that `ros_discovery_info` places under the node that owns the topic
//! ([`topic_source`]: `/zulu/plant` publishes `sensor_frame`, `plant_truth`, `plant/health`;
//! `/zulu/fsw` the rest); after the pin, samples of every other writer are dropped and counted
//! ([`Ros2Subscriber::foreign`]), whatever node name it claims, so ROS 2 tools stay read-only
//! and a node that calls itself `/zulu/plant` later is not obeyed. `publisher_count()` counts
//! only the owner's writers (the candidates). So a process opened with node name `fsw` must
//! be the one publishing the FSW's topics (as the `fsw` binary is). Without DDS Security a
//! GUID can be forged on the network: `docs/security.md`.
//!
//! # Malformed samples
//! Decoding never fails a subscriber: a sample whose CDR is not the topic's type, or whose
//! flags are not 0/1, is consumed and handed over as [`crate::Received::Rejected`] with its
//! cause ([`decode`] runs one sample through the same path), after the peer check; the
//! caller counts it and goes on.
//!
//! # Isolation
//! Each run (and each test) uses its own DDS domain id; two runs in one domain cross-deliver.

mod config;
mod decode;
mod endpoint;
mod matching;
pub mod mirror;
mod node;
mod qos;
pub mod raw;
pub mod standard;

pub use config::{Ros2Config, MAX_DOMAIN_ID, ROS_DOMAIN_ID_ENV};
pub use decode::{decode, ENCAPSULATION_HEADER_LEN};
pub use endpoint::{Ros2Publisher, Ros2Subscriber};
pub use node::{topic_path, topic_source, Ros2Node, NAMESPACE};
pub use qos::{bus_qos, HISTORY_DEPTH};
pub use standard::RosType;

#[cfg(test)]
mod tests;
