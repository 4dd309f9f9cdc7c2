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

    /// Every topic: the bus ones, then the ground station's. Built from [`Topic::BUS`] so
    /// the two lists cannot drift apart.
    pub const ALL: [Topic; Topic::BUS.len() + 1] = {
        let mut all = [Topic::GroundCommand; Topic::BUS.len() + 1];
        let mut i = 0;
        while i < Topic::BUS.len() {
            all[i] = Topic::BUS[i];
            i += 1;
        }
        all
    };

    /// Whether a bus subscriber of this topic takes only its pinned peer's samples (see
    /// "Peers" in the crate docs): every topic between the two processes. The ground
    /// station's topic is foreign by design: its subscriber is open, and the FSW validates
    /// each command itself.
    pub fn is_peer_pinned(self) -> bool {
        self != Topic::GroundCommand
    }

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

#[cfg(test)]
mod tests {
    use super::Topic;

    /// The index of a topic in a list that must hold each variant once. The match has no
    /// wildcard, so a new variant fails to compile here until it is placed in the lists.
    fn slot(t: Topic) -> usize {
        match t {
            Topic::SensorFrame => 0,
            Topic::ActuatorCommand => 1,
            Topic::FswTelemetry => 2,
            Topic::PlantTruth => 3,
            Topic::FswHealth => 4,
            Topic::PlantHealth => 5,
            Topic::GroundCommand => 6,
        }
    }

    #[test]
    fn all_holds_every_topic_once_and_bus_all_but_the_ground_command() {
        let mut seen = [0u32; Topic::ALL.len()];
        for t in Topic::ALL {
            seen[slot(t)] += 1;
        }
        assert_eq!(seen, [1; Topic::ALL.len()], "each topic once in Topic::ALL");
        assert_eq!(Topic::ALL[..Topic::BUS.len()], Topic::BUS);
        assert!(!Topic::BUS.contains(&Topic::GroundCommand));
    }

    #[test]
    fn every_bus_topic_is_peer_pinned_and_only_the_ground_command_is_open() {
        assert!(Topic::BUS.iter().all(|t| t.is_peer_pinned()));
        assert!(!Topic::GroundCommand.is_peer_pinned());
    }

    #[test]
    fn names_are_distinct_and_relative() {
        for (i, a) in Topic::ALL.iter().enumerate() {
            assert!(!a.name().starts_with('/'), "{a:?}");
            for b in &Topic::ALL[i + 1..] {
                assert_ne!(a.name(), b.name(), "{a:?} and {b:?}");
            }
        }
    }
}
