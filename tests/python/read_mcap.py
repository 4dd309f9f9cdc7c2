#!/usr/bin/env python3
"""Decodes a Zulu flight.mcap with the third-party readers (mcap + mcap-ros2-support) and
prints, as JSON: message counts per channel, schema/message encodings per channel, and the
last message of each channel (greatest log time, then sequence) (its fields as the ROS 2 decoder reads them).

Usage: read_mcap.py FLIGHT_MCAP [RUN_DIR]

With RUN_DIR (the `zulu fly` output folder), also checks the file against the run's records
on its own: every bus topic has its channel, and each channel holds one message per row of
the record file the process wrote when it sent them; the ground-command channels are there
exactly when the run has fsw_ground_commands.csv (ground commands on), one message per row.
Any missing channel or count mismatch is listed under "mismatches" and the exit status is 1.

"log_time_is_stamp": every message's publish time is its stamp, and so is its log time but on
/zulu/ground_command, logged at the FSW time the command was applied at (its verdict's stamp).
"""
import json
import os
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

# Every bus topic and the record file with one row per message sent (docs/flight_records.md).
RECORDS = {
    "/zulu/sensor_frame": "plant_sensors.csv",
    "/zulu/actuator_command": "fsw_record.csv",
    "/zulu/fsw_telemetry": "fsw_record.csv",
    "/zulu/plant_truth": "plant_truth.csv",
    "/zulu/fsw/health": "fsw_health.csv",
    "/zulu/plant/health": "plant_health.csv",
}

# The FSW's ground-command record (only with [ros2] ground_commands = true): one command and
# one verdict per row; without the file, neither channel.
GROUND_RECORDS = {
    "/zulu/ground_command": "fsw_ground_commands.csv",
    "/zulu/ground_command_verdict": "fsw_ground_commands.csv",
}
# Logged at its verdict's stamp, published at its own.
APPLIED_AT_VERDICT = "/zulu/ground_command"


def plain(value):
    """A decoded ROS 2 message (or field) as JSON-able data."""
    if hasattr(value, "__slots__"):
        return {k: plain(getattr(value, k)) for k in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    return value


def record_rows(path):
    """Data rows of a record file (header excluded; a torn last line is not a row)."""
    with open(path, "rb") as f:
        return max(f.read().count(b"\n") - 1, 0)


def mismatches(counts, run_dir):
    found = []
    for topic, name in RECORDS.items():
        path = os.path.join(run_dir, name)
        if not os.path.isfile(path):
            found.append(f"{topic}: record file {name} missing")
            continue
        rows = record_rows(path)
        if topic not in counts:
            found.append(f"{topic}: no channel in the mcap ({rows} rows in {name})")
        elif counts[topic] != rows:
            found.append(f"{topic}: {counts[topic]} messages, {rows} rows in {name}")
    for topic, name in GROUND_RECORDS.items():
        path = os.path.join(run_dir, name)
        if not os.path.isfile(path):
            if topic in counts:
                found.append(f"{topic}: {counts[topic]} messages, no record file {name}")
            continue
        rows = record_rows(path)
        # A channel without messages never shows in the counts: 0 rows, 0 messages.
        if counts.get(topic, 0) != rows:
            found.append(f"{topic}: {counts.get(topic, 0)} messages, {rows} rows in {name}")
    for topic in counts:
        if topic not in RECORDS and topic not in GROUND_RECORDS:
            found.append(f"{topic}: channel of no recorded topic")
    return found


def main(path, run_dir=None):
    counts, encodings, last, last_key, stamps_ok = {}, {}, {}, {}, True
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            encodings[topic] = [schema.name, schema.encoding, channel.message_encoding]
            stamp_ns = decoded.stamp.sec * 1_000_000_000 + decoded.stamp.nanosec
            logged_at_stamp = topic == APPLIED_AT_VERDICT or message.log_time == stamp_ns
            stamps_ok = stamps_ok and stamp_ns == message.publish_time and logged_at_stamp
            # Last = greatest (log time, sequence): messages of one stamp (a heartbeat and
            # the final one) may come in either order from a log-time-ordered reader.
            key = (message.log_time, message.sequence)
            if topic not in last_key or key >= last_key[topic]:
                last_key[topic] = key
                last[topic] = plain(decoded)
    out = {"counts": counts, "encodings": encodings, "last": last, "log_time_is_stamp": stamps_ok}
    if run_dir is not None:
        out["mismatches"] = mismatches(counts, run_dir)
    json.dump(out, sys.stdout)
    return 1 if out.get("mismatches") else 0


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
