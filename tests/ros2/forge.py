"""A forger on a running Zulu flight's bus, from a process of its own (test_forged_peers.py).

    python forge.py iox2 --prefix <run prefix> [--from-seq N] [--batches N]
    python forge.py ros2 --domain <id>          [--from-seq N] [--batches N]

It joins the flight's bus under the genuine peers' names (iceoryx2 nodes "plant" and "fsw" on
the run's prefix; ROS 2 nodes /zulu/plant and /zulu/fsw in the run's domain), watches the
plant's heartbeats until the flight is at frame --from-seq (after the start-up handshake, where
the peers pin each other's publishers), then, per heartbeat it sees go by, for --batches
heartbeats, sends what would end or steer the flight if it were obeyed:
  * sensor frames numbered ahead of the plant's (they arrive before the genuine ones), pitched
    0.3 rad nose-up (flown, they steer the vehicle into a Q-alpha far beyond its limits);
  * the plant's Health { state: FINISHED } (ends the FSW's mission), as from the plant node;
  * actuator commands for those frames with cutoff (ends the flight);
  * the FSW's Health { state: FINISHED }, as from the FSW node.
It prints one JSON line on stdout: how many of each it sent ({"frames", "plant_health",
"commands", "fsw_health"}), 0 each if the flight never reached --from-seq.

iceoryx2: the iceoryx2 Python bindings (the same version as the Rust crate) with ctypes copies of
the zulu_msgs structs (#[repr(C)], msgs/src/*.rs); iceoryx2 itself refuses a service whose type
name, size or alignment differ from the Rust one, and the test checks the decoded heartbeats.
ROS 2: rclpy with the zulu_msgs interface package built from msgs/msg (setup_venv.sh).
"""

import argparse
import ctypes
import json
import sys
import time

FRAME_S = 0.01  # the 100 Hz frame of the nominal flight
FINISHED = 4  # zulu_msgs::NodeState::Finished
FSW, PLANT = 1, 2  # zulu_msgs::NodeId
COAST = 5  # zulu_msgs::FlightPhase::Coast
AHEAD = 5  # frames and commands forged per batch, numbered ahead of the flight
ROOT_DIR = "/dev/shm/zulu_iceoryx2/"  # zulu_bus iox2::ROOT_DIR


# ctypes copies of the zulu_msgs structs (#[repr(C)]); bools as one-byte integers.
class Time(ctypes.Structure):
    _fields_ = [("sec", ctypes.c_int32), ("nanosec", ctypes.c_uint32)]

    @staticmethod
    def type_name():
        return "zulu_msgs::Time"


ENGINE_SLOTS = 3
RCS_JETS = 2
F64x3 = ctypes.c_double * 3


class SensorFrame(ctypes.Structure):
    _fields_ = [
        ("seq", ctypes.c_uint64), ("stamp", Time),
        ("gyro_rate_rad_s", F64x3), ("accel_specific_force_ft_s2", F64x3),
        ("nav_euler_rad", F64x3), ("nav_vel_ned_ft_s", F64x3),
        ("nav_lat_rad", ctypes.c_double), ("nav_lon_rad", ctypes.c_double),
        ("nav_alt_ft", ctypes.c_double), ("nav_gamma_rad", ctypes.c_double),
        ("nav_heading_rad", ctypes.c_double),
        ("gimbal_pitch_rad", ctypes.c_double * ENGINE_SLOTS),
        ("gimbal_yaw_rad", ctypes.c_double * ENGINE_SLOTS),
        ("engine_on", ctypes.c_uint8 * ENGINE_SLOTS), ("stage", ctypes.c_uint8),
    ]

    @staticmethod
    def type_name():
        return "zulu_msgs::SensorFrame"


class ActuatorCommand(ctypes.Structure):
    _fields_ = [
        ("seq", ctypes.c_uint64), ("stamp", Time),
        ("gimbal_pitch_cmd_rad", ctypes.c_double * ENGINE_SLOTS),
        ("gimbal_yaw_cmd_rad", ctypes.c_double * ENGINE_SLOTS),
        ("rcs_throttle", ctypes.c_double * RCS_JETS),
        ("ignite_stage1", ctypes.c_uint8), ("separate_stage1", ctypes.c_uint8),
        ("ignite_stage2", ctypes.c_uint8), ("separate_stage2", ctypes.c_uint8),
        ("ignite_stage3", ctypes.c_uint8), ("cutoff", ctypes.c_uint8),
        ("phase", ctypes.c_uint8), ("safe_mode", ctypes.c_uint8),
    ]

    @staticmethod
    def type_name():
        return "zulu_msgs::ActuatorCommand"


class Health(ctypes.Structure):
    _fields_ = [
        ("seq", ctypes.c_uint64), ("stamp", Time), ("monotonic_ns", ctypes.c_uint64),
        ("node", ctypes.c_uint8), ("state", ctypes.c_uint8),
        ("peer_last_seq", ctypes.c_uint64), ("frames_received", ctypes.c_uint64),
        ("frames_rejected", ctypes.c_uint64), ("peer_timeouts", ctypes.c_uint64),
        ("peer_recoveries", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name():
        return "zulu_msgs::Health"


def stamp_of(seq: int) -> tuple[int, int]:
    """(sec, nanosec) of frame seq, as the plant stamps it (Time::from_secs_f64(seq * dt))."""
    total_ns = round(seq * FRAME_S * 1e9)
    return divmod(total_ns, 1_000_000_000)


class Iox2Bus:
    """The flight's iceoryx2 bus, as nodes "plant" and "fsw" of its prefix."""

    def __init__(self, prefix: str):
        import iceoryx2 as iox2
        self.iox2 = iox2
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        cfg = iox2.config.default()
        cfg.global_cfg.prefix = iox2.FileName.new(prefix)
        cfg.global_cfg.root_path = iox2.Path.new(ROOT_DIR)
        make = lambda name: iox2.NodeBuilder.new().name(iox2.NodeName.new(name)).config(cfg) \
            .create(iox2.ServiceType.Ipc)
        self.plant, self.fsw = make("plant"), make("fsw")
        # Watching the heartbeats: no handshake counts their subscribers.
        self.watch = self._service(self.plant, "plant/health", Health).subscriber_builder().create()
        self.publishers = []

    def _service(self, node, topic, ty, timeout_s: float = 60.0):
        """Opens the flight's service (never creates it: the flight's processes do, with their
        sizes, and would refuse one made with other settings)."""
        name = self.iox2.ServiceName.new(f"zulu/{topic}")
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                return node.service_builder(name).publish_subscribe(ty).open()
            except Exception:  # not there yet (the bindings raise one class per cause)
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.005)

    def heartbeats(self):
        """The plant's heartbeats received since the last call, as (seq, stamp s, node)."""
        out = []
        while (s := self.watch.receive()) is not None:
            h = s.payload().contents
            out.append((h.seq, h.stamp.sec + h.stamp.nanosec * 1e-9, h.node))
        return out

    def publishers_for(self):
        mk = lambda node, topic, ty: self._service(node, topic, ty).publisher_builder().create()
        self.publishers = [mk(self.plant, "sensor_frame", SensorFrame),
                           mk(self.plant, "plant/health", Health),
                           mk(self.fsw, "actuator_command", ActuatorCommand),
                           mk(self.fsw, "fsw/health", Health)]
        frames, plant_health, commands, fsw_health = self.publishers

        def send(p, msg):
            p.send_copy(msg)
            return 1

        def frame(seq):
            f = SensorFrame(seq=seq, stage=1, nav_alt_ft=43_000.0)
            f.stamp.sec, f.stamp.nanosec = stamp_of(seq)
            f.nav_vel_ned_ft_s[0] = 800.0
            f.nav_euler_rad[1] = 0.3
            return send(frames, f)

        def command(seq):
            c = ActuatorCommand(seq=seq, cutoff=1, phase=COAST)
            c.stamp.sec, c.stamp.nanosec = stamp_of(seq)
            for i in range(ENGINE_SLOTS):
                c.gimbal_pitch_cmd_rad[i] = 0.1
            return send(commands, c)

        def finished(p, node, seq):
            h = Health(seq=1 << 40, node=node, state=FINISHED)
            h.stamp.sec, h.stamp.nanosec = stamp_of(seq)
            return send(p, h)

        return {"frames": frame, "commands": command,
                "plant_health": lambda seq: finished(plant_health, PLANT, seq),
                "fsw_health": lambda seq: finished(fsw_health, FSW, seq)}

    def close(self):
        self.publishers.clear()


class Ros2Bus:
    """The flight's ROS 2 bus, as nodes /zulu/plant and /zulu/fsw in its domain."""

    def __init__(self, domain: int):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from zulu_msgs.msg import ActuatorCommand as Cmd, Health as H, SensorFrame as F
        self.rclpy, self.types = rclpy, (F, H, Cmd)
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        # The bus QoS (zulu_bus ros2::bus_qos): reliable, volatile, keep-last 10.
        self.qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                              reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE)
        self.plant = rclpy.create_node("plant", namespace="/zulu", context=self.context)
        self.fsw = rclpy.create_node("fsw", namespace="/zulu", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.plant)
        self.executor.add_node(self.fsw)
        self.received = []
        self.plant.create_subscription(
            H, "/zulu/plant/health",
            lambda h: self.received.append((h.seq, h.stamp.sec + h.stamp.nanosec * 1e-9, h.node)),
            self.qos)

    def heartbeats(self):
        self.executor.spin_once(timeout_sec=0.001)
        out, self.received = self.received, []
        return out

    def publishers_for(self):
        F, H, Cmd = self.types
        frames = self.plant.create_publisher(F, "/zulu/sensor_frame", self.qos)
        plant_health = self.plant.create_publisher(H, "/zulu/plant/health", self.qos)
        commands = self.fsw.create_publisher(Cmd, "/zulu/actuator_command", self.qos)
        fsw_health = self.fsw.create_publisher(H, "/zulu/fsw/health", self.qos)
        # Matched before the first forgery (volatile: a sample sent earlier is lost).
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not all(
                p.get_subscription_count() > 0 for p in (frames, plant_health, commands,
                                                         fsw_health)):
            self.executor.spin_once(timeout_sec=0.01)

        def send(p, msg):
            p.publish(msg)
            return 1

        def frame(seq):
            f = F(seq=seq, stage=1, nav_alt_ft=43_000.0, nav_vel_ned_ft_s=[800.0, 0.0, 0.0],
                  nav_euler_rad=[0.0, 0.3, 0.0])
            f.stamp.sec, f.stamp.nanosec = stamp_of(seq)
            return send(frames, f)

        def command(seq):
            c = Cmd(seq=seq, cutoff=True, phase=COAST, gimbal_pitch_cmd_rad=[0.1] * ENGINE_SLOTS)
            c.stamp.sec, c.stamp.nanosec = stamp_of(seq)
            return send(commands, c)

        def finished(p, node, seq):
            h = H(seq=1 << 40, node=node, state=FINISHED)
            h.stamp.sec, h.stamp.nanosec = stamp_of(seq)
            return send(p, h)

        return {"frames": frame, "commands": command,
                "plant_health": lambda seq: finished(plant_health, PLANT, seq),
                "fsw_health": lambda seq: finished(fsw_health, FSW, seq)}

    def close(self):
        self.executor.shutdown()
        self.plant.destroy_node()
        self.fsw.destroy_node()
        self.rclpy.shutdown(context=self.context)


def flight_frame(bus, timeout_s: float, after: int = -1):
    """The frame the flight is at, from the newest plant heartbeat stamped after frame `after`
    (the forger's own FINISHED heartbeats, stamped at the frame they were sent in, come back
    to its watch too), or None by timeout. Each must decode as the plant's: node 2, a stamp
    on the frame grid (a layout that differs from the Rust one would not)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        frames = []
        for seq, t_s, node in bus.heartbeats():
            assert node == 2, f"a plant heartbeat that decodes as node {node}: layout mismatch"
            frame = round(t_s / FRAME_S)
            assert abs(frame * FRAME_S - t_s) < 1e-6, f"stamp {t_s} off the frame grid"
            frames.append(frame)
        if frames and max(frames) > after:
            return max(frames)
        time.sleep(0.0002)
    return None


def forge(bus, from_seq: int, batches: int) -> dict:
    sent = {"frames": 0, "plant_health": 0, "commands": 0, "fsw_health": 0}
    at = flight_frame(bus, 60.0)
    while at is not None and at < from_seq:
        at = flight_frame(bus, 10.0, at)
    if at is None:
        return sent
    send = bus.publishers_for()
    for _ in range(batches):
        for i in range(1, AHEAD + 1):
            sent["frames"] += send["frames"](at + i)
            sent["commands"] += send["commands"](at + i)
        sent["plant_health"] += send["plant_health"](at)
        sent["fsw_health"] += send["fsw_health"](at)
        at = flight_frame(bus, 5.0, at)  # the next batch once the flight has moved on
        if at is None:
            break
    return sent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("transport", choices=["iox2", "ros2"])
    ap.add_argument("--prefix", help="the run's iceoryx2 prefix (run.prefix)")
    ap.add_argument("--domain", type=int, help="the run's DDS domain (ros2.domain_id)")
    ap.add_argument("--from-seq", type=int, default=200)
    ap.add_argument("--batches", type=int, default=20)
    args = ap.parse_args()
    bus = Iox2Bus(args.prefix) if args.transport == "iox2" else Ros2Bus(args.domain)
    try:
        sent = forge(bus, args.from_seq, args.batches)
        print(json.dumps(sent), flush=True)
        # Keep the publishers until the flight is over (their samples stay deliverable).
        at = 0
        while (at := flight_frame(bus, 3.0, at)) is not None:
            pass
    finally:
        bus.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
