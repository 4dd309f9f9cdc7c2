"""Real flights watched by rclpy, the way a ROS 2 user watches them (docs/ros2.md).

Three flights, each in a DDS domain of its own, each with an rclpy monitor subscribed to every
topic before it starts (`--set ros2.monitor_wait_s`: the processes wait until their monitoring
topics are matched, so frame 0 is seen):

* `ros2_bus`: lockstep over the ROS 2 bus (`launch_configs/nominal_ros2.toml`), while another
  node ("/ground") floods the bus topics with forged frames and commands;
* `iox2_monitor`: the same mission over iceoryx2 with `[ros2] monitor = true`;
* `realtime`: 10 s of `launch_configs/realtime_iox2.toml` with the monitor on (timing budgets
  loosened: this VM cannot meet them, docs/timing.md), at the default rates (the monitoring
  wait there delays frame 0, so no frame is lost to it).

The same suite runs against the two lockstep flights (the fixture is parametrized): the
nodes `/zulu/fsw` and `/zulu/plant` (each exactly once) and every topic with its type are in
the graph; the zulu_msgs and stock standard messages decode; values agree with the run's own
flight.csv at matching stamps (altitude, attitude, phase transitions); every topic comes at
its configured rate +/- 10% in sim time, from the stamps (the two lockstep flights are paced
at WATCHED_SPEEDUP times real time, `run.lockstep_speedup_max`, as a user watching a lockstep
flight live paces it). The real-time flight checks the wall-clock receive rate of every topic at the
documented default rates, +/- 10%. The intruder changes nothing: the ROS 2 flight's
flight.csv is byte-identical to the iceoryx2 one.

A lockstep flight is flown again (once, saying so) if the monitor received fewer samples of a
topic than the processes say they published (`lockstep_watched`: a descheduled Python monitor
loses samples of a stream that fast; docs/ros2.md).
"""

import csv
import json
import math
import os
import statistics
import subprocess
import threading
import time
import tomllib
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from conftest import REPO, SHORT_FLIGHT, check_outcome, own_domain_id, zulu_fly

PHASES = ["pre_release", "drift", "stage1", "stage2", "stage3", "coast", "safe"]
BUS_TOPICS = {  # control traffic: on ROS 2 only when the bus itself is ROS 2
    "/zulu/sensor_frame": "zulu_msgs/msg/SensorFrame",
    "/zulu/actuator_command": "zulu_msgs/msg/ActuatorCommand",
}
MONITOR_TOPICS = {  # on ROS 2 whenever the process has a ROS 2 side
    "/zulu/fsw_telemetry": "zulu_msgs/msg/FswTelemetry",
    "/zulu/plant_truth": "zulu_msgs/msg/PlantTruth",
    "/zulu/fsw/health": "zulu_msgs/msg/Health",
    "/zulu/plant/health": "zulu_msgs/msg/Health",
    "/zulu/imu": "sensor_msgs/msg/Imu",
    "/zulu/nav/velocity_ned": "geometry_msgs/msg/Vector3Stamped",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/clock": "rosgraph_msgs/msg/Clock",
}
# Lockstep flights fly at non-default rates (proving the keys work) that also keep the Python
# monitor's load down; the real-time flight flies the defaults (docs/ros2.md rate table).
# The watched lockstep flights run at most this many times faster than real time (16 s each).
# Unpaced, a lockstep flight published ~25,000 monitoring samples a wall second, more than
# this Python monitor takes on a shared 2-core VM: a CI run lost half of /zulu/imu in both of
# its attempts (the RustDDS writers' 8192-sample reliable window filled behind the stalled
# reader, then refused). At 20x the same flight is ~4,000-8,000 samples a second, and the
# window holds a stall of one to two seconds. The flight itself is the unpaced one, bit for
# bit (tests/tests/flights.rs).
WATCHED_SPEEDUP = 20
LOCKSTEP_RATES = [f"run.lockstep_speedup_max={WATCHED_SPEEDUP}",
                  "ros2.telemetry_rate_hz=25", "ros2.truth_rate_hz=20",
                  "ros2.imu_rate_hz=50", "ros2.clock_rate_hz=10"]
DEFAULT_RATES_HZ = {  # docs/ros2.md, launch_configs/README.md
    "/zulu/fsw_telemetry": 50.0, "/zulu/plant_truth": 50.0, "/zulu/imu": 100.0,
    "/zulu/nav/velocity_ned": 100.0, "/clock": 100.0, "/zulu/fsw/health": 10.0,
    "/zulu/plant/health": 10.0, "/diagnostics zulu/fsw": 10.0, "/diagnostics zulu/plant": 10.0,
}
LOOSE_TIMING = ["timing.compute_budget_us=1000000", "timing.jitter_budget_us=1000000",
                "timing.allowed_deadline_misses=1000000000", "timing.allowed_overruns=1000000000",
                # the peer watchdog too: this VM stalls a 100 Hz loop by tens of ms at times
                "run.peer_timeout_frames=100", "fsw.max_bad_cycles=1000"]
REALTIME_S = 10
# Real time: the launcher delays frame 0 by the whole wait (the epoch is set before the
# processes start), so keep it short; matching a new rclpy reader takes ~1 s.
REALTIME_MONITOR_WAIT_S = 3.0
FORGED_STAMP_S = -1000  # no real stamp is negative: marks the intruder's messages
FLIGHT_TIMEOUT_S = 600.0
RATE_TOLERANCE = 0.10
READER_DEPTH = 40_000


def stamp_of(msg):
    return msg.clock if hasattr(msg, "clock") else (
        msg.header.stamp if hasattr(msg, "header") else msg.stamp)


def ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Watched:
    """One flight flown while an rclpy node records every message (with its DDS receive
    time) and samples the graph; optionally with an intruder on the bus topics."""

    def __init__(self, zulu, config, sets, out: Path, domain: int, topics: dict, intruder: bool,
                 monitor_wait_s: float = 15.0, outcome: str = "orbit"):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        from test_rust_publisher import message_class

        self.out, self.topics = out, topics
        self.got = {t: [] for t in topics}  # topic -> [(msg, received_ns)]
        self.nodes_seen = []                # every sample of the node list
        self.topics_seen = {}
        self.publishers_seen = {}  # topic -> nodes seen publishing it (for failure reports)
        self.forged = 0
        context = Context()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node("zulu_flight_monitor", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        # Deep enough for a whole flight's stream of any topic (15,829 IMU samples): an unpaced
        # lockstep flight publishes ~25,000 telemetry samples a wall second (the watched ones
        # are paced: ~4,000-8,000), so a reader history of 1000 was overwritten whenever this Python was descheduled for 40 ms, and a CI run
        # lost every stage-1 telemetry sample that way (the DDS reader acknowledges what its
        # history holds; the writer never refused one).
        qos = QoSProfile(depth=READER_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)

        def record(msg, info, topic):
            if ns(stamp_of(msg)) >= 0:  # the monitor hears the intruder too
                self.got[topic].append((msg, info["received_timestamp"]))

        subs = {t: node.create_subscription(message_class(ty), t, lambda m: None, qos)
                for t, ty in topics.items()}
        forge = self._intruder(rclpy, context, executor, message_class) if intruder else None
        stop = threading.Event()

        def spin():
            # Takes every sample straight from each subscription (what the executor does per
            # sample, without its per-sample wait set and coroutine): paced lockstep flights deliver
            # thousands of samples a second and this Python shares 2 cores with them.
            last_graph = last_forge = 0.0
            while not stop.is_set():
                idle = True
                for topic, sub in subs.items():
                    with sub.handle:
                        while (taken := sub.handle.take_message(sub.msg_type, False)) is not None:
                            record(*taken, topic)
                            idle = False
                now = time.monotonic()
                if forge and now - last_forge > 0.05:
                    last_forge = now
                    forge()
                if now - last_graph > 0.2:
                    last_graph = now
                    self.nodes_seen.append(node.get_node_names_and_namespaces())
                    for name, types in node.get_topic_names_and_types():
                        self.topics_seen.setdefault(name, set()).update(types)
                    for t in topics:
                        self.publishers_seen.setdefault(t, set()).update(
                            f"{i.node_namespace}/{i.node_name}"
                            for i in node.get_publishers_info_by_topic(t))
                if idle:
                    time.sleep(0.002)

        spinner = threading.Thread(target=spin, daemon=True)
        spinner.start()
        try:
            t0 = time.monotonic()
            self.flight = subprocess.run(
                zulu_fly(zulu, config, out, [f"ros2.domain_id={domain}",
                                             f"ros2.monitor_wait_s={monitor_wait_s}", *sets]),
                cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                timeout=FLIGHT_TIMEOUT_S)
            self.wall_s = time.monotonic() - t0
            time.sleep(1.0)  # the last samples in flight
        finally:
            stop.set()
            spinner.join()
            for s in subs.values():
                node.destroy_subscription(s)
            executor.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=context)
        check_outcome(self.flight.returncode, out, outcome, f"{config}:\n{self.flight.stdout}")
        for line in self.flight.stdout.splitlines():
            if "ROS 2 side" in line or "warning" in line:
                print(line)
        print(f"{config}: flight {self.wall_s:.1f} s wall, received "
              f"{ {t: len(v) for t, v in self.got.items()} }")
        self.config = tomllib.loads((out / "config.toml").read_text())
        self.published, self.side_losses = side_published(self.flight.stdout)

    def lost(self) -> dict:
        """What did not reach this monitor: each topic of which it received fewer samples
        than the processes' ROS 2 sides say they published (topic -> (received, published)),
        and the samples the sides could not publish at all (`refused`: a full reliable
        window, a reader behind; `dropped at the tap`: the side thread behind the loop)."""
        lost = {t: (len(self.got[t]), n) for t, n in self.published.items()
                if t in self.got and len(self.got[t]) < n}
        lost.update({k: n for k, n in self.side_losses.items() if n})
        return lost

    def _intruder(self, rclpy, context, executor, message_class):
        """Plausible-looking commands (right seq range, cutoff, full gimbal) and frames that
        would poison the FSW's sequence check, on the bus topics themselves."""
        ground = rclpy.create_node("ground", context=context)
        executor.add_node(ground)
        SensorFrame = message_class(BUS_TOPICS["/zulu/sensor_frame"])
        ActuatorCommand = message_class(BUS_TOPICS["/zulu/actuator_command"])
        frames = ground.create_publisher(SensorFrame, "/zulu/sensor_frame", 10)
        commands = ground.create_publisher(ActuatorCommand, "/zulu/actuator_command", 10)

        def forge():
            self.forged += 1
            i = self.forged
            frame = SensorFrame(seq=10**9 + i, stage=1, nav_alt_ft=-1.0)
            frame.stamp.sec = FORGED_STAMP_S
            frames.publish(frame)
            for seq in range(i * 25, i * 25 + 10):
                cmd = ActuatorCommand(seq=seq, cutoff=True, phase=6, safe_mode=True,
                                      gimbal_pitch_cmd_rad=[0.5, 0.5, 0.5])
                cmd.stamp.sec = FORGED_STAMP_S
                commands.publish(cmd)
        return forge

    def messages(self, topic):
        return [m for m, _ in self.got[topic]]

    def streams(self):
        """Per rate-bearing stream (a topic, or /diagnostics per status name): the stamps (ns)
        and receive times (ns) of its samples."""
        out = {}
        for topic, samples in self.got.items():
            if topic == "/diagnostics":
                for msg, rx in samples:
                    for status in msg.status:
                        key = f"/diagnostics {status.name}"
                        out.setdefault(key, []).append((ns(msg.header.stamp), rx))
            else:
                out[topic] = [(ns(stamp_of(m)), rx) for m, rx in samples]
        return out

    def configured_rates_hz(self):
        """Each stream's rate from the run's resolved config (what docs/ros2.md documents)."""
        frame = float(self.config["fsw"]["rate_hz"])
        r = self.config["ros2"]
        health = frame / self.config["run"]["health_period_frames"]
        rates = {
            "/zulu/sensor_frame": frame, "/zulu/actuator_command": frame,
            "/zulu/fsw_telemetry": min(r["telemetry_rate_hz"], frame),
            "/zulu/plant_truth": min(r["truth_rate_hz"], frame),
            "/zulu/imu": min(r["imu_rate_hz"], frame),
            "/zulu/nav/velocity_ned": min(r["imu_rate_hz"], frame),
            "/clock": min(r["clock_rate_hz"], frame),
            "/zulu/fsw/health": health, "/zulu/plant/health": health,
            "/diagnostics zulu/fsw": health, "/diagnostics zulu/plant": health,
        }
        return {k: v for k, v in rates.items() if k.split(" ")[0] in self.topics}


def side_published(stdout: str) -> tuple[dict, dict]:
    """What the ROS 2 sides published, by topic, summed over both processes, and what they
    could not publish, by process. Each process says it on one line:
    "fsw: ROS 2 side published /zulu/fsw_telemetry 7915, /diagnostics 3167 (0 refused, 0
    dropped at the tap)". Both lines must be there."""
    published, losses = {}, {}
    for line in stdout.splitlines():
        who, found, rest = line.partition(": ROS 2 side published ")
        if not found:
            continue
        topics, _, tail = rest.partition(" (")
        for item in filter(None, topics.split(", ")):
            topic, _, n = item.rpartition(" ")
            published[topic] = published.get(topic, 0) + int(n)
        refused, _, dropped = tail.partition(" refused, ")
        losses[f"{who.strip()} refused"] = int(refused)
        losses[f"{who.strip()} dropped at the tap"] = int(dropped.split(" ")[0])
    sides = {k.split(" ")[0] for k in losses}
    assert sides == {"fsw", "plant"}, f"ROS 2 side lines of {sorted(sides)} only:\n{stdout[-2000:]}"
    return published, losses


def domain_for(offset: int) -> int:
    """A domain per flight, away from the publisher fixture's (conftest.own_domain_id)."""
    return (own_domain_id() + offset - 210) % 23 + 210


_flights = {}


def flight(kind: str, zulu, tmp_path_factory) -> Watched:
    """Each flight once per module (the tests share them)."""
    if kind not in _flights:
        if kind == "realtime":
            _flights[kind] = realtime_watched(zulu, tmp_path_factory)
        else:
            _flights[kind] = lockstep_watched(kind, zulu, tmp_path_factory)
    return _flights[kind]


def lockstep_watched(kind: str, zulu, tmp_path_factory) -> Watched:
    """A lockstep flight paced at WATCHED_SPEEDUP, flown a second time (and said so) if this
    monitor received fewer samples of a topic than the flight published, or a ROS 2 side could
    not publish some (refused by a full reliable window, dropped at the tap). An unpaced
    lockstep flight publishes ~25,000 monitoring samples a wall second; when this shared
    2-core VM deschedules the Python monitor (its DDS threads too) once the flight is under
    way, RustDDS's reliable stream to it loses samples for good: a contiguous gap at the start
    (a CI run lost the first 36 s of /zulu/imu), or the rest of the flight (measured: a 0.4 s
    SIGSTOP of the monitor ends /zulu/imu at t = 29 s, often every topic; in real time, or
    paced at 20x, a stall of that length loses nothing; docs/ros2.md). That is the monitor's
    loss, not the flight's: what the processes published is checked against what arrived. A
    flight that publishes the wrong samples publishes them both times."""
    # Second attempts in domains of their own (offsets 9, 13: unused elsewhere).
    if kind == "ros2_bus":
        config, sets, offsets = "nominal_ros2.toml", LOCKSTEP_RATES, (7, 9)
        topics, intruder = {**BUS_TOPICS, **MONITOR_TOPICS}, True
    else:
        config, sets, offsets = ("nominal_iox2.toml", ["ros2.monitor=true", *LOCKSTEP_RATES],
                                 (11, 13))
        topics, intruder = MONITOR_TOPICS, False
    lost = {}
    for attempt, offset in enumerate(offsets):
        out = tmp_path_factory.mktemp(f"{kind}{attempt}")
        w = Watched(zulu, config, sets, out, domain_for(offset), topics, intruder=intruder)
        if not w.lost():
            break
        lost[attempt] = w.lost()
    if lost:
        print(f"{config}: the monitor lost samples (received, published): {lost}; "
              f"{'flown again' if 1 not in lost else 'lost them twice'}")
    return w


def realtime_watched(zulu, tmp_path_factory) -> Watched:
    """The real-time flight, flown a second time (and said so) if this shared 2-core VM spoiled
    the first: the flight failed its loosened budgets, or rclpy never discovered one of the
    writers (seen under load: a writer announcement RustDDS -> Fast DDS not repaired within
    the flight). A real fault fails both."""
    failures = []
    for attempt in range(2):
        out = tmp_path_factory.mktemp(f"realtime{attempt}")
        try:
            w = Watched(zulu, "realtime_iox2.toml",
                        ["ros2.monitor=true", f"run.duration_s={REALTIME_S}", *LOOSE_TIMING],
                        out, domain_for(15 + 4 * attempt), MONITOR_TOPICS, intruder=False,
                        monitor_wait_s=REALTIME_MONITOR_WAIT_S, outcome=SHORT_FLIGHT)
        except AssertionError as e:
            failures.append(str(e).splitlines()[-1][:300])
            continue
        undiscovered = [t for t in MONITOR_TOPICS if not w.publishers_seen.get(t)]
        if not undiscovered:
            if failures:
                print(f"real-time flight flown again after: {failures}")
            return w
        failures.append(f"writers never discovered by rclpy: {undiscovered}")
    pytest.fail(f"the real-time flight failed twice: {failures}")


@pytest.fixture(scope="module", params=["ros2_bus", "iox2_monitor"])
def watched_flight(request, zulu_bin, tmp_path_factory):
    return flight(request.param, zulu_bin, tmp_path_factory)


@pytest.fixture(scope="module")
def realtime_flight(zulu_bin, tmp_path_factory):
    return flight("realtime", zulu_bin, tmp_path_factory)


def flight_rows(out: Path) -> dict:
    """flight.csv rows by stamp in integer nanoseconds (the bus stamps are exact ns)."""
    with open(out / "flight.csv", newline="") as f:
        return {round(float(r["t_s"]) * 1e9): r for r in csv.DictReader(f)}


def angle_diff_deg(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def euler_321_deg(q):
    """phi, theta, psi (deg) of a ROS quaternion (x, y, z, w), body w.r.t. NED."""
    phi = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x**2 + q.y**2))
    theta = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    psi = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y**2 + q.z**2))
    return [math.degrees(a) for a in (phi, theta, psi)]


# --- the graph ---------------------------------------------------------------------------

def test_each_process_is_one_node_in_the_graph(watched_flight):
    """/zulu/fsw and /zulu/plant were there, and never twice (one node per process: on a ROS 2
    bus the monitoring shares the bus node)."""
    seen = [s for s in watched_flight.nodes_seen if ("fsw", "/zulu") in s]
    assert seen, (f"{len(watched_flight.nodes_seen)} graph samples, the last: "
                  f"{watched_flight.nodes_seen[-3:]}; publishers: {watched_flight.publishers_seen}")
    assert any(("plant", "/zulu") in s for s in seen), seen[-1]
    for sample in watched_flight.nodes_seen:
        zulu_nodes = [n for n in sample if n[1] == "/zulu"]
        assert len(zulu_nodes) == len(set(zulu_nodes)), f"a node name twice: {sample}"
        assert set(zulu_nodes) <= {("fsw", "/zulu"), ("plant", "/zulu")}, sample


def test_every_topic_was_listed_with_its_type(watched_flight):
    for topic, type_name in watched_flight.topics.items():
        assert watched_flight.topics_seen.get(topic) == {type_name}, \
            (topic, watched_flight.topics_seen.get(topic))


def test_every_topic_was_received(watched_flight):
    empty = [t for t, v in watched_flight.got.items() if not v]
    assert not empty, f"nothing received on {empty}"


# --- values against flight.csv -----------------------------------------------------------

def test_truth_altitude_matches_flight_csv(watched_flight):
    rows = flight_rows(watched_flight.out)
    truth = watched_flight.messages("/zulu/plant_truth")
    matched = [(t, rows[ns(t.stamp)]) for t in truth if ns(t.stamp) in rows]
    assert len(matched) >= 0.9 * len(truth) > 0, f"{len(matched)} of {len(truth)} matched a row"
    for t, row in matched:
        assert math.isclose(t.alt_ft, float(row["alt_ft"]), rel_tol=1e-12), (t.seq, row["t_s"])
    alts = [t.alt_ft for t, _ in matched]
    assert max(alts) > 500_000, "the truth stream covers the climb to orbit"


def test_imu_mirror_attitude_and_units_match_flight_csv(watched_flight):
    """sensor_msgs/Imu decodes with the stock package; its orientation (nav attitude, with the
    navigation noise) is flight.csv's attitude within 0.5 deg; a unit quaternion, FRD frame."""
    rows = flight_rows(watched_flight.out)
    imus = watched_flight.messages("/zulu/imu")
    compared = 0
    for imu in imus:
        row = rows.get(ns(imu.header.stamp))
        if row is None:
            continue
        q = imu.orientation
        assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0, rel_tol=1e-9)
        assert imu.header.frame_id == "base_link_frd"
        phi, theta, psi = euler_321_deg(q)
        want = [float(row[k]) for k in ("phi_deg", "theta_deg", "psi_deg")]
        if abs(want[1]) > 80:  # near gimbal lock phi and psi trade off
            continue
        for got, exp, name in zip((phi, theta, psi), want, ("phi", "theta", "psi")):
            assert abs(angle_diff_deg(got, exp)) < 0.5, (name, row["t_s"], got, exp)
        compared += 1
    assert compared >= 0.5 * len(imus) > 0, f"{compared} of {len(imus)} compared"
    # Specific force in m/s^2: along the body x axis under thrust, about T/m; at release
    # (drift) it is small. Max over the flight well above 1 g = 9.8 m/s^2 (stage 3 end).
    ax = [i.linear_acceleration.x for i in imus]
    assert 15.0 < max(ax) < 200.0, max(ax)


def test_velocity_mirror_is_ned_in_metres_per_second(watched_flight):
    rows = flight_rows(watched_flight.out)
    vels = watched_flight.messages("/zulu/nav/velocity_ned")
    assert vels and all(v.header.frame_id == "ned" for v in vels)
    # The nav velocity's speed, in m/s, against flight.csv's inertial speed in ft/s at the
    # same stamp: the same order (they differ by Earth rotation and noise, not by 3.28x).
    ratios = []
    for v in vels:
        row = rows.get(ns(v.header.stamp))
        if row is not None and float(row["vel_inertial_ft_s"]) > 5000:
            speed = math.sqrt(v.vector.x**2 + v.vector.y**2 + v.vector.z**2)
            ratios.append(speed / (float(row["vel_inertial_ft_s"]) * 0.3048))
    assert ratios, "no velocity sample matched a fast flight.csv row"
    assert 0.8 < statistics.median(ratios) < 1.2, statistics.median(ratios)


def test_phase_transitions_on_ros2_are_the_flights_own(watched_flight):
    rows = flight_rows(watched_flight.out)
    telemetry = watched_flight.messages("/zulu/fsw_telemetry")
    matched = 0
    for tm in telemetry:
        row = rows.get(ns(tm.stamp))
        if row is None:
            continue
        assert PHASES[tm.phase] == row["phase"], (tm.seq, row["t_s"])
        assert math.isclose(math.degrees(tm.alpha_est_rad), float(row["alpha_est_deg"]),
                            rel_tol=1e-9, abs_tol=1e-9), (tm.seq, row["t_s"])
        matched += 1
    assert matched >= 0.9 * len(telemetry) > 0, f"{matched} of {len(telemetry)} matched a row"
    seen = [PHASES[t.phase] for t in sorted(telemetry, key=lambda t: ns(t.stamp))]
    transitions = [p for i, p in enumerate(seen) if i == 0 or p != seen[i - 1]]
    csv_phases = [r["phase"] for r in rows.values()]
    csv_transitions = [p for i, p in enumerate(csv_phases) if i == 0 or p != csv_phases[i - 1]]
    assert transitions == csv_transitions, (transitions, csv_transitions)
    if "/zulu/actuator_command" in watched_flight.got:
        for cmd in watched_flight.messages("/zulu/actuator_command"):
            row = rows.get(ns(cmd.stamp))
            if row is not None:
                assert PHASES[cmd.phase] == row["phase"], (cmd.seq, row["t_s"])


def test_clock_and_diagnostics_carry_sim_time(watched_flight):
    rows = flight_rows(watched_flight.out)
    clocks = [ns(c.clock) for c in watched_flight.messages("/clock")]
    assert clocks and all(c in rows for c in clocks), "every /clock value is a frame's sim time"
    assert clocks == sorted(clocks)
    by_node = {}
    for d in watched_flight.messages("/diagnostics"):
        for s in d.status:
            by_node.setdefault(s.name, []).append((ns(d.header.stamp), s))
    assert set(by_node) == {"zulu/fsw", "zulu/plant"}, set(by_node)
    last_t = max(rows)
    for name, statuses in by_node.items():
        stamps = [t for t, _ in statuses]
        assert max(stamps) >= 0.9 * last_t, (name, max(stamps), last_t)
        levels = {s.level for _, s in statuses}
        assert levels <= {b"\x00", b"\x01"}, (name, levels)  # OK / WARN (starting): no error
        assert statuses[-1][1].message == "finished", (name, statuses[-1][1])
        assert {kv.key for kv in statuses[-1][1].values} >= {"seq", "frames_received"}


# --- rates -------------------------------------------------------------------------------

def sim_rate_hz(stamps_ns):
    """The rate of a stream in sim time: one over the median step between consecutive
    distinct stamps (robust to a sample lost on the way)."""
    s = sorted(set(stamps_ns))
    steps = [b - a for a, b in zip(s, s[1:])]
    return 1e9 / statistics.median(steps) if steps else 0.0


def test_every_topic_comes_at_its_configured_rate_in_sim_time(watched_flight):
    streams = watched_flight.streams()
    rates = watched_flight.configured_rates_hz()
    last_t = max(flight_rows(watched_flight.out))
    report, bad = {}, {}
    for name, want in rates.items():
        stamps = [t for t, _ in streams.get(name, [])]
        got = sim_rate_hz(stamps)
        report[name] = (want, round(got, 2), len(stamps))
        if abs(got - want) > RATE_TOLERANCE * want:
            bad[name] = report[name]
        # Seen across the whole flight, not one burst.
        elif max(stamps) - min(stamps) < 0.9 * last_t:
            bad[name] = (*report[name], "span", (max(stamps) - min(stamps)) / 1e9)
    print(f"sim-time rates (want, got, n): {report}")
    assert not bad, f"off rate (want Hz, got Hz, samples): {bad}; published by the ROS 2 " \
        f"sides: {watched_flight.published}"


@pytest.mark.skipif(os.environ.get("ZULU_REALTIME_TESTS") != "1",
                    reason="real-time test: opt in with ZULU_REALTIME_TESTS=1 on a host that "
                           "holds a 100 Hz loop on time (docs/timing.md); the sim-time rate "
                           "test above checks the configured rates in every run")
def test_realtime_flight_delivers_every_topic_at_its_default_rate(realtime_flight):
    """The wall-clock receive rate (DDS receive timestamps) of each stream is its documented
    default rate +/- 10%, during a 10 s real-time flight. Opt-in, as the other real-time
    tests: on this shared VM the host deschedules the vCPUs for up to 80 ms (docs/timing.md),
    the FSW loses frames and its telemetry rate falls to 44-50 Hz of the 50 (seen in CI)."""
    streams = realtime_flight.streams()
    rates = realtime_flight.configured_rates_hz()
    for name, want in DEFAULT_RATES_HZ.items():
        assert rates[name] == want, f"{name}: the default rate is no longer the documented one"
    report, bad = {}, {}
    for name, want in rates.items():
        rx = sorted(r for _, r in streams.get(name, []))
        got = (len(rx) - 1) / ((rx[-1] - rx[0]) * 1e-9) if len(rx) > 2 else 0.0
        report[name] = (want, round(got, 2), len(rx))
        # The rate over what arrived, and the whole flight arrived (the processes waited for
        # the subscribers before frame 0).
        if abs(got - want) > RATE_TOLERANCE * want or len(rx) < 0.9 * want * REALTIME_S:
            bad[name] = report[name]
    print(f"wall-clock receive rates (want, got, n): {report}")
    assert not bad, f"off rate (want Hz, got Hz, samples): {bad}; publishers seen: " \
        f"{ {t: realtime_flight.publishers_seen.get(t.split(' ')[0]) for t in bad} }"


# --- the intruder ------------------------------------------------------------------------

def test_the_watched_lockstep_flights_were_paced(watched_flight):
    """The pace the monitor relies on was in force: the plant's paced frame is a frame over
    WATCHED_SPEEDUP, and the flight took at least its frames' paced time (pacing only waits)."""
    plant = json.loads((watched_flight.out / "plant_stats.json").read_text())
    frame_ns = 1e9 / watched_flight.config["fsw"]["rate_hz"]
    assert plant["pace_period_ns"] == round(frame_ns / WATCHED_SPEEDUP), plant
    paced_s = (plant["frames"] - 1) * plant["pace_period_ns"] * 1e-9
    assert watched_flight.wall_s >= paced_s, (watched_flight.wall_s, paced_s)


def test_an_intruder_on_the_bus_topics_changes_nothing(zulu_bin, tmp_path_factory):
    """Forged frames and commands from another ROS 2 node reached neither process: the ROS 2
    flight is byte-identical to the same mission over iceoryx2, and neither side lost its
    peer."""
    ros2 = flight("ros2_bus", zulu_bin, tmp_path_factory)
    iox2 = flight("iox2_monitor", zulu_bin, tmp_path_factory)
    assert ros2.forged > 10, "the intruder published almost nothing during the flight"
    assert (ros2.out / "flight.csv").read_bytes() == (iox2.out / "flight.csv").read_bytes(), \
        "flight.csv differs from the iceoryx2 flight's"
    for side in ("fsw", "plant"):
        stats = json.loads((ros2.out / f"{side}_stats.json").read_text())
        assert stats["peer_timeouts"] == 0, (side, stats)
