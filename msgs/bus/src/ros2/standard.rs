//! Standard ROS 2 message types the Zulu bus mirrors its own messages into (docs/ros2.md), so a bare
//! ROS 2 install (rqt, PlotJuggler, Foxglove, `ros2 topic echo`) reads them with nothing built.
//!
//! Each struct is the CDR layout of the stock message, field by field, in the order of its
//! `.msg` in the Jazzy packages (`std_msgs`, `geometry_msgs`, `sensor_msgs`,
//! `diagnostic_msgs`, `rosgraph_msgs`). Strings and unbounded sequences (`DiagnosticArray`)
//! allocate: mirrors are built and published by the non-real-time monitor thread, never by the
//! real-time loop. Publish them with [`super::Ros2Node::ros_publisher`].

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, Health, PlantTruth, SensorFrame, Time, WireCheck,
    WireFault,
};

use crate::BusMessage;

/// A type with a ROS 2 name that the ROS 2 transport can publish and subscribe; its
/// [`WireCheck`] runs on every sample a subscriber takes.
pub trait RosType: Serialize + DeserializeOwned + WireCheck + Send + 'static {
    /// `package/msg/Type`, as `ros2 topic list -t` shows it.
    const ROS_TYPE: &'static str;
}

macro_rules! ros_type {
    ($($t:ty => $name:expr),* $(,)?) => {$(
        impl RosType for $t {
            const ROS_TYPE: &'static str = $name;
        }
    )*};
}

/// The standard types hold no flag and no padding (CDR only: never in shared memory), so
/// any value they decode to is one.
macro_rules! no_wire_fault {
    ($($t:ty),* $(,)?) => {$(
        impl WireCheck for $t {
            fn wire_check(&self) -> Result<(), WireFault> {
                Ok(())
            }
        }
    )*};
}

no_wire_fault!(
    Header,
    Vector3,
    Quaternion,
    Vector3Stamped,
    Imu,
    DiagnosticArray,
    Clock
);

ros_type!(
    SensorFrame => <SensorFrame as BusMessage>::ROS_TYPE,
    ActuatorCommand => <ActuatorCommand as BusMessage>::ROS_TYPE,
    FswTelemetry => <FswTelemetry as BusMessage>::ROS_TYPE,
    PlantTruth => <PlantTruth as BusMessage>::ROS_TYPE,
    Health => <Health as BusMessage>::ROS_TYPE,
    GroundCommand => <GroundCommand as BusMessage>::ROS_TYPE,
    Header => "std_msgs/msg/Header",
    Vector3 => "geometry_msgs/msg/Vector3",
    Quaternion => "geometry_msgs/msg/Quaternion",
    Vector3Stamped => "geometry_msgs/msg/Vector3Stamped",
    Imu => "sensor_msgs/msg/Imu",
    DiagnosticArray => "diagnostic_msgs/msg/DiagnosticArray",
    Clock => "rosgraph_msgs/msg/Clock",
);

/// `std_msgs/Header`: stamp (sim time on the Zulu bus) and coordinate frame name.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Self { x, y, z }
    }
}

/// `geometry_msgs/Quaternion`: note ROS order x, y, z, w (scalar last), unlike
/// `PlantTruth::quat_body_to_eci` (scalar first).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity rotation, as the ROS message's default.
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/Vector3Stamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3Stamped {
    pub header: Header,
    pub vector: Vector3,
}

/// `sensor_msgs/Imu`. SI units (rad/s, m/s^2) as REP 103 requires; a covariance whose first
/// element is -1 marks the quantity as not provided.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    pub header: Header,
    pub orientation: Quaternion,
    pub orientation_covariance: [f64; 9],
    pub angular_velocity: Vector3,
    pub angular_velocity_covariance: [f64; 9],
    pub linear_acceleration: Vector3,
    pub linear_acceleration_covariance: [f64; 9],
}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`; `level` is one of the `LEVEL_*` constants.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const LEVEL_OK: u8 = 0;
    pub const LEVEL_WARN: u8 = 1;
    pub const LEVEL_ERROR: u8 = 2;
    pub const LEVEL_STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

/// `rosgraph_msgs/Clock`, published on `/clock` so ROS tools run on sim time
/// (`use_sim_time:=true`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}
