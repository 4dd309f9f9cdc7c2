"""Forged peers are never obeyed (zulu_bus "Peers", docs/security.md): a process of its own
(tests/ros2/forge.py, run with this venv's Python) joins a running lockstep flight's bus under
the peers' names, after the start-up handshake, and forges the plant's FINISHED heartbeat, the
FSW's, actuator commands with cutoff and sensor frames numbered ahead of the plant's (arriving
before the genuine ones), pitched to steer the vehicle off its trajectory:

* over iceoryx2, with the iceoryx2 Python bindings (the crate's version) and ctypes copies of
  the zulu_msgs structs, as nodes "plant" and "fsw" of the run's prefix;
* over ROS 2 / DDS, with rclpy, as nodes /zulu/plant and /zulu/fsw of the run's domain.

Either way flight.csv is byte for byte the untouched flight's, the flight ends as it does, and
each process counts every forged topic it heard as foreign (fsw_stats.json /
plant_stats.json `foreign_samples`; a receiver's buffer of 16 per publisher may drop the oldest
of a burst under load, so at least one and at most what was sent).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, SHORT_FLIGHT, check_outcome, zulu_fly
from test_ros2_flight import FLIGHT_TIMEOUT_S, domain_for

DURATION_S = 30.0
# Paced: 3 s of wall clock for the forger to act in (pacing changes nothing in lockstep).
PACED = [f"run.duration_s={DURATION_S}", "run.lockstep_speedup_max=10"]
FORGE = Path(__file__).resolve().parent / "forge.py"
FORGED_TOPICS = {  # forge.py's count -> (process, its foreign_samples key)
    "frames": ("fsw", "sensor_frame"),
    "plant_health": ("fsw", "plant_health"),
    "commands": ("plant", "actuator_command"),
    "fsw_health": ("plant", "fsw_health"),
}


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=FLIGHT_TIMEOUT_S, **kw)


@pytest.fixture(scope="module")
def untouched(zulu_bin, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("untouched")
    r = run(zulu_fly(zulu_bin, "nominal_iox2.toml", out, [f"run.duration_s={DURATION_S}"]))
    check_outcome(r.returncode, out, SHORT_FLIGHT, r.stdout)
    return out


def forged_flight(zulu_bin, out: Path, config: str, sets: list[str], forger_args: list[str]):
    """Flies config with sets while forge.py forges into it; returns (flight log, sent)."""
    flight = subprocess.Popen(zulu_fly(zulu_bin, config, out, PACED + sets), cwd=REPO,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        forger = run([sys.executable, str(FORGE), *forger_args])
        log, _ = flight.communicate(timeout=FLIGHT_TIMEOUT_S)
    finally:
        if flight.poll() is None:
            flight.kill()
    assert forger.returncode == 0, forger.stdout[-3000:]
    check_outcome(flight.returncode, out, SHORT_FLIGHT, log)
    sent = json.loads(forger.stdout.strip().splitlines()[-1])
    assert all(sent[k] > 0 for k in FORGED_TOPICS), \
        f"the forger sent too little, the flight was over before it could: {sent}"
    return log, sent


def check_nothing_obeyed(out: Path, untouched: Path, log: str, sent: dict):
    assert (out / "flight.csv").read_bytes() == (untouched / "flight.csv").read_bytes(), \
        "the forged samples changed the flight"
    stats = {who: json.loads((out / f"{who}_stats.json").read_text()) for who in ("fsw", "plant")}
    for key, (who, topic) in FORGED_TOPICS.items():
        counted = stats[who]["foreign_samples"][topic]
        assert 1 <= counted <= sent[key], (topic, counted, sent, stats[who])
    assert stats["fsw"]["end_reason"] == "plant finished the flight", stats["fsw"]
    assert stats["plant"]["insertion_time_s"] is None, "a forged cutoff was taken"
    assert stats["plant"]["rejected_total"] == 0, stats["plant"]
    assert stats["fsw"]["peer_timeouts"] == 0 and stats["plant"]["peer_timeouts"] == 0
    assert "never obeyed" in log, log[-3000:]


def test_a_forging_process_on_the_iceoryx2_bus_is_not_obeyed(zulu_bin, untouched,
                                                             tmp_path_factory):
    out = tmp_path_factory.mktemp("forged_iox2")
    prefix = f"zulu_pyforge_{os.getpid()}_"  # the run's iceoryx2 files, this process's own
    log, sent = forged_flight(zulu_bin, out, "nominal_iox2.toml", [f"run.prefix={prefix}"],
                              ["iox2", "--prefix", prefix])
    check_nothing_obeyed(out, untouched, log, sent)


def test_nodes_named_like_the_peers_on_the_ros2_bus_are_not_obeyed(zulu_bin, untouched,
                                                                    tmp_path_factory):
    out = tmp_path_factory.mktemp("forged_ros2")
    domain = domain_for(1)  # an offset no other flight of the suite uses
    log, sent = forged_flight(zulu_bin, out, "nominal_ros2.toml", [f"ros2.domain_id={domain}"],
                              ["ros2", "--domain", str(domain)])
    check_nothing_obeyed(out, untouched, log, sent)
