"""Fixtures for the ROS 2 interop tests: the Rust example publisher and an rclpy node.

The Rust side is `msgs/bus/examples/ros2_publisher.rs` (the zulu_bus ROS 2 transport): it
publishes every Zulu topic and standard mirror with known values and prints each message it
sent as one JSON line, which the tests compare with what rclpy receives.
"""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cargo_executable(cargo_args: list[str], name: str) -> str:
    """Builds with `cargo build <cargo_args>` and returns the path of executable `name`."""
    cmd = ["cargo", "build", "--locked", *cargo_args, "--message-format=json-render-diagnostics"]
    out = subprocess.run(cmd, cwd=REPO, check=True, stdout=subprocess.PIPE, text=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == name \
                and msg.get("executable"):
            return msg["executable"]
    raise RuntimeError(f"cargo built no {name} executable")


def _build_publisher() -> str:
    """Builds the example with cargo and returns its path (when run.sh did not pass one)."""
    return cargo_executable(["-p", "zulu_bus", "--features", "ros2", "--example", "ros2_publisher"],
                            "ros2_publisher")


@pytest.fixture(scope="session")
def zulu_bin() -> str:
    """The launcher (run.sh passes ZULU_BIN); built with the plant and fsw it starts."""
    return os.environ.get("ZULU_BIN") or cargo_executable(
        ["--release", "-p", "zulu", "-p", "zulu_fsw_app", "-p", "zulu_plant_app"], "zulu")


# `zulu fly`'s exit code per outcome (`zulu --help`, harness/README.md "Outcomes"), written out
# here rather than read from the launcher: a changed code fails the tests.
OUTCOME_CODES = {"orbit": 0, "aborted": 1, "suborbital": 3, "burnout_before_target": 4,
                 "loss_of_control": 5, "ground_impact": 6}
# A flight `run.duration_s` ends before the FSW commands cutoff.
SHORT_FLIGHT = "burnout_before_target"


def check_outcome(returncode: int, out, outcome: str, log: str):
    """Asserts a `zulu fly` into `out` ended with `outcome`: its exit code and summary.json's."""
    assert returncode == OUTCOME_CODES[outcome], \
        f"exit {returncode}, expected {OUTCOME_CODES[outcome]} ({outcome}):\n{log[-3000:]}"
    summary = json.loads((Path(out) / "summary.json").read_text())
    assert summary["outcome"] == outcome, f"{summary['outcome']}:\n{log[-3000:]}"
    assert summary["completed"] == (outcome == "orbit"), log[-3000:]


def zulu_fly(zulu: str, config: str, out, sets: list[str]) -> list[str]:
    """The command line of `zulu fly launch_configs/<config> --out <out> --set <each of sets>`."""
    return [zulu, "fly", str(REPO / "launch_configs" / config), "--out", str(out),
            *[a for s in sets for a in ("--set", s)]]


@pytest.fixture(scope="session")
def publisher_binary() -> str:
    path = os.environ.get("ZULU_ROS2_PUBLISHER") or _build_publisher()
    assert os.access(path, os.X_OK), f"{path} is not an executable"
    return path


def own_domain_id() -> int:
    """A DDS domain of its own for this pytest process: 210..232, away from the Rust tests'
    10..209, and different for concurrent runs (by pid)."""
    return 210 + os.getpid() % 23


class RunningPublisher:
    """The Rust publisher process and the messages it says it sent, by (topic, key)."""

    def __init__(self, binary: str, domain: int, period_ms: int):
        self.domain = domain
        self.sent: list[dict] = []
        self._lock = threading.Lock()
        self.proc = subprocess.Popen(
            [binary, "--domain", str(domain), "--period-ms", str(period_ms)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            with self._lock:
                self.sent.append(json.loads(line))

    def sent_on(self, topic: str) -> list[dict]:
        with self._lock:
            return [m["msg"] for m in self.sent if m["topic"] == topic]

    def sent_by(self, topic: str, key, wanted, timeout_s: float = 5.0) -> dict:
        """The messages sent on topic by key(msg), once every key in wanted is among them
        (rclpy can receive a message before this process has read its stdout line)."""
        deadline = time.monotonic() + timeout_s
        while True:
            by_key = {key(m): m for m in self.sent_on(topic)}
            missing = [k for k in wanted if k not in by_key]
            if not missing or time.monotonic() > deadline:
                assert not missing, f"{topic}: received {missing} that the publisher never printed"
                return by_key
            time.sleep(0.02)

    def stop(self) -> str:
        self.proc.terminate()
        try:
            _, err = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        return err or ""


@pytest.fixture(scope="module")
def rust_publisher(publisher_binary):
    pub = RunningPublisher(publisher_binary, own_domain_id(), period_ms=50)
    time.sleep(0.2)
    if pub.proc.poll() is not None:
        pytest.fail(f"ros2_publisher exited at once: {pub.stop()}")
    yield pub
    err = pub.stop()
    sys.stderr.write(err)


@pytest.fixture(scope="module")
def ros_node(rust_publisher):
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    context = Context()
    rclpy.init(context=context, domain_id=rust_publisher.domain)
    node = rclpy.create_node("zulu_test_monitor", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    node.executor_for_test = executor
    yield node
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def spin_until(node, condition, timeout_s: float, what: str):
    """Spins the node's executor until condition() is true; fails naming what it waited for."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout_s} s waiting for {what}")
        node.executor_for_test.spin_once(timeout_sec=0.05)
