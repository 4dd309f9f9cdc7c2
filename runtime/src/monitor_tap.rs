//! The loop's side of the ROS 2 monitoring: it offers every sample it has, this decides by sim
//! time which are due at their configured rate, and queues those (lock-free, bounded, never
//! blocking) for the process's ROS 2 side thread ([`super::Ros2Side`]).

use zulu_msgs::{FswTelemetry, Health, PlantTruth, SensorFrame, Time};

use super::{Decimator, Tap};
use crate::config::Ros2Config;

/// One sample for the ROS 2 side, already decimated: what to publish, not how.
// Unboxed on purpose: boxing the large variants would allocate in the real-time loop; a
// queue slot is the size of the largest sample (~0.5 kB x 4096 slots).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
pub enum Outbound {
    /// `/zulu/imu` and `/zulu/nav/velocity_ned` of this frame.
    SensorMirrors(SensorFrame),
    /// `/clock` at this sim time.
    Clock(Time),
    /// `/zulu/fsw_telemetry`.
    Telemetry(FswTelemetry),
    /// `/zulu/plant_truth`.
    Truth(PlantTruth),
    /// `/diagnostics`, and `/zulu/<node>/health` when the bus itself is not ROS 2.
    Health(Health),
}

/// Samples queued between two drains of the side thread (it drains every millisecond; at
/// lockstep speed a frame takes ~0.1 ms, each with up to 4 samples).
pub const MONITOR_QUEUE_CAPACITY: usize = 4096;

/// The monitoring rates of one run, as decimators (sim time, deterministic).
#[derive(Debug, Clone)]
struct Rates {
    imu: Decimator,
    clock: Decimator,
    telemetry: Decimator,
    truth: Decimator,
}

/// What a loop holds to feed the ROS 2 side: one call per sample it produces, each O(1),
/// allocation-free and non-blocking; a full queue drops the sample and counts it.
pub struct MonitorTap {
    tap: Tap<Outbound>,
    rates: Rates,
}

impl MonitorTap {
    /// A tap at the rates of `ros2` for frames `frame_ns` apart, and the queue's consumer.
    pub fn new(ros2: &Ros2Config, frame_ns: u64) -> (Self, rtrb::Consumer<Outbound>) {
        let (tap, rx) = Tap::new(MONITOR_QUEUE_CAPACITY);
        let d = |hz| Decimator::new(hz, frame_ns);
        let rates = Rates {
            imu: d(ros2.imu_rate_hz),
            clock: d(ros2.clock_rate_hz),
            telemetry: d(ros2.telemetry_rate_hz),
            truth: d(ros2.truth_rate_hz),
        };
        (Self { tap, rates }, rx)
    }

    /// The plant's sensor frame: the IMU / velocity mirrors and `/clock` when due.
    pub fn sensor_frame(&mut self, frame: &SensorFrame) {
        if self.rates.imu.due(frame.stamp) {
            self.tap.push(Outbound::SensorMirrors(*frame));
        }
        if self.rates.clock.due(frame.stamp) {
            self.tap.push(Outbound::Clock(frame.stamp));
        }
    }

    /// The plant's truth, when due.
    pub fn truth(&mut self, truth: &PlantTruth) {
        if self.rates.truth.due(truth.stamp) {
            self.tap.push(Outbound::Truth(*truth));
        }
    }

    /// The FSW's telemetry, when due.
    pub fn telemetry(&mut self, telemetry: &FswTelemetry) {
        if self.rates.telemetry.due(telemetry.stamp) {
            self.tap.push(Outbound::Telemetry(*telemetry));
        }
    }

    /// A heartbeat: every one is published (they come every `[run] health_period_frames`
    /// frames and on every state change).
    pub fn health(&mut self, health: &Health) {
        self.tap.push(Outbound::Health(*health));
    }

    /// Samples dropped because the side thread fell behind.
    pub fn dropped(&self) -> u64 {
        self.tap.dropped()
    }
}
