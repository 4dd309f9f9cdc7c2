/// The topics of the Zulu bus. Names are relative: ROS 2 places them under the `/zulu`
/// namespace (`/zulu/sensor_frame`), iceoryx2 under the run's prefix (`zulu/sensor_frame`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    /// Plant to FSW, one per frame.
    SensorFrame,
    /// FSW to plant, one per frame.
    ActuatorCommand,
    /// FSW to ground.
    FswTelemetry,
    /// Plant to ground.
    PlantTruth,
    /// Heartbeat of the FSW.
    FswHealth,
    /// Heartbeat of the plant.
    PlantHealth,
    /// Ground station to FSW, on ROS 2 only and only when the config enables ground commands.
    /// Unlike every other topic its publisher is a foreign node (the ground station).
    GroundCommand,
}

impl Topic {
    /// The topics between the two processes (the bus traffic both record, `flight.mcap`).
    pub const BUS: [Topic; 6] = [
        Topic::SensorFrame,
        Topic::ActuatorCommand,
        Topic::FswTelemetry,
        Topic::PlantTruth,
        Topic::FswHealth,
        Topic::PlantHealth,
    ];

    /// Every topic: the bus ones and the ground station's.
    pub const ALL: [Topic; 7] = [
        Topic::SensorFrame,
        Topic::ActuatorCommand,
        Topic::FswTelemetry,
        Topic::PlantTruth,
        Topic::FswHealth,
        Topic::PlantHealth,
        Topic::GroundCommand,
    ];

    /// The topic's name under the namespace.
    pub fn name(self) -> &'static str {
        match self {
            Topic::SensorFrame => "sensor_frame",
            Topic::ActuatorCommand => "actuator_command",
            Topic::FswTelemetry => "fsw_telemetry",
            Topic::PlantTruth => "plant_truth",
            Topic::FswHealth => "fsw/health",
            Topic::PlantHealth => "plant/health",
            Topic::GroundCommand => "ground_command",
        }
    }
}
