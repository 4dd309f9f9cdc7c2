# Ground station to FSW, on ROS 2 only (/zulu/ground_command), and only when the launch config
# sets [ros2] ground_commands = true (otherwise the FSW does not subscribe).
# Mirrors zulu_msgs::GroundCommand (msgs/src/ground_command.rs) field by field; msgs/tests checks it.
# The FSW applies an accepted command at its next frame boundary; it rejects and counts (in
# FswTelemetry.ground_rejected_*) a non-finite value, an unknown code, an out-of-range value or
# stamp, a seq equal to or below the last accepted one, and a stamp more than
# [fsw] ground_command_max_age_s away from the FSW's time.

# Command codes of `code` (zulu_msgs::GroundCommandCode); 0 commands nothing (rejected).
# Enter safe mode (gimbals to the mount, RCS off) and hold it until CODE_SAFE_MODE_EXIT.
uint8 CODE_SAFE_MODE_ENTER=1
# Release the ground hold: control resumes when the FSW's own recovery rule allows.
uint8 CODE_SAFE_MODE_EXIT=2
# Retarget the lateral maneuver to reference direction + heading_change_rad, at the configured rate.
uint8 CODE_HEADING_CHANGE=3

# The ground's command counter: each new command takes a higher one.
uint64 seq
# When the ground issued it: simulation time since release (the flight's /clock).
builtin_interfaces/Time stamp
# What to do: one of the CODE_* values.
uint8 code
# CODE_HEADING_CHANGE only: new heading change from the reference direction (rad, + = right),
# at most 10 deg either way; must be finite for every code.
float64 heading_change_rad
