//! Scripted failures of the vehicle and its sensors (`[[plant.faults]]`, off by default;
//! `docs/faults.md`, "Injected faults"): each starts at a sim time and lasts `duration_s`
//! (0: to the end of the flight). They act inside the pure step, as functions of
//! (fault list, time, state), so a flight with faults is as deterministic as one without, and
//! a flight without any is bit for bit the flight before faults existed (no draw, no branch
//! taken).
//!
//! What each does:
//! - sensor channel (`gyro_x` .. `accel_z`): `sensor_stuck` holds the channel's value of the
//!   fault's first frame; `sensor_zero` reads 0; `sensor_bias_step` adds `bias` (rad/s or
//!   ft/s^2); `sensor_noise_burst` adds white noise of `sigma` (its own generator: the
//!   sensor noise of the flight is unchanged); `sensor_dropout` reads NaN (the IMU's data-valid
//!   flag off: the FSW's frame validation rejects such frames).
//! - `nav_dropout`: the navigation fields of the sensor frame hold their values of the
//!   fault's first frame (a navigator that stopped updating).
//! - gimbal of an engine slot, `pitch` or `yaw`: `gimbal_stuck` holds its position (rate 0);
//!   `gimbal_hard_over` drives it to its travel limit (`direction` +1 or -1 about the mount)
//!   whatever the command; `gimbal_slow` scales its rate limit by `rate_factor`.
//! - `thrust_loss` of an engine slot: its thrust (and mass flow) falls to `fraction` of nominal
//!   over `ramp_s`; `engine_out`: to 0 over `ramp_s`, for the rest of the flight.
//! - RCS jet 0 or 1: `rcs_failed_off` gives no thrust whatever the command; `rcs_failed_on`
//!   fires at `throttle` (-1 ..= 1) whatever the command.

use serde::{Deserialize, Serialize};
use zulu_msgs::{SensorFrame, ENGINE_SLOTS, RCS_JETS};

use crate::error::ConfigError;
use crate::rng::Rng;

/// Most `plant.faults` entries (each is evaluated every substep).
pub const MAX_FAULTS: usize = 16;

/// An IMU channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    GyroX,
    GyroY,
    GyroZ,
    AccelX,
    AccelY,
    AccelZ,
}

impl Channel {
    fn get(self, f: &SensorFrame) -> f64 {
        match self {
            Self::GyroX => f.gyro_rate_rad_s[0],
            Self::GyroY => f.gyro_rate_rad_s[1],
            Self::GyroZ => f.gyro_rate_rad_s[2],
            Self::AccelX => f.accel_specific_force_ft_s2[0],
            Self::AccelY => f.accel_specific_force_ft_s2[1],
            Self::AccelZ => f.accel_specific_force_ft_s2[2],
        }
    }

    fn slot(self, f: &mut SensorFrame) -> &mut f64 {
        match self {
            Self::GyroX => &mut f.gyro_rate_rad_s[0],
            Self::GyroY => &mut f.gyro_rate_rad_s[1],
            Self::GyroZ => &mut f.gyro_rate_rad_s[2],
            Self::AccelX => &mut f.accel_specific_force_ft_s2[0],
            Self::AccelY => &mut f.accel_specific_force_ft_s2[1],
            Self::AccelZ => &mut f.accel_specific_force_ft_s2[2],
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::GyroX => "gyro_x",
            Self::GyroY => "gyro_y",
            Self::GyroZ => "gyro_z",
            Self::AccelX => "accel_x",
            Self::AccelY => "accel_y",
            Self::AccelZ => "accel_z",
        }
    }
}

/// A gimbal axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    Pitch,
    Yaw,
}

/// One scripted fault.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    SensorStuck {
        channel: Channel,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    SensorZero {
        channel: Channel,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    SensorBiasStep {
        channel: Channel,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        bias: f64,
    },
    SensorNoiseBurst {
        channel: Channel,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        sigma: f64,
    },
    SensorDropout {
        channel: Channel,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    NavDropout {
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    GimbalStuck {
        slot: usize,
        axis: Axis,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    GimbalHardOver {
        slot: usize,
        axis: Axis,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        direction: f64,
    },
    GimbalSlow {
        slot: usize,
        axis: Axis,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        rate_factor: f64,
    },
    ThrustLoss {
        slot: usize,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        fraction: f64,
        #[serde(default)]
        ramp_s: f64,
    },
    EngineOut {
        slot: usize,
        start_s: f64,
        #[serde(default)]
        ramp_s: f64,
    },
    RcsFailedOff {
        jet: usize,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
    },
    RcsFailedOn {
        jet: usize,
        start_s: f64,
        #[serde(default)]
        duration_s: f64,
        throttle: f64,
    },
}

impl Fault {
    /// The kind's name as configured (`gimbal_stuck`).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::SensorStuck { .. } => "sensor_stuck",
            Self::SensorZero { .. } => "sensor_zero",
            Self::SensorBiasStep { .. } => "sensor_bias_step",
            Self::SensorNoiseBurst { .. } => "sensor_noise_burst",
            Self::SensorDropout { .. } => "sensor_dropout",
            Self::NavDropout { .. } => "nav_dropout",
            Self::GimbalStuck { .. } => "gimbal_stuck",
            Self::GimbalHardOver { .. } => "gimbal_hard_over",
            Self::GimbalSlow { .. } => "gimbal_slow",
            Self::ThrustLoss { .. } => "thrust_loss",
            Self::EngineOut { .. } => "engine_out",
            Self::RcsFailedOff { .. } => "rcs_failed_off",
            Self::RcsFailedOn { .. } => "rcs_failed_on",
        }
    }

    /// What it acts on (`slot 2 pitch`, `gyro_y`, `jet 1`, `navigation`).
    pub fn target(&self) -> String {
        let axis = |a: &Axis| match a {
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        };
        match self {
            Self::SensorStuck { channel, .. }
            | Self::SensorZero { channel, .. }
            | Self::SensorBiasStep { channel, .. }
            | Self::SensorNoiseBurst { channel, .. }
            | Self::SensorDropout { channel, .. } => channel.name().into(),
            Self::NavDropout { .. } => "navigation".into(),
            Self::GimbalStuck { slot, axis: a, .. }
            | Self::GimbalHardOver { slot, axis: a, .. }
            | Self::GimbalSlow { slot, axis: a, .. } => format!("slot {slot} {}", axis(a)),
            Self::ThrustLoss { slot, .. } | Self::EngineOut { slot, .. } => {
                format!("slot {slot}")
            }
            Self::RcsFailedOff { jet, .. } | Self::RcsFailedOn { jet, .. } => format!("jet {jet}"),
        }
    }

    /// (start, duration) in s; duration 0: to the end.
    pub fn window(&self) -> (f64, f64) {
        match *self {
            Self::SensorStuck {
                start_s,
                duration_s,
                ..
            }
            | Self::SensorZero {
                start_s,
                duration_s,
                ..
            }
            | Self::SensorBiasStep {
                start_s,
                duration_s,
                ..
            }
            | Self::SensorNoiseBurst {
                start_s,
                duration_s,
                ..
            }
            | Self::SensorDropout {
                start_s,
                duration_s,
                ..
            }
            | Self::NavDropout {
                start_s,
                duration_s,
            }
            | Self::GimbalStuck {
                start_s,
                duration_s,
                ..
            }
            | Self::GimbalHardOver {
                start_s,
                duration_s,
                ..
            }
            | Self::GimbalSlow {
                start_s,
                duration_s,
                ..
            }
            | Self::ThrustLoss {
                start_s,
                duration_s,
                ..
            }
            | Self::RcsFailedOff {
                start_s,
                duration_s,
                ..
            }
            | Self::RcsFailedOn {
                start_s,
                duration_s,
                ..
            } => (start_s, duration_s),
            Self::EngineOut { start_s, .. } => (start_s, 0.0),
        }
    }

    /// Whether the fault acts at `t_s`.
    pub fn active(&self, t_s: f64) -> bool {
        let (start, dur) = self.window();
        t_s >= start && (dur == 0.0 || t_s < start + dur)
    }

    /// The window's end (s), `None` when it lasts to the end of the flight.
    pub fn end_s(&self) -> Option<f64> {
        let (start, dur) = self.window();
        (dur > 0.0).then_some(start + dur)
    }

    /// Checks the fault's numbers; `at` is its key (`faults[2]`).
    pub fn check(&self, at: &str) -> Result<(), ConfigError> {
        let bad = |field: &str, value: String, allowed: &str| ConfigError {
            key: format!("{at}.{field}"),
            value,
            allowed: allowed.into(),
        };
        let range = |field: &str, v: f64, lo: f64, hi: f64| {
            if v >= lo && v <= hi {
                Ok(())
            } else {
                Err(bad(field, v.to_string(), &format!("[{lo}, {hi}]")))
            }
        };
        let (start, dur) = self.window();
        range("start_s", start, 0.0, 1.0e4)?;
        range("duration_s", dur, 0.0, 1.0e4)?;
        let slot_ok = |slot: usize| {
            if slot < ENGINE_SLOTS {
                Ok(())
            } else {
                Err(bad("slot", slot.to_string(), "0, 1 or 2 (engine slot)"))
            }
        };
        match self {
            Self::SensorBiasStep { bias, .. } => range("bias", *bias, -1.0e3, 1.0e3),
            Self::SensorNoiseBurst { sigma, .. } => range("sigma", *sigma, 0.0, 1.0e3),
            Self::GimbalStuck { slot, .. } => slot_ok(*slot),
            Self::GimbalHardOver {
                slot, direction, ..
            } => {
                slot_ok(*slot)?;
                if *direction == 1.0 || *direction == -1.0 {
                    Ok(())
                } else {
                    Err(bad("direction", direction.to_string(), "1 or -1"))
                }
            }
            Self::GimbalSlow {
                slot, rate_factor, ..
            } => {
                slot_ok(*slot)?;
                if *rate_factor > 0.0 && *rate_factor <= 1.0 {
                    Ok(())
                } else {
                    Err(bad("rate_factor", rate_factor.to_string(), "(0, 1]"))
                }
            }
            Self::ThrustLoss {
                slot,
                fraction,
                ramp_s,
                ..
            } => {
                slot_ok(*slot)?;
                range("fraction", *fraction, 0.0, 1.0)?;
                range("ramp_s", *ramp_s, 0.0, 100.0)
            }
            Self::EngineOut { slot, ramp_s, .. } => {
                slot_ok(*slot)?;
                range("ramp_s", *ramp_s, 0.0, 100.0)
            }
            Self::RcsFailedOff { jet, .. } | Self::RcsFailedOn { jet, .. } if *jet >= RCS_JETS => {
                Err(bad("jet", jet.to_string(), "0 or 1 (RCS jet)"))
            }
            Self::RcsFailedOn { throttle, .. } => range("throttle", *throttle, -1.0, 1.0),
            _ => Ok(()),
        }
    }
}

/// What the faults keep between frames (in the `Copy` plant state): the values a stuck
/// channel or a navigation dropout hold (NaN: not yet captured), the noise bursts' current
/// samples and their generator.
#[derive(Debug, Clone, Copy)]
pub struct FaultState {
    pub hold: [f64; MAX_FAULTS],
    pub burst: [f64; MAX_FAULTS],
    /// Navigation fields held: euler (3), velocity (3), lat, lon, alt, gamma, heading.
    pub nav_hold: [f64; 11],
    pub rng: Rng,
}

/// Equal bit for bit: "nothing held" (NaN) equals itself, as a state compared for
/// determinism must.
impl PartialEq for FaultState {
    fn eq(&self, other: &Self) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        bits(&self.hold) == bits(&other.hold)
            && bits(&self.burst) == bits(&other.burst)
            && bits(&self.nav_hold) == bits(&other.nav_hold)
            && self.rng == other.rng
    }
}

impl FaultState {
    /// Nothing held; the burst generator seeded from the sensor seed (its own stream).
    pub fn new(sensor_seed: u64) -> Self {
        Self {
            hold: [f64::NAN; MAX_FAULTS],
            burst: [0.0; MAX_FAULTS],
            nav_hold: [f64::NAN; 11],
            rng: Rng::new(sensor_seed ^ 0x6661_756c_7473_2121),
        }
    }
}

fn nav_fields(f: &SensorFrame) -> [f64; 11] {
    let (e, v) = (f.nav_euler_rad, f.nav_vel_ned_ft_s);
    [
        e[0],
        e[1],
        e[2],
        v[0],
        v[1],
        v[2],
        f.nav_lat_rad,
        f.nav_lon_rad,
        f.nav_alt_ft,
        f.nav_gamma_rad,
        f.nav_heading_rad,
    ]
}

/// After a frame is stepped to time `t_s`: captures what the faults starting now hold (from
/// `clean`, the frame as the sensors would give it without faults, computed by the caller
/// only when [`needs_capture`] says so) and draws the bursts' noise.
pub fn advance(faults: &[Fault], fs: &mut FaultState, t_s: f64, clean: Option<&SensorFrame>) {
    // The navigation dropouts share one hold: captured when the first of them starts, kept
    // while any is active, released when none is (one dropout's window never cancels
    // another's).
    if nav_dropout_active(faults, t_s) {
        if let (true, Some(c)) = (fs.nav_hold[0].is_nan(), clean) {
            fs.nav_hold = nav_fields(c);
        }
    } else {
        fs.nav_hold = [f64::NAN; 11];
    }
    for (i, f) in faults.iter().enumerate().take(MAX_FAULTS) {
        let on = f.active(t_s);
        match f {
            Fault::SensorStuck { channel, .. } => {
                if !on {
                    fs.hold[i] = f64::NAN;
                } else if let (true, Some(c)) = (fs.hold[i].is_nan(), clean) {
                    fs.hold[i] = channel.get(c);
                }
            }
            Fault::SensorNoiseBurst { sigma, .. } => {
                fs.burst[i] = if on { sigma * fs.rng.gaussian() } else { 0.0 };
            }
            _ => {}
        }
    }
}

/// Whether a navigation dropout acts at `t_s`.
fn nav_dropout_active(faults: &[Fault], t_s: f64) -> bool {
    faults
        .iter()
        .take(MAX_FAULTS)
        .any(|f| matches!(f, Fault::NavDropout { .. }) && f.active(t_s))
}

/// Whether a fault active at `t_s` has yet to capture its held value.
pub fn needs_capture(faults: &[Fault], fs: &FaultState, t_s: f64) -> bool {
    faults.iter().enumerate().take(MAX_FAULTS).any(|(i, f)| {
        f.active(t_s)
            && match f {
                Fault::SensorStuck { .. } => fs.hold[i].is_nan(),
                Fault::NavDropout { .. } => fs.nav_hold[0].is_nan(),
                _ => false,
            }
    })
}

/// The sensor frame at `t_s` as the faulted sensors give it.
pub fn apply_to_sensors(faults: &[Fault], fs: &FaultState, t_s: f64, frame: &mut SensorFrame) {
    for (i, f) in faults.iter().enumerate().take(MAX_FAULTS) {
        if !f.active(t_s) {
            continue;
        }
        match f {
            Fault::SensorStuck { channel, .. } if !fs.hold[i].is_nan() => {
                *channel.slot(frame) = fs.hold[i];
            }
            Fault::SensorZero { channel, .. } => *channel.slot(frame) = 0.0,
            Fault::SensorBiasStep { channel, bias, .. } => *channel.slot(frame) += bias,
            Fault::SensorNoiseBurst { channel, .. } => *channel.slot(frame) += fs.burst[i],
            Fault::SensorDropout { channel, .. } => *channel.slot(frame) = f64::NAN,
            Fault::NavDropout { .. } if !fs.nav_hold[0].is_nan() => {
                let h = fs.nav_hold;
                frame.nav_euler_rad = [h[0], h[1], h[2]];
                frame.nav_vel_ned_ft_s = [h[3], h[4], h[5]];
                frame.nav_lat_rad = h[6];
                frame.nav_lon_rad = h[7];
                frame.nav_alt_ft = h[8];
                frame.nav_gamma_rad = h[9];
                frame.nav_heading_rad = h[10];
            }
            _ => {}
        }
    }
}

/// How a gimbal axis moves under the faults at `t_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GimbalFault {
    None,
    /// Does not move.
    Stuck,
    /// Commanded to its limit in this direction about the mount.
    HardOver(f64),
    /// Rate limit scaled.
    Slow(f64),
}

/// The fault acting on `slot`'s `axis` at `t_s` (the first listed, when several do).
pub fn gimbal(faults: &[Fault], slot: usize, axis: Axis, t_s: f64) -> GimbalFault {
    for f in faults.iter().take(MAX_FAULTS) {
        if !f.active(t_s) {
            continue;
        }
        match *f {
            Fault::GimbalStuck {
                slot: s, axis: a, ..
            } if s == slot && a == axis => return GimbalFault::Stuck,
            Fault::GimbalHardOver {
                slot: s,
                axis: a,
                direction,
                ..
            } if s == slot && a == axis => return GimbalFault::HardOver(direction),
            Fault::GimbalSlow {
                slot: s,
                axis: a,
                rate_factor,
                ..
            } if s == slot && a == axis => return GimbalFault::Slow(rate_factor),
            _ => {}
        }
    }
    GimbalFault::None
}

/// The factor on `slot`'s thrust at `t_s` (1: no fault). Several losses multiply.
pub fn thrust_factor(faults: &[Fault], slot: usize, t_s: f64) -> f64 {
    let mut k = 1.0;
    for f in faults.iter().take(MAX_FAULTS) {
        let (s, fraction, ramp_s) = match *f {
            Fault::ThrustLoss {
                slot,
                fraction,
                ramp_s,
                ..
            } => (slot, fraction, ramp_s),
            Fault::EngineOut { slot, ramp_s, .. } => (slot, 0.0, ramp_s),
            _ => continue,
        };
        if s != slot || !f.active(t_s) {
            continue;
        }
        let (start, _) = f.window();
        let x = if ramp_s > 0.0 {
            ((t_s - start) / ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        k *= 1.0 - (1.0 - fraction) * x;
    }
    k
}

/// The throttle of RCS `jet` at `t_s` under the faults, from the commanded one.
pub fn rcs_throttle(faults: &[Fault], jet: usize, t_s: f64, commanded: f64) -> f64 {
    for f in faults.iter().take(MAX_FAULTS) {
        if !f.active(t_s) {
            continue;
        }
        match *f {
            Fault::RcsFailedOff { jet: j, .. } if j == jet => return 0.0,
            Fault::RcsFailedOn {
                jet: j, throttle, ..
            } if j == jet => return throttle,
            _ => {}
        }
    }
    commanded
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> SensorFrame {
        SensorFrame {
            gyro_rate_rad_s: [0.1, 0.2, 0.3],
            accel_specific_force_ft_s2: [30.0, 1.0, 2.0],
            nav_alt_ft: 5000.0,
            ..SensorFrame::default()
        }
    }

    #[test]
    fn windows_start_and_end_as_configured() {
        let f = Fault::SensorZero {
            channel: Channel::GyroY,
            start_s: 10.0,
            duration_s: 2.0,
        };
        assert!(!f.active(9.99) && f.active(10.0) && f.active(11.99) && !f.active(12.0));
        let forever = Fault::EngineOut {
            slot: 0,
            start_s: 5.0,
            ramp_s: 1.0,
        };
        assert!(forever.active(1e4) && forever.end_s().is_none());
    }

    #[test]
    fn sensor_faults_do_what_they_say_and_only_in_their_window() {
        let faults = vec![
            Fault::SensorStuck {
                channel: Channel::GyroX,
                start_s: 1.0,
                duration_s: 0.0,
            },
            Fault::SensorZero {
                channel: Channel::GyroY,
                start_s: 1.0,
                duration_s: 0.0,
            },
            Fault::SensorBiasStep {
                channel: Channel::AccelX,
                start_s: 1.0,
                duration_s: 0.0,
                bias: 0.5,
            },
            Fault::SensorDropout {
                channel: Channel::AccelZ,
                start_s: 1.0,
                duration_s: 0.0,
            },
            Fault::NavDropout {
                start_s: 1.0,
                duration_s: 1.0,
            },
        ];
        let mut fs = FaultState::new(2);
        let clean = frame();
        // Before the window: nothing captured, nothing changed.
        assert!(!needs_capture(&faults, &fs, 0.5));
        let mut f = clean;
        apply_to_sensors(&faults, &fs, 0.5, &mut f);
        assert_eq!(f, clean);
        assert!(needs_capture(&faults, &fs, 1.0));
        advance(&faults, &mut fs, 1.0, Some(&clean));
        assert!(!needs_capture(&faults, &fs, 1.0));
        // Later the clean values move; the faulted frame shows the faults.
        let mut later = clean;
        later.gyro_rate_rad_s[0] = 9.0;
        later.nav_alt_ft = 9000.0;
        apply_to_sensors(&faults, &fs, 1.5, &mut later);
        assert_eq!(later.gyro_rate_rad_s[0], 0.1, "stuck at its first value");
        assert_eq!(later.gyro_rate_rad_s[1], 0.0);
        assert_eq!(later.accel_specific_force_ft_s2[0], 30.5);
        assert!(later.accel_specific_force_ft_s2[2].is_nan());
        assert_eq!(later.nav_alt_ft, 5000.0, "navigation held");
        // The navigation dropout ends at 2 s.
        advance(&faults, &mut fs, 2.0, None);
        let mut after = clean;
        after.nav_alt_ft = 9000.0;
        apply_to_sensors(&faults, &fs, 2.0, &mut after);
        assert_eq!(after.nav_alt_ft, 9000.0);
    }

    #[test]
    fn a_second_navigation_dropout_does_not_cancel_the_first() {
        let faults = vec![
            Fault::NavDropout {
                start_s: 1.0,
                duration_s: 2.0,
            },
            Fault::NavDropout {
                start_s: 10.0,
                duration_s: 1.0,
            },
        ];
        let mut fs = FaultState::new(2);
        let clean = frame();
        advance(&faults, &mut fs, 1.0, Some(&clean));
        let mut moved = clean;
        moved.nav_alt_ft = 7000.0;
        // Inside the first window (the second not yet started): still the first value.
        advance(&faults, &mut fs, 2.0, Some(&moved));
        let mut f = moved;
        apply_to_sensors(&faults, &fs, 2.0, &mut f);
        assert_eq!(f.nav_alt_ft, 5000.0);
    }

    #[test]
    fn noise_bursts_draw_only_in_their_window() {
        let faults = vec![Fault::SensorNoiseBurst {
            channel: Channel::GyroZ,
            start_s: 1.0,
            duration_s: 1.0,
            sigma: 0.01,
        }];
        let mut fs = FaultState::new(2);
        let before = fs.rng;
        advance(&faults, &mut fs, 0.5, None);
        assert_eq!(fs.rng, before, "no draw outside the window");
        let x: Vec<f64> = (0..2000)
            .map(|_| {
                advance(&faults, &mut fs, 1.5, None);
                fs.burst[0]
            })
            .collect();
        let sd = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((sd - 0.01).abs() < 0.001, "{sd}");
        advance(&faults, &mut fs, 2.5, None);
        assert_eq!(fs.burst[0], 0.0);
    }

    #[test]
    fn actuator_and_engine_faults() {
        let faults = vec![
            Fault::GimbalHardOver {
                slot: 2,
                axis: Axis::Yaw,
                start_s: 1.0,
                duration_s: 0.0,
                direction: -1.0,
            },
            Fault::ThrustLoss {
                slot: 0,
                start_s: 1.0,
                duration_s: 0.0,
                fraction: 0.5,
                ramp_s: 2.0,
            },
            Fault::RcsFailedOn {
                jet: 1,
                start_s: 1.0,
                duration_s: 0.0,
                throttle: 1.0,
            },
        ];
        assert_eq!(gimbal(&faults, 2, Axis::Yaw, 0.5), GimbalFault::None);
        assert_eq!(
            gimbal(&faults, 2, Axis::Yaw, 1.5),
            GimbalFault::HardOver(-1.0)
        );
        assert_eq!(gimbal(&faults, 2, Axis::Pitch, 1.5), GimbalFault::None);
        assert_eq!(thrust_factor(&faults, 0, 0.5), 1.0);
        assert_eq!(
            thrust_factor(&faults, 0, 2.0),
            0.75,
            "half way down the ramp"
        );
        assert_eq!(thrust_factor(&faults, 0, 10.0), 0.5);
        assert_eq!(thrust_factor(&faults, 1, 10.0), 1.0);
        assert_eq!(rcs_throttle(&faults, 1, 2.0, -0.3), 1.0);
        assert_eq!(rcs_throttle(&faults, 0, 2.0, -0.3), -0.3);
    }

    #[test]
    fn bad_numbers_are_refused_naming_the_field() {
        let cases = [
            (
                Fault::GimbalSlow {
                    slot: 0,
                    axis: Axis::Pitch,
                    start_s: 1.0,
                    duration_s: 0.0,
                    rate_factor: 0.0,
                },
                "faults[0].rate_factor",
            ),
            (
                Fault::EngineOut {
                    slot: 3,
                    start_s: 1.0,
                    ramp_s: 0.0,
                },
                "faults[0].slot",
            ),
            (
                Fault::RcsFailedOff {
                    jet: 2,
                    start_s: 1.0,
                    duration_s: 0.0,
                },
                "faults[0].jet",
            ),
            (
                Fault::SensorZero {
                    channel: Channel::GyroX,
                    start_s: f64::NAN,
                    duration_s: 0.0,
                },
                "faults[0].start_s",
            ),
        ];
        for (f, key) in cases {
            assert_eq!(f.check("faults[0]").unwrap_err().key, key);
        }
    }
}
