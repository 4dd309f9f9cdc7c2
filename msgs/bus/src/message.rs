use iceoryx2::prelude::ZeroCopySend;
use serde::{de::DeserializeOwned, Serialize};
use zerocopy::{FromBytes, Immutable, IntoBytes, KnownLayout};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame, WireCheck,
};

/// A message the bus can carry on either transport: plain old data for iceoryx2, serde for the
/// CDR of ROS 2, and the names each side needs. Valid for every bit pattern and without
/// implicit padding (`FromBytes`, `IntoBytes`: what another process leaves in shared memory is
/// always a value), and checked by [`WireCheck`] before any subscriber hands it over.
pub trait BusMessage:
    ZeroCopySend
    + FromBytes
    + IntoBytes
    + Immutable
    + KnownLayout
    + WireCheck
    + Serialize
    + DeserializeOwned
    + Copy
    + Default
    + core::fmt::Debug
    + Send
    + 'static
{
    /// ROS 2 type name, as `ros2 topic list -t` shows it.
    const ROS_TYPE: &'static str;
    /// The type's name alone (the `.msg` file stem).
    const TYPE_NAME: &'static str;
}

macro_rules! bus_message {
    ($($t:ident),* $(,)?) => {$(
        impl BusMessage for $t {
            const ROS_TYPE: &'static str = concat!("zulu_msgs/msg/", stringify!($t));
            const TYPE_NAME: &'static str = stringify!($t);
        }
    )*};
}

bus_message!(
    SensorFrame,
    ActuatorCommand,
    FswTelemetry,
    PlantTruth,
    Health,
    GroundCommand,
    GroundCommandVerdict
);
