//! The flight software: one [`FlightSoftware::step`] per control cycle, sensor frame in,
//! actuator command out. No I/O and no allocation inside the cycle; every state it needs is
//! a fixed-size field of the struct.

use zulu_msgs::{ActuatorCommand, FlightPhase, FswTelemetry, GroundCommand, SensorFrame, Time};

use crate::angle_estimator::{AngleEstimate, AngleEstimator, AngleEstimatorInputs};
use crate::frame_validation::{check_frame, Anchor, Rejection, TimingRules};
use crate::ground_command::{check_ground_command, GroundAction, GroundContext, GroundRejection};
use crate::guidance_profile::THRUST3_COL;
use crate::kinematics::{alpha_beta_of, ned_to_body, wrap_pi};
use crate::lateral_fcs::{
    heading_command, lateral_demands, lateral_errors, lateral_guidance, LateralGuidanceGains,
    LateralTrim,
};
use crate::mixing::{
    mix_stage1, mix_upper_stage, rcs_pitch_hold, rcs_roll_throttles, thrust_through_cg_pitch_rad,
    Demands, GimbalCommands, GimbalLimits, PitchHoldGains, RcsRollGains,
};
use crate::pitch_fcs::{PitchFcs, PitchInputs};
use crate::sequencer::{CutoffReason, EventTimes, Sequencer};
use crate::{atmosphere, FswConfig, FswError, FswParams};

/// One phase change, as the FSW reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTransition {
    /// Stamp of the frame on which it happened (s).
    pub t_s: f64,
    /// That frame's seq.
    pub seq: u64,
    pub from: FlightPhase,
    pub to: FlightPhase,
}

/// A ground-commanded heading maneuver: from the flight-direction command at `t0_s` to the
/// reference direction plus `change_rad`, at the configured rate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeadingRetarget {
    t0_s: f64,
    from_rad: f64,
    change_rad: f64,
}

/// Fixed quantities derived once from the parameters and the configuration.
#[derive(Debug, Clone)]
struct Derived {
    period_s: f64,
    gimbal: GimbalLimits,
    hold: PitchHoldGains,
    rcs_roll: [RcsRollGains; 2],
    lateral: LateralGuidanceGains,
    heading_change_rad: f64,
    heading_change_rate_rad_s: f64,
    /// Thrust-through-CG pitch deflection of the slot-2 engine, stages 2 and 3 (rad).
    upper_trim_pitch_rad: [f64; 2],
    drift_nose_down_rad: f64,
}

/// The Zulu flight software.
#[derive(Debug, Clone)]
pub struct FlightSoftware {
    params: FswParams,
    config: FswConfig,
    derived: Derived,
    sequencer: Sequencer,
    pitch: PitchFcs,
    lateral_trim: LateralTrim,
    last_yaw_saturated: bool,
    estimator: AngleEstimator,
    anchor: Option<Anchor>,
    safe: bool,
    good_streak: u32,
    theta_hold_rad: f64,
    heading_ref_rad: Option<f64>,
    last_cmd: ActuatorCommand,
    last_rcs: [f64; 2],
    last_pitch_saturation: f64,
    reported_phase: FlightPhase,
    last_transition: Option<PhaseTransition>,
    transition_count: u64,
    telemetry: FswTelemetry,
    estimate: AngleEstimate,
    /// `seq` of the last accepted ground command.
    ground_last_seq: Option<u64>,
    /// Safe mode held by a ground command: the recovery rule cannot lift it.
    ground_safe_hold: bool,
    /// The ground's heading maneuver, replacing the planned one once commanded.
    heading_retarget: Option<HeadingRetarget>,
}

impl FlightSoftware {
    /// A flight computer ready for its first frame. Checks the configuration and derives the
    /// event times from the parameters: stage-2 ignition at the believed thrust3 onset (the
    /// seed's overlap, l.1335) or at separation, stage-3 ignition at the first believed thrust3
    /// at or after the second separation, the believed stage-3 burnout as the latest cutoff.
    pub fn new(params: FswParams, config: FswConfig) -> Result<FlightSoftware, FswError> {
        config.validate()?;
        params.constants.check()?;
        let c = &params.constants;
        let tl = &c.timeline;
        let thr = tl.thrust_on_threshold_lbf;
        let profile = params.guidance.table();
        // Onset of thrust3 in the window before the first separation (an overlap), else at it.
        let ignite2 = match profile.first_rise_above(THRUST3_COL, thr, 0.0) {
            Some(t) if t < tl.stage2_separation_s => t,
            _ => tl.stage1_separation_s,
        };
        let ignite3 = profile
            .first_rise_above(THRUST3_COL, thr, tl.stage2_separation_s)
            .unwrap_or(tl.stage2_separation_s);
        let burnout3 = profile
            .last_fall_below(THRUST3_COL, thr, ignite3)
            .unwrap_or(f64::INFINITY);
        let events = EventTimes {
            ignite_stage1_s: tl.ignition_s,
            ignite_stage2_s: ignite2,
            separate_stage1_s: tl.stage1_separation_s,
            separate_stage2_s: tl.stage2_separation_s,
            ignite_stage3_s: ignite3,
            burnout_stage3_s: burnout3,
        };
        let f = c.rcs.max_thrust_lbf;
        let derived = Derived {
            period_s: config.period_s(),
            gimbal: GimbalLimits {
                mount_pitch_rad: c.tvc.mount_pitch_deg.to_radians(),
                mount_yaw_rad: c.tvc.mount_yaw_deg.to_radians(),
                max_deflection_rad: c.tvc.max_deflection_deg.to_radians(),
            },
            hold: PitchHoldGains {
                wn_rad_s: c.drift_hold.natural_frequency_rad_s,
                zeta: c.drift_hold.damping_ratio,
                iyy_over_2f: c.drift_hold.iyy_slug_ft2 / (2.0 * f),
            },
            rcs_roll: [
                RcsRollGains::new(
                    c.rcs.roll_ixx_slug_ft2[0],
                    f,
                    c.geometry.rcs_y_ft,
                    c.geometry.slot2_gimbal_z_ft[0] - c.cg.z_ft,
                ),
                RcsRollGains::new(
                    c.rcs.roll_ixx_slug_ft2[1],
                    f,
                    c.geometry.rcs_y_ft,
                    c.geometry.slot2_gimbal_z_ft[1] - c.cg.z_ft,
                ),
            ],
            lateral: LateralGuidanceGains {
                psi_per_heading_error: c.lateral_guidance.psi_per_heading_error,
                phi_per_heading_error: c.lateral_guidance.phi_per_heading_error,
                psi_lead_limit_rad: c.lateral_guidance.psi_lead_limit_deg.to_radians(),
                phi_limit_rad: c.lateral_guidance.phi_limit_deg.to_radians(),
            },
            upper_trim_pitch_rad: [
                thrust_through_cg_pitch_rad(
                    c.geometry.slot2_gimbal_x_ft[0],
                    c.geometry.slot2_gimbal_z_ft[0],
                    c.cg.stage2_x_ft,
                    c.cg.z_ft,
                ),
                thrust_through_cg_pitch_rad(
                    c.geometry.slot2_gimbal_x_ft[1],
                    c.geometry.slot2_gimbal_z_ft[1],
                    c.cg.stage3_x_ft,
                    c.cg.z_ft,
                ),
            ],
            heading_change_rad: config.heading_change_deg.to_radians(),
            heading_change_rate_rad_s: config.heading_change_rate_deg_s.to_radians(),
            drift_nose_down_rad: config.drift_nose_down_deg.to_radians(),
        };
        let estimator = AngleEstimator::new(
            c.estimator.washout_rad_s,
            derived.period_s,
            c.estimator.qbar_blend_low_psf,
            c.estimator.qbar_blend_high_psf,
            c.estimator.angle_limit_deg.to_radians(),
        );
        let mut fsw = FlightSoftware {
            pitch: PitchFcs::new(config.gamma_integral_limit_deg_s.to_radians()),
            lateral_trim: LateralTrim::new(
                config.lateral_trim_rate_per_s,
                config.lateral_trim_limit_rad_s2,
            ),
            last_yaw_saturated: false,
            heading_ref_rad: config.heading_ref_deg.map(f64::to_radians),
            sequencer: Sequencer::new(events),
            estimator,
            anchor: None,
            safe: false,
            good_streak: 0,
            theta_hold_rad: 0.0,
            last_cmd: ActuatorCommand::default(),
            last_rcs: [0.0; 2],
            last_pitch_saturation: 0.0,
            reported_phase: FlightPhase::PreRelease,
            last_transition: None,
            transition_count: 0,
            telemetry: FswTelemetry::default(),
            estimate: AngleEstimate::default(),
            ground_last_seq: None,
            ground_safe_hold: false,
            heading_retarget: None,
            derived,
            params,
            config,
        };
        fsw.last_cmd = fsw.passive_command();
        Ok(fsw)
    }

    /// One control cycle. Never panics, never allocates, no I/O.
    ///
    /// A rejected frame is counted, the last good estimates are held and the last command is
    /// repeated (answering this frame's seq) until `max_bad_cycles` consecutive rejections put
    /// the FSW in safe mode: gimbals to the mount, RCS off, `safe_mode` and phase `Safe`
    /// reported. Recovery: after `recovery_good_cycles` consecutive accepted frames (timing
    /// checked only for monotonic seq and stamp while safe, so a genuine time discontinuity can
    /// re-anchor) the FSW resumes the mission phase its sequencer has kept, unless
    /// `safe_mode_latching`. Latched discrete commands stay latched through safe mode.
    pub fn step(&mut self, frame: &SensorFrame) -> ActuatorCommand {
        let timing = TimingRules {
            period_s: self.derived.period_s,
            tolerance_s: self.config.stamp_tolerance_s,
            max_gap_s: self.config.max_frame_gap_s,
            relaxed: self.safe,
        };
        let verdict = check_frame(frame, self.anchor, &self.config.limits, &timing);
        let cmd = match verdict {
            Ok(dt) => {
                self.telemetry.frames_accepted += 1;
                self.telemetry.consecutive_bad = 0;
                self.good_streak = self.good_streak.saturating_add(1);
                let dt = if self.anchor.is_none() {
                    self.derived.period_s
                } else {
                    dt.min(self.config.max_frame_gap_s)
                };
                self.anchor = Some(Anchor {
                    seq: frame.seq,
                    stamp_ns: frame.stamp.as_nanos(),
                });
                self.telemetry.seq = frame.seq;
                self.telemetry.stamp = frame.stamp;
                if self.safe
                    && !self.config.safe_mode_latching
                    && !self.ground_safe_hold
                    && self.good_streak >= self.config.recovery_good_cycles
                {
                    self.safe = false;
                }
                let c = self.control(frame, dt);
                self.last_cmd = c;
                c
            }
            Err(why) => self.reject(why),
        };
        self.finish(cmd, frame.seq, frame.stamp)
    }

    /// One ground command, at a frame boundary (before the next [`Self::step`]): checked
    /// against the last accepted ground `seq` and the FSW's time (the last accepted frame's
    /// stamp), counted in the telemetry as accepted or by its rejection, and applied if
    /// accepted. Its effect shows in the command of the next step:
    /// * `EnterSafeMode`: safe mode now (gimbals to the mount, RCS off, phase `Safe`), held
    ///   until the ground releases it;
    /// * `ReleaseSafeMode`: the hold is lifted; control resumes when the recovery rule allows
    ///   (at once after `recovery_good_cycles` good frames, never if `safe_mode_latching`);
    /// * `HeadingChange`: the flight-direction command moves from its present value to the
    ///   reference direction plus the change, at `heading_change_rate_deg_s`, from now on; the
    ///   planned maneuver no longer applies.
    ///
    /// Never panics, never allocates, no I/O.
    pub fn apply_ground_command(
        &mut self,
        cmd: &GroundCommand,
    ) -> Result<GroundAction, GroundRejection> {
        let ctx = GroundContext {
            last_seq: self.ground_last_seq,
            now: self.anchor.map(|_| self.telemetry.stamp),
            max_age_s: self.config.ground_command_max_age_s,
        };
        let t = &mut self.telemetry;
        let action = match check_ground_command(cmd, &ctx) {
            Ok(a) => a,
            Err(why) => {
                match why {
                    GroundRejection::NonFinite => t.ground_rejected_non_finite += 1,
                    GroundRejection::UnknownCode => t.ground_rejected_unknown_code += 1,
                    GroundRejection::OutOfRange => t.ground_rejected_out_of_range += 1,
                    GroundRejection::Duplicate => t.ground_rejected_duplicate += 1,
                    GroundRejection::OutOfOrder => t.ground_rejected_out_of_order += 1,
                    GroundRejection::SeqJump => t.ground_rejected_seq_jump += 1,
                    GroundRejection::Stale => t.ground_rejected_stale += 1,
                }
                return Err(why);
            }
        };
        t.ground_accepted += 1;
        t.ground_last_seq = cmd.seq;
        self.ground_last_seq = Some(cmd.seq);
        match action {
            GroundAction::EnterSafeMode => {
                self.safe = true;
                self.ground_safe_hold = true;
            }
            GroundAction::ReleaseSafeMode => self.ground_safe_hold = false,
            GroundAction::HeadingChange { change_rad } => {
                self.heading_retarget = Some(HeadingRetarget {
                    t0_s: t.stamp.as_secs_f64(),
                    from_rad: t.heading_cmd_rad,
                    change_rad,
                });
            }
        }
        self.telemetry.ground_safe_hold = self.ground_safe_hold.into();
        Ok(action)
    }

    /// A cycle whose sensor frame did not arrive (for the real-time loop: no new frame by the
    /// release time). Counted as stale (`rejected_stale`, a bad cycle towards safe mode); the
    /// last command is held and answers the last accepted `seq` and stamp.
    pub fn step_without_frame(&mut self) -> ActuatorCommand {
        let cmd = self.reject(Rejection::Stale);
        let (seq, stamp) = (self.telemetry.seq, self.telemetry.stamp);
        self.finish(cmd, seq, stamp)
    }

    /// Counts a rejection and gives the command of a bad cycle: the last one, or the safe one.
    fn reject(&mut self, why: Rejection) -> ActuatorCommand {
        let t = &mut self.telemetry;
        match why {
            Rejection::NonFinite => t.rejected_non_finite += 1,
            Rejection::OutOfRange => t.rejected_out_of_range += 1,
            Rejection::Duplicate => t.rejected_duplicate += 1,
            Rejection::OutOfOrder => t.rejected_out_of_order += 1,
            Rejection::Stale => t.rejected_stale += 1,
        }
        t.consecutive_bad = t.consecutive_bad.saturating_add(1);
        self.good_streak = 0;
        if t.consecutive_bad >= self.config.max_bad_cycles {
            self.safe = true;
        }
        if self.safe {
            self.safe_command()
        } else {
            self.last_cmd
        }
    }

    /// Stamps the command with the answered frame, the phase (recording a transition) and the
    /// latched discretes.
    fn finish(&mut self, mut cmd: ActuatorCommand, seq: u64, stamp: Time) -> ActuatorCommand {
        let phase = if self.safe {
            FlightPhase::Safe
        } else {
            self.sequencer.phase()
        };
        if phase != self.reported_phase {
            self.last_transition = Some(PhaseTransition {
                t_s: stamp.as_secs_f64(),
                seq,
                from: self.reported_phase,
                to: phase,
            });
            self.transition_count += 1;
            self.reported_phase = phase;
        }
        let d = self.sequencer.discretes();
        cmd.seq = seq;
        cmd.stamp = stamp;
        cmd.phase = phase as u8;
        cmd.safe_mode = self.safe.into();
        cmd.ignite_stage1 = d.ignite_stage1.into();
        cmd.separate_stage1 = d.separate_stage1.into();
        cmd.ignite_stage2 = d.ignite_stage2.into();
        cmd.separate_stage2 = d.separate_stage2.into();
        cmd.ignite_stage3 = d.ignite_stage3.into();
        cmd.cutoff = d.cutoff.into();
        self.telemetry.phase = phase as u8;
        self.telemetry.safe_mode = self.safe.into();
        cmd
    }

    /// Telemetry of the last cycle. The real-time counters (`overruns`, `frames_skipped`,
    /// `telemetry_dropped`, `cycle_time_ns`, `max_cycle_time_ns`, `deadline_misses`,
    /// `missed_releases`, `publish_failures`) belong to the process that runs the loop and
    /// are left at zero here.
    pub fn telemetry(&self) -> FswTelemetry {
        self.telemetry
    }

    /// The last phase change and how many there have been (the process logs each).
    pub fn last_transition(&self) -> Option<PhaseTransition> {
        self.last_transition
    }

    pub fn transition_count(&self) -> u64 {
        self.transition_count
    }

    /// The mission phase the sequencer holds (under safe mode too).
    pub fn mission_phase(&self) -> FlightPhase {
        self.sequencer.phase()
    }

    pub fn events(&self) -> &EventTimes {
        self.sequencer.events()
    }

    pub fn cutoff_reason(&self) -> Option<CutoffReason> {
        self.sequencer.cutoff_reason()
    }

    pub fn is_safe(&self) -> bool {
        self.safe
    }

    pub fn params(&self) -> &FswParams {
        &self.params
    }

    pub fn config(&self) -> &FswConfig {
        &self.config
    }

    /// The last alpha/beta estimate.
    pub fn angle_estimate(&self) -> AngleEstimate {
        self.estimate
    }

    /// Gimbals at the mount, RCS off: the command before release and after cutoff.
    fn passive_command(&self) -> ActuatorCommand {
        let g = self.derived.gimbal.at_mount();
        ActuatorCommand {
            gimbal_pitch_cmd_rad: g.pitch_rad,
            gimbal_yaw_cmd_rad: g.yaw_rad,
            rcs_throttle: [0.0; 2],
            ..Default::default()
        }
    }

    fn safe_command(&mut self) -> ActuatorCommand {
        self.last_rcs = [0.0; 2];
        self.last_pitch_saturation = 0.0;
        self.telemetry.accel_demand_rad_s2 = [0.0; 3];
        self.passive_command()
    }

    /// The FSW's believed CG x for the stage flying (ft).
    fn cg_x_ft(&self, phase: FlightPhase, mass_slug: f64) -> f64 {
        let cg = &self.params.constants.cg;
        match phase {
            FlightPhase::Stage2 => cg.stage2_x_ft,
            FlightPhase::Stage3 | FlightPhase::Coast => cg.stage3_x_ft,
            _ => {
                cg.stage1_x_ref_ft + cg.stage1_x_per_slug_ft * (mass_slug - cg.stage1_mass_ref_slug)
            }
        }
    }

    /// Inertial speed >= ratio * circular speed at the current geocentric radius.
    fn insertion_reached(&self, f: &SensorFrame) -> bool {
        let ins = &self.params.constants.insertion;
        let (r_ft, axis_dist_ft) = crate::kinematics::geocentric_radius_ft(
            ins.earth_equatorial_radius_ft,
            ins.earth_flattening,
            f.nav_lat_rad,
            f.nav_alt_ft,
        );
        // The Earth's rotation adds omega x r: east, the distance from the spin axis times
        // the rate.
        let east = f.nav_vel_ned_ft_s[1] + ins.earth_rate_rad_s * axis_dist_ft;
        let v2 = f.nav_vel_ned_ft_s[0].powi(2) + east * east + f.nav_vel_ned_ft_s[2].powi(2);
        let vc = (ins.earth_mu_ft3_s2 / r_ft).sqrt();
        v2.sqrt() >= ins.circular_speed_ratio * vc
    }

    /// The control cycle on an accepted frame.
    fn control(&mut self, f: &SensorFrame, dt: f64) -> ActuatorCommand {
        let t = f.stamp.as_secs_f64();
        let first = self.sequencer.phase() == FlightPhase::PreRelease;
        if first {
            // Release: capture the attitude to hold in the drift and the flight direction.
            self.theta_hold_rad = f.nav_euler_rad[1] - self.derived.drift_nose_down_rad;
            if self.heading_ref_rad.is_none() {
                self.heading_ref_rad = Some(f.nav_heading_rad);
            }
        }
        let prev_phase = self.sequencer.phase();
        let insertion = self.insertion_reached(f);
        let phase = self.sequencer.update(t, insertion);
        if phase != prev_phase && matches!(phase, FlightPhase::Stage1) {
            self.pitch.reset();
            self.lateral_trim.reset();
        }

        let c = &self.params.constants;
        let gains = self.params.gains.at(t);
        let guid = self.params.guidance.at(t);
        let coeffs = self.params.estimator.at(t);

        // Believed thrust: the profile's, for engines the plant reports burning.
        let mut thrust = guid.thrust_lbf;
        for (t_lbf, on) in thrust.iter_mut().zip(f.engine_on) {
            if !on.is_set() {
                *t_lbf = 0.0;
            }
        }
        if self.sequencer.discretes().separate_stage1 {
            thrust[0] = 0.0;
            thrust[1] = 0.0;
        }
        let speed = (f.nav_vel_ned_ft_s[0].powi(2)
            + f.nav_vel_ned_ft_s[1].powi(2)
            + f.nav_vel_ned_ft_s[2].powi(2))
        .sqrt();
        let qbar = atmosphere::qbar_psf(f.nav_alt_ft, speed);
        let (nav_alpha, nav_beta) =
            alpha_beta_of(&ned_to_body(&f.nav_euler_rad, &f.nav_vel_ned_ft_s));
        let cg_x = self.cg_x_ft(phase, guid.mass_slug);
        let est = self.estimator.update(&AngleEstimatorInputs {
            accel_ft_s2: f.accel_specific_force_ft_s2,
            gyro_rad_s: f.gyro_rate_rad_s,
            qbar_psf: qbar,
            sref_ft2: c.geometry.sref_ft2,
            mass_slug: guid.mass_slug,
            coeffs,
            thrust_lbf: thrust,
            gimbal_pitch_rad: f.gimbal_pitch_rad,
            gimbal_yaw_rad: f.gimbal_yaw_rad,
            rcs_force_z_lbf: (self.last_rcs[0] + self.last_rcs[1]) * c.rcs.max_thrust_lbf,
            lever_arm_x_ft: c.geometry.accelerometer_x_ft - cg_x,
            nav_alpha_rad: nav_alpha,
            nav_beta_rad: nav_beta,
        });
        self.estimate = est;

        // Lateral guidance: flight-direction command and the roll/yaw attitude commands.
        let heading_ref = self.heading_ref_rad.unwrap_or(0.0);
        let heading_cmd = match self.heading_retarget {
            // The ground's maneuver: a ramp from where the command was to the new direction.
            Some(r) => heading_command(
                r.from_rad,
                wrap_pi(heading_ref + r.change_rad - r.from_rad),
                r.t0_s,
                self.derived.heading_change_rate_rad_s,
                t,
            ),
            None => heading_command(
                heading_ref,
                self.derived.heading_change_rad,
                self.config.heading_change_time_s,
                self.derived.heading_change_rate_rad_s,
                t,
            ),
        };
        let (phi_cmd, psi_cmd) =
            lateral_guidance(&self.derived.lateral, heading_cmd, f.nav_heading_rad);

        let tm = &mut self.telemetry;
        tm.alpha_est_rad = est.alpha_rad;
        tm.beta_est_rad = est.beta_rad;
        tm.theta_cmd_rad = guid.theta_cmd_rad;
        tm.gamma_cmd_rad = guid.gamma_cmd_rad;
        tm.phi_cmd_rad = phi_cmd;
        tm.psi_cmd_rad = psi_cmd;
        tm.heading_cmd_rad = heading_cmd;

        let mount = self.derived.gimbal.at_mount();
        let powered = matches!(
            phase,
            FlightPhase::Stage1 | FlightPhase::Stage2 | FlightPhase::Stage3
        );
        let (gimbals, rcs, demands) = if self.safe {
            (mount, [0.0; 2], Demands::default())
        } else if powered {
            let (pitch_demand, _) = self.pitch.update(
                &gains.kq,
                &PitchInputs {
                    theta_rad: f.nav_euler_rad[1],
                    q_rad_s: f.gyro_rate_rad_s[1],
                    alpha_est_rad: est.alpha_rad,
                    gamma_rad: f.nav_gamma_rad,
                    theta_cmd_rad: guid.theta_cmd_rad,
                    gamma_cmd_rad: guid.gamma_cmd_rad,
                },
                dt,
                self.last_pitch_saturation,
            );
            let x = lateral_errors(
                &f.nav_euler_rad,
                &f.gyro_rate_rad_s,
                phi_cmd,
                psi_cmd,
                est.beta_rad,
            );
            let (roll, yaw) = lateral_demands(&gains.kp, &gains.kr, &x);
            let (roll_trim, yaw_trim) =
                self.lateral_trim
                    .update(&gains.kp, &gains.kr, &x, dt, self.last_yaw_saturated);
            let (roll, yaw) = (roll + roll_trim, yaw + yaw_trim);
            let d = Demands {
                roll,
                pitch: pitch_demand,
                yaw,
            };
            if phase == FlightPhase::Stage1 {
                (mix_stage1(&d, &gains, &self.derived.gimbal), [0.0; 2], d)
            } else {
                let upper = if phase == FlightPhase::Stage2 { 0 } else { 1 };
                let g: GimbalCommands = mix_upper_stage(
                    &d,
                    &gains,
                    &self.derived.gimbal,
                    self.derived.upper_trim_pitch_rad[upper],
                );
                let k = if phase == FlightPhase::Stage2 {
                    &self.derived.rcs_roll[0]
                } else {
                    &self.derived.rcs_roll[1]
                };
                let u = rcs_roll_throttles(
                    d.roll,
                    g.yaw_rad[2],
                    self.derived.gimbal.mount_yaw_rad,
                    thrust[2],
                    k,
                );
                (g, u, d)
            }
        } else if phase == FlightPhase::Drift {
            let arm = c.geometry.rcs_x_ft - cg_x;
            let u = rcs_pitch_hold(
                f.nav_euler_rad[1],
                f.gyro_rate_rad_s[1],
                self.theta_hold_rad,
                arm,
                &self.derived.hold,
            );
            (mount, u, Demands::default())
        } else {
            (mount, [0.0; 2], Demands::default())
        };
        self.last_rcs = rcs;
        self.last_pitch_saturation = gimbals.pitch_saturation;
        let yaw_limit = self.derived.gimbal.max_deflection_rad - 1e-9;
        self.last_yaw_saturated = gimbals
            .yaw_rad
            .iter()
            .any(|d| (d - self.derived.gimbal.mount_yaw_rad).abs() >= yaw_limit);
        let tm = &mut self.telemetry;
        tm.gamma_err_int_rad_s = self.pitch.integral_rad_s();
        tm.accel_demand_rad_s2 = [demands.roll, demands.pitch, demands.yaw];
        ActuatorCommand {
            gimbal_pitch_cmd_rad: gimbals.pitch_rad,
            gimbal_yaw_cmd_rad: gimbals.yaw_rad,
            rcs_throttle: rcs,
            stamp: Time::default(),
            ..Default::default()
        }
    }
}
