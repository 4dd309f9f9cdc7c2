#!/usr/bin/env bash
# The project's one test command (README "Run the tests"; .ci/run calls it).
# It installs what the tests need itself, so it runs the same on a fresh machine as on CI.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages the build and the flight plots need (plotters: fontconfig + a TrueType font).
need_apt=()
for pkg in libfontconfig1-dev libfreetype-dev fonts-dejavu-core; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if ((${#need_apt[@]})); then
  if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null 2>&1; then
    echo "== installing ${need_apt[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
  else
    echo "tests/run.sh: missing system packages: ${need_apt[*]} (install them, e.g. with apt-get)" >&2
    exit 1
  fi
fi

# A full disk fails the build in the linker (a CI run here: `ld terminated with signal 7 [Bus
# error]`): say so first. Measured cold: 2.8 GB of target/ plus 1.2 GB for the ROS 2 venv.
# Only a warning: it never stops the run (nothing here may fail under set -e).
target_fs=${CARGO_TARGET_DIR:-.}
while [[ ! -d $target_fs ]]; do target_fs=$(dirname "$target_fs"); done
free_kb=$(df -Pk "$target_fs" 2>/dev/null | awk 'NR == 2 { print $4 }') || free_kb=
if [[ $free_kb =~ ^[0-9]+$ ]] && ((free_kb < 4 * 1024 * 1024)); then
  echo "tests/run.sh: warning: only $((free_kb / 1024)) MB free on the file system of $target_fs;" \
    "a cold build and the ROS 2 venv need about 4 GB (a full disk fails in the linker)" >&2
fi

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy (every target, warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings

# The end-to-end tests start the `zulu`, `fsw` and `plant` binaries. `cargo test` builds a
# package's binaries only for that package's own integration tests, so on a clean clone
# `target/release/zulu` and `fsw` would not exist: build every binary and example first, in the
# same profile, so the test run and the ROS 2 suite below reuse them.
echo "== cargo build (every binary and example, release)"
cargo build --release --locked --workspace --bins --examples

echo "== cargo test (workspace, release: the flight tests fly whole missions)"
cargo test --workspace --release --locked

# The workspace run above already flies one short real-time flight (a stall that must be
# recorded, counted and reported: timing_realtime.rs, safe on any host). The strict budget
# tests (issue 6, docs/timing.md) need a host that can schedule a 100 Hz SCHED_FIFO loop on
# time; opt in on one. They fly alone, after everything else.
if [[ "${ZULU_REALTIME_TESTS:-0}" == 1 ]]; then
  echo "== real-time budget tests (ZULU_REALTIME_TESTS=1)"
  cargo test --release --locked -p zulu_tests --test timing_realtime -- --ignored --test-threads=1
fi

# --- ROS 2 (tests/ros2, docs/ros2.md) ------------------------------------------------------
echo "== ROS 2 interop: rclpy (Jazzy wheels from PyPI, cached venv) against the Rust transport"
# The launcher, both processes and the example publisher were built above, before the tests.
ros2_target_dir=$(cargo metadata --format-version 1 --no-deps --locked |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
ros2_venv=$(tests/ros2/setup_venv.sh)
ros2_rc=0
ZULU_ROS2_PUBLISHER="$ros2_target_dir/release/examples/ros2_publisher" \
ZULU_BIN="$ros2_target_dir/release/zulu" \
  "$ros2_venv/bin/python" -m pytest -c tests/ros2/pytest.ini tests/ros2 || ros2_rc=$?
if ((ros2_rc == 5)); then
  echo "tests/ros2: pytest collected no tests: that is a failure, not a pass" >&2
fi
((ros2_rc == 0)) || exit "$ros2_rc"
# --- end ROS 2 -------------------------------------------------------------------------------
