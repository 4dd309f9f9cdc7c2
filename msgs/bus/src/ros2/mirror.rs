//! Conversions from the Zulu bus messages to the standard ROS 2 types of [`super::standard`]
//! (docs/ros2.md): what a monitor thread publishes beside the `zulu_msgs` topics so stock tools
//! plot the flight with nothing built.
//!
//! Units: the standard types are SI (REP 103), the bus uses the seed's feet, so lengths and
//! accelerations are converted here (1 ft = 0.3048 m exactly); angles stay radians. Frames
//! follow REP 105's aerospace suffixes: body axes are `base_link_frd` (x forward, y right,
//! z down, as on the bus), the navigation frame is `ned`. Stamps stay simulation time.

use zulu_msgs::{Health, NodeId, NodeState, SensorFrame, Time};

use super::standard::{
    Clock, DiagnosticArray, DiagnosticStatus, Header, Imu, KeyValue, Quaternion, Vector3Stamped,
};

/// Metres per international foot (exact, by definition).
pub const M_PER_FT: f64 = 0.3048;
/// `frame_id` of body-axis quantities.
pub const BODY_FRAME: &str = "base_link_frd";
/// `frame_id` of local-NED quantities.
pub const NED_FRAME: &str = "ned";

fn header(stamp: Time, frame: &str) -> Header {
    Header {
        stamp,
        frame_id: frame.to_string(),
    }
}

/// The quaternion (ROS order x, y, z, w) of 3-2-1 Euler angles phi, theta, psi: the body's
/// attitude w.r.t. local NED.
///
/// ```
/// use zulu_bus::ros2::mirror::quaternion_from_euler_321;
/// let q = quaternion_from_euler_321([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// assert!((q.z - 0.5f64.sqrt()).abs() < 1e-15 && (q.w - 0.5f64.sqrt()).abs() < 1e-15);
/// ```
pub fn quaternion_from_euler_321([phi, theta, psi]: [f64; 3]) -> Quaternion {
    let (sr, cr) = (phi / 2.0).sin_cos();
    let (sp, cp) = (theta / 2.0).sin_cos();
    let (sy, cy) = (psi / 2.0).sin_cos();
    Quaternion {
        w: cr * cp * cy + sr * sp * sy,
        x: sr * cp * cy - cr * sp * sy,
        y: cr * sp * cy + sr * cp * sy,
        z: cr * cp * sy - sr * sp * cy,
    }
}

/// `sensor_msgs/Imu` of a sensor frame: gyro rates (rad/s), accelerometer specific force
/// (converted to m/s^2), and the navigation attitude as orientation w.r.t. NED. Covariances
/// are unknown to the bus: all zero, the ROS convention for "unknown".
pub fn imu_from_sensor_frame(frame: &SensorFrame) -> Imu {
    let accel = frame.accel_specific_force_ft_s2.map(|a| a * M_PER_FT);
    Imu {
        header: header(frame.stamp, BODY_FRAME),
        orientation: quaternion_from_euler_321(frame.nav_euler_rad),
        angular_velocity: frame.gyro_rate_rad_s.into(),
        linear_acceleration: accel.into(),
        ..Imu::default()
    }
}

/// `geometry_msgs/Vector3Stamped` of the navigation velocity in NED (converted to m/s).
pub fn velocity_ned_from_sensor_frame(frame: &SensorFrame) -> Vector3Stamped {
    Vector3Stamped {
        header: header(frame.stamp, NED_FRAME),
        vector: frame.nav_vel_ned_ft_s.map(|v| v * M_PER_FT).into(),
    }
}

/// `rosgraph_msgs/Clock` at `stamp` (simulation time), for `/clock`.
pub fn clock(stamp: Time) -> Clock {
    Clock { clock: stamp }
}

/// The diagnostic level of a node state: nominal/finished OK, starting and safe mode WARN,
/// a lost peer or a failure ERROR.
pub fn diagnostic_level(state: u8) -> u8 {
    match state {
        s if s == NodeState::Nominal as u8 || s == NodeState::Finished as u8 => {
            DiagnosticStatus::LEVEL_OK
        }
        s if s == NodeState::Starting as u8 || s == NodeState::Safe as u8 => {
            DiagnosticStatus::LEVEL_WARN
        }
        _ => DiagnosticStatus::LEVEL_ERROR,
    }
}

fn state_name(state: u8) -> &'static str {
    [
        (NodeState::Starting, "starting"),
        (NodeState::Nominal, "nominal"),
        (NodeState::PeerLost, "peer lost"),
        (NodeState::Safe, "safe mode"),
        (NodeState::Finished, "finished"),
        (NodeState::Failed, "failed"),
    ]
    .into_iter()
    .find(|(s, _)| *s as u8 == state)
    .map_or("unknown state", |(_, name)| name)
}

/// `diagnostic_msgs/DiagnosticArray` of one heartbeat: one status named `zulu/<node>` with
/// the heartbeat's counters as key/values. Allocates (strings): monitor thread only.
pub fn diagnostics_from_health(health: &Health) -> DiagnosticArray {
    let node = match health.node {
        n if n == NodeId::Fsw as u8 => "fsw",
        n if n == NodeId::Plant as u8 => "plant",
        _ => "unknown",
    };
    let kv = |key: &str, value: u64| KeyValue {
        key: key.to_string(),
        value: value.to_string(),
    };
    DiagnosticArray {
        header: header(health.stamp, ""),
        status: vec![DiagnosticStatus {
            level: diagnostic_level(health.state),
            name: format!("zulu/{node}"),
            message: state_name(health.state).to_string(),
            hardware_id: node.to_string(),
            values: vec![
                kv("seq", health.seq),
                kv("peer_last_seq", health.peer_last_seq),
                kv("frames_received", health.frames_received),
                kv("frames_rejected", health.frames_rejected),
                kv("peer_timeouts", health.peer_timeouts),
                kv("peer_recoveries", health.peer_recoveries),
            ],
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros2::standard::Vector3;

    fn rotate(q: Quaternion, v: [f64; 3]) -> [f64; 3] {
        // v' = q v q*, for a unit quaternion.
        let (w, x, y, z) = (q.w, q.x, q.y, q.z);
        let r = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
    }

    #[test]
    fn euler_321_quaternion_points_the_nose_where_the_angles_say() {
        // Pitch up 30 deg, heading 90 deg (east): the body x axis points east and up (-down).
        let (theta, psi) = (30f64.to_radians(), 90f64.to_radians());
        let q = quaternion_from_euler_321([0.0, theta, psi]);
        let nose = rotate(q, [1.0, 0.0, 0.0]);
        let expected = [0.0, theta.cos(), -theta.sin()];
        for i in 0..3 {
            assert!(
                (nose[i] - expected[i]).abs() < 1e-12,
                "{nose:?} vs {expected:?}"
            );
        }
        let n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
        assert!((n - 1.0).abs() < 1e-12);
    }

    #[test]
    fn imu_converts_feet_to_metres_and_keeps_rates_and_stamp() {
        let frame = SensorFrame {
            stamp: Time::from_secs_f64(12.5),
            gyro_rate_rad_s: [0.1, -0.2, 0.3],
            accel_specific_force_ft_s2: [32.174, 0.0, -10.0],
            ..SensorFrame::default()
        };
        let imu = imu_from_sensor_frame(&frame);
        assert_eq!(imu.header.stamp, frame.stamp);
        assert_eq!(imu.header.frame_id, BODY_FRAME);
        assert_eq!(
            imu.angular_velocity,
            Vector3 {
                x: 0.1,
                y: -0.2,
                z: 0.3
            }
        );
        assert!((imu.linear_acceleration.x - 9.80665).abs() < 1e-4);
        assert!((imu.linear_acceleration.z + 3.048).abs() < 1e-12);
        assert_eq!(imu.orientation, Quaternion::default());
    }

    #[test]
    fn velocity_is_metres_per_second_in_ned() {
        let frame = SensorFrame {
            nav_vel_ned_ft_s: [1000.0, -10.0, 0.0],
            ..SensorFrame::default()
        };
        let v = velocity_ned_from_sensor_frame(&frame);
        assert_eq!(v.header.frame_id, NED_FRAME);
        assert!((v.vector.x - 304.8).abs() < 1e-12 && (v.vector.y + 3.048).abs() < 1e-12);
    }

    #[test]
    fn health_maps_to_one_diagnostic_status() {
        let health = Health {
            node: NodeId::Fsw as u8,
            state: NodeState::PeerLost as u8,
            frames_rejected: 4,
            ..Health::default()
        };
        let d = diagnostics_from_health(&health);
        assert_eq!(d.status.len(), 1);
        let s = &d.status[0];
        assert_eq!(
            (s.level, s.name.as_str(), s.message.as_str()),
            (2, "zulu/fsw", "peer lost")
        );
        assert!(s
            .values
            .iter()
            .any(|kv| kv.key == "frames_rejected" && kv.value == "4"));
        assert_eq!(
            diagnostic_level(NodeState::Nominal as u8),
            DiagnosticStatus::LEVEL_OK
        );
        assert_eq!(
            diagnostic_level(NodeState::Safe as u8),
            DiagnosticStatus::LEVEL_WARN
        );
        assert_eq!(diagnostic_level(99), DiagnosticStatus::LEVEL_ERROR);
    }
}
