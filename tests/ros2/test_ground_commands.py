"""Ground commands (`/zulu/ground_command`, docs/ros2.md "Ground commands") during real
lockstep flights, sent by an rclpy "ground station" node that also forges actuator commands on
`/zulu/actuator_command` throughout.

* `[ros2] ground_commands = false` (the default): the FSW does not even subscribe, and the
  flight is byte-identical (flight.csv) to the same flight over iceoryx2 with no ground station.
* `ground_commands = true`, over the ROS 2 bus and over iceoryx2 with the ROS 2 monitor on: a
  heading retarget, then safe mode, then its release, each published once the FSW telemetry the
  ground station hears passes a trigger time, take effect at the frame boundary where the FSW
  counts them accepted (and not a frame earlier: flight.csv equals the reference flight up to
  there); seven malformed commands published with the first one are each rejected and counted
  (seq 2^64-1 among them: refused as a seq jump, so the station's later 10 and 11 still pass).
  Each command is recorded as received with its verdict and the FSW time it was applied at
  (`fsw_ground_commands.csv`), and is in flight.mcap on `/zulu/ground_command` (logged at that
  time) with its verdict on `/zulu/ground_command_verdict`; with ground commands off there is
  neither the record nor the channels.

Lockstep (unpaced, with ROS 2 in the flight) flies 50-200x faster than the wall clock, so nothing here depends on when a command
lands: each assertion is keyed on the frame where the FSW's own counters say it applied it.
The ground station knows the flight's time from what it hears: the FSW telemetry on ROS 2
and the launcher's progress lines. It publishes each batch once that time passes the batch's
trigger, stamped with it; only once the FSW has said its ground-command reader matched
("fsw: 1 publisher(s) on /zulu/ground_command": a command published before is lost, volatile
QoS, and rclpy may see the match before the FSW does); and only once the FSW has said it
accepted the previous batch's command ("fsw: ground command seq 1 ...: accepted"), so each
batch lands at a frame boundary of its own. (FSW telemetry cannot be that confirmation: on an
iceoryx2 flight it may reach rclpy only after the flight, discovery being slower that way.)
"""

import csv
import json
import math
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from conftest import REPO, SHORT_FLIGHT, check_outcome, zulu_fly

sys.path.insert(0, str(REPO / "tests" / "python"))
import read_mcap  # noqa: E402  (tests/python: the third-party mcap reader's checks)
from test_ros2_flight import FLIGHT_TIMEOUT_S, MONITOR_TOPICS, domain_for
from test_rust_publisher import message_class

DURATION_S = 60.0
# The ground's stamp (the flight time it last heard) lags the FSW by 50-200x the wall
# latency; 20 s of sim time is 0.1-0.4 s of wall time, far beyond any delivery here.
MAX_AGE_S = 20.0
PROGRESS_PERIOD_S = 0.5
HEADING_CHANGE_RAD = math.radians(-3.0)
CODE = {"SAFE_MODE_ENTER": 1, "SAFE_MODE_EXIT": 2, "HEADING_CHANGE": 3}
FORGED_STAMP_S = -1000
# zulu_msgs/msg/GroundCommandVerdict VERDICT_* values.
VERDICT_CODE = {"ACCEPTED": 0, "NON_FINITE": 1, "UNKNOWN_CODE": 2, "OUT_OF_RANGE": 3,
                "DUPLICATE": 4, "OUT_OF_ORDER": 5, "STALE": 6, "SEQ_JUMP": 7}
# The verdict on each scripted command, in publishing order (script()).
VERDICTS = ["ACCEPTED", "DUPLICATE", "OUT_OF_ORDER", "UNKNOWN_CODE", "NON_FINITE",
            "OUT_OF_RANGE", "STALE", "SEQ_JUMP", "ACCEPTED", "ACCEPTED"]
# The last seq there is: accepted, it would leave the ground station no seq above it.
SEQ_MAX = 2**64 - 1
GROUND_TOPICS = ["/zulu/ground_command", "/zulu/ground_command_verdict"]


def script():
    """(trigger time s, [(seq, code, stamp offset s, heading_change_rad)]): published when the
    flight time heard passes the trigger, stamped with that time + offset."""
    return [
        (10.0, [
            (1, CODE["HEADING_CHANGE"], 0.0, HEADING_CHANGE_RAD),  # accepted
            (1, CODE["HEADING_CHANGE"], 0.0, HEADING_CHANGE_RAD),  # duplicate
            (0, CODE["SAFE_MODE_ENTER"], 0.0, 0.0),                 # out of order
            (2, 42, 0.0, 0.0),                                      # unknown code
            (3, CODE["HEADING_CHANGE"], 0.0, float("nan")),         # non-finite
            (4, CODE["HEADING_CHANGE"], 0.0, math.radians(20.0)),   # out of range
            (5, CODE["SAFE_MODE_ENTER"], 1000.0, 0.0),              # stale (far ahead)
            (SEQ_MAX, CODE["SAFE_MODE_ENTER"], 0.0, 0.0),           # seq jump (beyond 256)
        ]),
        (20.0, [(10, CODE["SAFE_MODE_ENTER"], 0.0, 0.0)]),
        (20.5, [(11, CODE["SAFE_MODE_EXIT"], 0.0, 0.0)]),
    ]


def fly(zulu, config, out, domain, sets, ground_station=True):
    """Flies config with the extra --set keys; with ground_station, an rclpy node in the
    flight's domain runs script() (see the module doc) and forges actuator commands
    throughout. Returns the flight's log and what the ground station did."""
    keys = [f"run.duration_s={DURATION_S}", f"run.progress_period_s={PROGRESS_PERIOD_S}",
            f"fsw.ground_command_max_age_s={MAX_AGE_S}", f"ros2.domain_id={domain}"]
    if ground_station:
        # Rates rclpy keeps up with at lockstep speed (telemetry confirms each batch).
        keys += ["ros2.monitor_wait_s=20", "ros2.telemetry_rate_hz=5"]
        keys += [f"ros2.{k}_rate_hz=1" for k in ("truth", "imu", "clock")]
    cmd = zulu_fly(zulu, config, out, keys + list(sets))
    if not ground_station:
        run = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, timeout=FLIGHT_TIMEOUT_S)
        check_outcome(run.returncode, out, SHORT_FLIGHT, run.stdout)
        return {"log": run.stdout}

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    GroundCommand = message_class("zulu_msgs/msg/GroundCommand")
    ActuatorCommand = message_class("zulu_msgs/msg/ActuatorCommand")
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("ground_station", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    commands = node.create_publisher(GroundCommand, "/zulu/ground_command", qos)
    forged = node.create_publisher(ActuatorCommand, "/zulu/actuator_command", 10)
    pending = list(script())
    seen = {"published": [], "sent": [], "max_subscribers": 0, "telemetry": 0, "forged": 0}
    # Set when the FSW says its ground-command reader has matched. When ground commands are
    # disabled it never does, and no command is ever accepted: then the batches go out on
    # their triggers alone, to be ignored.
    fsw_matched = threading.Event()
    enabled = "ros2.ground_commands=true" in sets
    heard = {"t": -1.0, "accepted": 0}

    def may_publish():
        if not enabled:
            return True
        batches_done = len(script()) - len(pending)
        return fsw_matched.is_set() and heard["accepted"] >= batches_done

    def publish_batch(t):
        """The next batch, stamped t + each command's offset; t is recorded as its time."""
        _, batch = pending.pop(0)
        for seq, code, offset, change in batch:
            msg = GroundCommand(seq=seq, code=code, heading_change_rad=change)
            total_ns = round((t + offset) * 1e9)
            msg.stamp.sec, msg.stamp.nanosec = divmod(total_ns, 1_000_000_000)
            commands.publish(msg)
            seen["published"].append((t, seq, code))
            seen["sent"].append({"seq": seq, "code": code, "sec": msg.stamp.sec,
                                 "nanosec": msg.stamp.nanosec, "change": change})

    lock = threading.Lock()

    def heard_time(t, accepted=0):
        """The flight is at t at least (and the FSW has accepted that many commands): publish
        the next batch if it may go."""
        with lock:
            heard["t"] = max(heard["t"], t)
            heard["accepted"] = max(heard["accepted"], accepted)
            if pending and heard["t"] >= pending[0][0] and may_publish():
                publish_batch(heard["t"])

    def on_telemetry(tm):
        seen["telemetry"] += 1
        heard_time(tm.stamp.sec + tm.stamp.nanosec * 1e-9)

    subscriptions = [
        node.create_subscription(
            message_class(ty), topic,
            on_telemetry if topic == "/zulu/fsw_telemetry" else (lambda _m: None), qos)
        for topic, ty in MONITOR_TOPICS.items()]
    stop = threading.Event()

    def spin():
        last_forge = 0.0
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.002)
            seen["max_subscribers"] = max(seen["max_subscribers"],
                                          commands.get_subscription_count())
            if time.monotonic() - last_forge > 0.02:
                last_forge = time.monotonic()
                bogus = ActuatorCommand(seq=seen["forged"], cutoff=True, phase=6, safe_mode=True,
                                        gimbal_pitch_cmd_rad=[0.5, 0.5, 0.5])
                bogus.stamp.sec = FORGED_STAMP_S
                forged.publish(bogus)
                seen["forged"] += 1

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    lines = []
    try:
        proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
        for line in proc.stdout:  # live: the FSW's match notice releases the ground station
            lines.append(line)
            if line.startswith("fsw: ") and " publisher(s) on /zulu/ground_command" in line \
                    and not line.startswith("fsw: 0 "):
                fsw_matched.set()
            if line.startswith("zulu: t = "):
                heard_time(float(line.split()[3]))
            if line.startswith("fsw: ground command seq ") and line.rstrip().endswith(
                    ": accepted"):
                heard_time(-1.0, heard["accepted"] + 1)
        returncode = proc.wait(timeout=FLIGHT_TIMEOUT_S)
    finally:
        stop.set()
        spinner.join()
        for sub in subscriptions:
            node.destroy_subscription(sub)
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    run = subprocess.CompletedProcess(cmd, returncode, "".join(lines))
    # The ground's safe mode, held and released, is an order carried out: no loss of control.
    check_outcome(run.returncode, out, SHORT_FLIGHT, run.stdout)
    assert len(seen["published"]) == sum(len(b) for _, b in script()), \
        f"not every scripted command was published: {seen['published']}; heard {heard}, " \
        f"{seen['telemetry']} telemetry samples\n{run.stdout[-2000:]}"
    assert seen["forged"] > 10, "the forger published almost nothing during the flight"
    seen["log"] = run.stdout
    return seen


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(row, key) -> float:
    return float(row[key])


def domain(offset: int) -> int:
    """A domain of its own per flight, away from test_ros2_flight's lockstep flights (offsets
    7, 9, 11, 13). Its real-time flight's 15 and 19 (a second attempt) may meet these: the two
    modules never fly at the same time."""
    return domain_for(offset)


@pytest.fixture(scope="module")
def reference(zulu_bin, tmp_path_factory):
    """The same flight over iceoryx2, no ROS 2 at all: the flight without any ground station."""
    out = tmp_path_factory.mktemp("reference")
    fly(zulu_bin, "nominal_iox2.toml", out, domain(3), [], ground_station=False)
    return out


@pytest.fixture(scope="module")
def commands_off(zulu_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("ground_off")
    seen = fly(zulu_bin, "nominal_ros2.toml", out, domain(5), ["ros2.ground_commands=false"])
    return out, seen


@pytest.fixture(scope="module", params=["ros2_bus", "iox2_with_monitor"])
def commands_on(request, zulu_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"ground_on_{request.param}")
    if request.param == "ros2_bus":
        config, sets = "nominal_ros2.toml", []
    else:
        config, sets = "nominal_iox2.toml", ["ros2.monitor=true"]
    seen = fly(zulu_bin, config, out, domain(19 + 2 * request.param_index),
               sets + ["ros2.ground_commands=true"])
    return out, seen


def test_without_ground_commands_the_flight_is_byte_identical_to_the_reference(
        commands_off, reference):
    out, seen = commands_off
    assert (out / "flight.csv").read_bytes() == (reference / "flight.csv").read_bytes(), \
        "a ground station changed a flight whose config does not enable ground commands"
    assert seen["max_subscribers"] == 0, "the FSW subscribed to ground commands while disabled"
    last = read_csv(out / "fsw_record.csv")[-1]
    ground = {k: v for k, v in last.items() if k.startswith("telemetry.ground_")}
    assert ground and all(float(v) == 0 for v in ground.values()), ground
    # No inbox, no ground-command record, no ground-command channel (and the mcap was written).
    assert not (out / "fsw_ground_commands.csv").exists()
    assert not (out / "fsw_ground_commands.rec").exists()
    topics = {t for t, _ in mcap_messages(out / "flight.mcap", decode=False)}
    assert topics and not topics & set(GROUND_TOPICS), topics


def mcap_messages(path: Path, decode=True):
    """(topic, (schema name, log time, publish time, sequence, decoded or None)) of every
    message of an mcap, read with the third-party mcap + mcap-ros2-support packages."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        if decode:
            items = reader.iter_decoded_messages(topics=GROUND_TOPICS)
        else:
            items = ((s, c, m, None) for s, c, m in reader.iter_messages())
        for schema, channel, message, decoded in items:
            yield channel.topic, (schema.name, message.log_time, message.publish_time,
                                  message.sequence, decoded)


def stamp_ns(row, prefix) -> int:
    return int(row[f"{prefix}.sec"]) * 1_000_000_000 + int(row[f"{prefix}.nanosec"])


def application_rows(fsw_rows):
    """Index of the fsw_record row where telemetry.ground_accepted first reaches n, by n."""
    rows, last = {}, 0
    for i, r in enumerate(fsw_rows):
        n = int(num(r, "telemetry.ground_accepted"))
        if n > last:
            assert n == last + 1, f"two commands accepted at one boundary (row {i})"
            rows[n], last = i, n
    return rows


def test_ground_commands_take_effect_at_the_frame_they_are_accepted(commands_on, reference):
    out, seen = commands_on
    assert seen["max_subscribers"] >= 1, "the FSW never subscribed to /zulu/ground_command"
    fsw_rows = read_csv(out / "fsw_record.csv")
    flight = read_csv(out / "flight.csv")
    ref = read_csv(reference / "flight.csv")
    assert len(fsw_rows) == len(flight), "flight.csv has one row per FSW cycle"
    applied = application_rows(fsw_rows)
    assert sorted(applied) == [1, 2, 3], (applied, seen["published"], seen["log"][-2000:])
    t = [num(r, "t_s") for r in flight]
    published = {seq: t_pub for t_pub, seq, _ in seen["published"]}
    i_heading, i_safe, i_release = applied[1], applied[2], applied[3]
    for i, seq in ((i_heading, 1), (i_safe, 10), (i_release, 11)):
        # Applied after the ground heard the trigger time and within the age limit of its stamp.
        assert published[seq] <= t[i] <= published[seq] + MAX_AGE_S, (seq, t[i], published)
        assert int(num(fsw_rows[i], "telemetry.ground_last_seq")) == seq
    # Before the first accepted command, the flight is the reference flight, row for row.
    assert flight[:i_heading] == ref[:i_heading]

    # Heading retarget: from its boundary, the command ramps from the reference direction
    # towards ref - 3 deg at the configured 0.1 deg/s; before it, it held the reference.
    heading = [num(r, "telemetry.heading_cmd_rad") for r in fsw_rows]
    ref_heading = heading[0]
    assert all(h == ref_heading for h in heading[:i_heading])
    rate = math.radians(0.1)
    t0 = num(fsw_rows[i_heading - 1], "telemetry.stamp.sec") + \
        num(fsw_rows[i_heading - 1], "telemetry.stamp.nanosec") * 1e-9
    for i in (i_heading, i_heading + 100, i_safe - 1, len(fsw_rows) - 1):
        expected = ref_heading - min(rate * (t[i] - t0), -HEADING_CHANGE_RAD)
        assert math.isclose(heading[i], expected, abs_tol=1e-9), (i, t[i], heading[i], expected)

    # Safe mode: from exactly the frame the ground's command was accepted to the frame its
    # release was (the FSW's recovery rule has had its good frames long before).
    safe = [r["safe_mode"] == "1" for r in flight]
    assert not any(safe[:i_safe]), "safe mode before the ground commanded it"
    assert all(safe[i_safe:i_release]), "safe mode not held until the ground released it"
    assert not any(safe[i_release:]), "control did not resume after the release"
    assert all(flight[i]["phase"] == "safe" for i in range(i_safe, i_release))
    assert flight[i_release]["phase"] == "stage1"
    hold = [r["telemetry.ground_safe_hold"] == "1" for r in fsw_rows]
    assert hold == safe
    # Commanded gimbals at the mount (0.7 deg pitch, 0 yaw) while safe; not before.
    pitch = [math.degrees(num(r, "command.gimbal_pitch_cmd_rad.0")) for r in fsw_rows]
    assert all(math.isclose(d, 0.7, abs_tol=1e-9) for d in pitch[i_safe:i_release])
    assert not math.isclose(pitch[i_safe - 1], 0.7, abs_tol=1e-6)


def test_every_malformed_ground_command_is_rejected_and_counted(commands_on):
    """Counted in the telemetry by kind, and each verdict said on the FSW's stderr."""
    out, seen = commands_on
    last = read_csv(out / "fsw_record.csv")[-1]
    verdicts = [line.split(" (")[0].split(" seq ")[1] + " " + line.rstrip().split(": ")[-1]
                for line in seen["log"].splitlines() if line.startswith("fsw: ground command seq")]
    assert verdicts == [
        "1 HEADING_CHANGE accepted", "1 HEADING_CHANGE rejected (Duplicate)",
        "0 SAFE_MODE_ENTER rejected (OutOfOrder)", "2 unknown code rejected (UnknownCode)",
        "3 HEADING_CHANGE rejected (NonFinite)", "4 HEADING_CHANGE rejected (OutOfRange)",
        "5 SAFE_MODE_ENTER rejected (Stale)",
        f"{SEQ_MAX} SAFE_MODE_ENTER rejected (SeqJump)", "10 SAFE_MODE_ENTER accepted",
        "11 SAFE_MODE_EXIT accepted",
    ], verdicts
    counters = {k.removeprefix("telemetry.ground_"): int(float(v)) for k, v in last.items()
                if k.startswith("telemetry.ground_") and k != "telemetry.ground_safe_hold"}
    assert counters == {
        "accepted": 3, "last_seq": 11,
        "rejected_non_finite": 1, "rejected_unknown_code": 1, "rejected_out_of_range": 1,
        "rejected_duplicate": 1, "rejected_out_of_order": 1, "rejected_stale": 1,
        "rejected_seq_jump": 1,
    }, counters
    stats = json.loads((out / "fsw_stats.json").read_text())
    assert stats["peer_timeouts"] == 0, stats


def test_each_ground_command_is_recorded_with_its_verdict_and_application_time(commands_on):
    """fsw_ground_commands.csv: one row per scripted command, in publishing order, the command
    exactly as the ground sent it, its verdict (code and name), the FSW time it was applied at:
    for an accepted one, the stamp of the FSW cycle before the one its counter first shows in
    (the frame boundary); the same time its stderr verdict line says."""
    out, seen = commands_on
    rows = read_csv(out / "fsw_ground_commands.csv")
    sent = seen["sent"]
    assert len(rows) == len(sent) == len(VERDICTS), (rows, sent)
    fsw_rows = read_csv(out / "fsw_record.csv")
    applied = application_rows(fsw_rows)
    fsw_times = {stamp_ns(r, "telemetry.stamp") for r in fsw_rows}
    said = [float(line.split(" at t = ")[1].split(" s: ")[0])
            for line in seen["log"].splitlines() if line.startswith("fsw: ground command seq")]
    accepted, last_t = 0, 0
    for i, (r, s, verdict) in enumerate(zip(rows, sent, VERDICTS)):
        assert (int(r["command.seq"]), int(r["command.code"])) == (s["seq"], s["code"]), (i, r)
        assert (int(r["command.stamp.sec"]), int(r["command.stamp.nanosec"])) == \
            (s["sec"], s["nanosec"]), (i, r, s)
        change = float(r["command.heading_change_rad"])
        assert change == s["change"] or (math.isnan(change) and math.isnan(s["change"])), (i, r)
        assert (r["verdict_name"], int(r["verdict.code"])) == (verdict, VERDICT_CODE[verdict]), \
            (i, r)
        assert int(r["verdict.seq"]) == i + 1
        assert (int(r["verdict.command_seq"]), int(r["verdict.command_code"])) == \
            (s["seq"], s["code"])
        command_names = {v: k for k, v in CODE.items()}
        assert r["command_name"] == command_names.get(s["code"], "UNKNOWN"), (i, r)
        t_ns = stamp_ns(r, "verdict.stamp")
        # zulu_msgs::Time::as_secs_f64: sec + nanosec * 1e-9.
        assert float(r["applied_t_s"]) == \
            int(r["verdict.stamp.sec"]) + int(r["verdict.stamp.nanosec"]) * 1e-9, (i, r)
        assert t_ns in fsw_times, f"row {i}: applied at {t_ns} ns, no FSW cycle has that time"
        assert t_ns >= last_t, "applied out of time order"
        assert f"{t_ns * 1e-9:.2f}" == f"{said[i]:.2f}", (i, t_ns, said[i])
        last_t = t_ns
        if verdict == "ACCEPTED":
            accepted += 1
            before = fsw_rows[applied[accepted] - 1]
            assert t_ns == stamp_ns(before, "telemetry.stamp"), (i, t_ns, before["telemetry.seq"])
    assert accepted == 3


def test_flight_mcap_has_exactly_the_recorded_ground_commands_and_verdicts(commands_on):
    """/zulu/ground_command holds each recorded command (decoded as zulu_msgs/msg/GroundCommand
    by mcap-ros2-support), logged at the FSW time it was applied at and published at its own
    stamp; /zulu/ground_command_verdict each verdict; and read_mcap.py's own check of the whole
    file against the run's records finds nothing missing."""
    out, _ = commands_on
    rows = read_csv(out / "fsw_ground_commands.csv")
    got = {t: [] for t in GROUND_TOPICS}
    for topic, m in mcap_messages(out / "flight.mcap"):
        got[topic].append(m)
    commands, verdicts = got[GROUND_TOPICS[0]], got[GROUND_TOPICS[1]]
    assert {m[0] for m in commands} == {"zulu_msgs/msg/GroundCommand"}
    assert {m[0] for m in verdicts} == {"zulu_msgs/msg/GroundCommandVerdict"}

    def key(seq, code, sec, nanosec, change, log_time, publish_time):
        return (log_time, publish_time, seq, code, sec, nanosec, repr(change))

    from_mcap = sorted(key(d.seq, d.code, d.stamp.sec, d.stamp.nanosec, d.heading_change_rad,
                           log, pub) for _, log, pub, _, d in commands)
    from_csv = sorted(key(int(r["command.seq"]), int(r["command.code"]),
                          int(r["command.stamp.sec"]), int(r["command.stamp.nanosec"]),
                          float(r["command.heading_change_rad"]), stamp_ns(r, "verdict.stamp"),
                          stamp_ns(r, "command.stamp")) for r in rows)
    assert from_mcap == from_csv
    by_seq = {int(r["verdict.seq"]): r for r in rows}
    assert sorted(m[3] for m in verdicts) == sorted(by_seq)
    for _, log, pub, seq, d in verdicts:
        r = by_seq[seq]
        assert (d.seq, d.command_seq, d.command_code, d.code) == (
            int(r["verdict.seq"]), int(r["verdict.command_seq"]),
            int(r["verdict.command_code"]), int(r["verdict.code"]))
        assert log == pub == d.stamp.sec * 1_000_000_000 + d.stamp.nanosec == \
            stamp_ns(r, "verdict.stamp")
    counts = {}
    for topic, _ in mcap_messages(out / "flight.mcap", decode=False):
        counts[topic] = counts.get(topic, 0) + 1
    assert read_mcap.mismatches(counts, str(out)) == [], counts
