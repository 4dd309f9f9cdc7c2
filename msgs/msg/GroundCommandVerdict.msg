# The FSW's verdict on one ground command it took from its inbox (zulu_msgs/GroundCommand):
# recorded beside the command (fsw_ground_commands.csv) and written to flight.mcap on
# /zulu/ground_command_verdict; not published on the bus.
# Mirrors zulu_msgs::GroundCommandVerdict (msgs/src/ground_command_verdict.rs) field by field;
# msgs/tests checks it.

# Verdict codes of `code` (zulu_msgs::GroundVerdictCode), in the FSW's validation order
# (SEQ_JUMP, added last, is checked with the sequence, before the age).
# Valid: applied at the frame boundary.
uint8 VERDICT_ACCEPTED=0
# heading_change_rad is NaN or infinite.
uint8 VERDICT_NON_FINITE=1
# code is none of GroundCommand's CODE_* values.
uint8 VERDICT_UNKNOWN_CODE=2
# A heading change beyond the maneuver limit (10 deg), or a malformed stamp.
uint8 VERDICT_OUT_OF_RANGE=3
# seq equal to the last accepted one (a retransmission).
uint8 VERDICT_DUPLICATE=4
# seq below the last accepted one.
uint8 VERDICT_OUT_OF_ORDER=5
# The stamp is more than [fsw] ground_command_max_age_s from the FSW's time, or the FSW has no time yet.
uint8 VERDICT_STALE=6
# seq more than the window (256) ahead of the last accepted one (of 0, before the first);
# checked with the sequence, before the age.
uint8 VERDICT_SEQ_JUMP=7

# Ground commands the FSW has taken so far, this one included (1, 2, ...).
uint64 seq
# The FSW's time at the frame boundary the command was applied at (the stamp of its last
# accepted sensor frame, the time it was validated against; 0 before the first frame).
builtin_interfaces/Time stamp
# The command's seq, as received.
uint64 command_seq
# The command's code, as received.
uint8 command_code
# One of the VERDICT_* values.
uint8 code
