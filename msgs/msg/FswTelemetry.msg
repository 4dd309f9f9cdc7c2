# FSW to ground, once per FSW frame (decimated for ROS 2): estimates, commands, demands, mode
# and the counters a flight-computer qualification asks for.
# Mirrors zulu_msgs::FswTelemetry (msgs/src/fsw_telemetry.rs) field by field; msgs/tests checks it.

# Flight phase values of `phase` (zulu_msgs::FlightPhase).
uint8 PHASE_PRE_RELEASE=0
uint8 PHASE_DRIFT=1
uint8 PHASE_STAGE1=2
uint8 PHASE_STAGE2=3
uint8 PHASE_STAGE3=4
uint8 PHASE_COAST=5
uint8 PHASE_SAFE=6

# Sequence number of the last sensor frame accepted.
uint64 seq
# Stamp of that frame (simulation time since release).
builtin_interfaces/Time stamp
# Flight phase: one of the PHASE_* values.
uint8 phase
# True while in safe mode.
bool safe_mode
# Angle-of-attack estimate (rad).
float64 alpha_est_rad
# Sideslip estimate (rad).
float64 beta_est_rad
# Guidance pitch-attitude command (rad).
float64 theta_cmd_rad
# Guidance flight-path-angle command (rad).
float64 gamma_cmd_rad
# Lateral-guidance roll-attitude command (rad).
float64 phi_cmd_rad
# Lateral-guidance yaw-attitude command (rad).
float64 psi_cmd_rad
# Commanded flight direction (rad from north).
float64 heading_cmd_rad
# Integral of the gamma error (rad s).
float64 gamma_err_int_rad_s
# Roll, pitch, yaw angular-acceleration demands of the FCS (rad/s^2).
float64[3] accel_demand_rad_s2
# Frames accepted.
uint64 frames_accepted
# Frames rejected for NaN/Inf values.
uint64 rejected_non_finite
# Frames rejected for values outside their physical range.
uint64 rejected_out_of_range
# Frames rejected because seq repeated the last accepted one.
uint64 rejected_duplicate
# Frames rejected because seq went backwards.
uint64 rejected_out_of_order
# Frames rejected because their stamp did not advance, or jumped.
uint64 rejected_stale
# Bad cycles in a row right now (safe mode after the configured number).
uint32 consecutive_bad
# Cycles that ended after their next release time (real-time mode).
uint64 overruns
# Frames skipped: a newer sensor frame replaced one the FSW never processed.
uint64 frames_skipped
# Telemetry samples the real-time loop could not queue (queue full).
uint64 telemetry_dropped
# Compute time of the last cycle (ns).
uint64 cycle_time_ns
# Largest cycle compute time so far (ns).
uint64 max_cycle_time_ns
# Commands sent after the time their frame was due back at the plant (real-time mode; the
# FSW's own view on the shared CLOCK_MONOTONIC).
uint64 deadline_misses
# Releases that got no cycle of their own (overruns, late wake-ups; real-time mode).
uint64 missed_releases
# Publishes of the FSW's own messages that the transport refused (counted, not fatal).
uint64 publish_failures
# Ground commands accepted (each applied at the frame boundary after it arrived).
uint64 ground_accepted
# seq of the last accepted ground command (0 before the first).
uint64 ground_last_seq
# Ground commands rejected for a NaN/Inf value.
uint64 ground_rejected_non_finite
# Ground commands rejected for a code that is none of the known ones.
uint64 ground_rejected_unknown_code
# Ground commands rejected for a value or stamp outside its allowed range.
uint64 ground_rejected_out_of_range
# Ground commands rejected because seq repeated the last accepted one.
uint64 ground_rejected_duplicate
# Ground commands rejected because seq was below the last accepted one.
uint64 ground_rejected_out_of_order
# Ground commands rejected because seq jumped more than the window (256) ahead of the last
# accepted one (of 0, before the first).
uint64 ground_rejected_seq_jump
# Ground commands rejected because their stamp was too far from the FSW's time.
uint64 ground_rejected_stale
# True while a ground command holds safe mode (until the ground releases it).
bool ground_safe_hold
