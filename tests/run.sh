#!/usr/bin/env bash
# The project's one test command (README "Run the tests"; .ci/run calls it).
# It installs what the tests need itself, so it runs the same on a fresh machine as on CI.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages the build and the flight plots need (plotters: fontconfig + a TrueType font;
# DDS Security: OpenSSL's headers and pkg-config).
need_apt=()
for pkg in libfontconfig1-dev libfreetype-dev fonts-dejavu-core libssl-dev pkg-config; do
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
# tests (docs/timing.md) need a host that can schedule a 100 Hz SCHED_FIFO loop on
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

# --- DDS Security (docs/security.md) --------------------------------------------------------
# The zulu_bus feature `dds-security` (authentication, access control, encryption): a plain
# participant and another keystore's are never matched, a denied writer cannot be created, and
# a lockstep flight over it is byte for byte the iceoryx2 flight. Last, because it rebuilds
# the binaries with the feature (OpenSSL: libssl-dev, checked above with the other packages).
echo "== DDS Security: the bus tests and a flight with a keystore (feature dds-security)"
cargo build --release --locked --workspace --bins --features zulu_bus/dds-security
cargo test --release --locked -p zulu_bus --features dds-security --lib dds_security
cargo test --release --locked -p zulu_tests --features dds-security --test flights \
  over_dds_security

# --- Fuzzing (fuzz/Cargo.toml) ---------------------------------------------------------------
# The cargo-fuzz targets, briefly, from the committed corpus (new inputs go to a scratch
# directory, so the tree is untouched; a crash fails the run and leaves its input in
# fuzz/artifacts/). Needs the nightly toolchain and cargo-fuzz; without them the corpus replay
# on stable (tests/tests/fuzz_corpus.rs, above) is what runs, and this says so.
fuzz_seconds=${ZULU_FUZZ_SECONDS:-10}
if cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "== cargo fuzz: every target for ${fuzz_seconds} s"
  fuzz_scratch=$(mktemp -d)
  for target in shared_memory cdr_sample config_text; do
    mkdir -p "$fuzz_scratch/$target"
    fuzz_rc=0
    (cd fuzz && cargo +nightly fuzz run -s none "$target" "$fuzz_scratch/$target" \
      "corpus/$target" -- -max_total_time="$fuzz_seconds" -print_final_stats=1) \
      >"$fuzz_scratch/$target.log" 2>&1 || fuzz_rc=$?
    grep -E "^(stat::number_of_executed_units|stat::new_units_added|Done)" \
      "$fuzz_scratch/$target.log" || true
    if ((fuzz_rc != 0)); then
      tail -n 60 "$fuzz_scratch/$target.log" >&2
      echo "tests/run.sh: cargo fuzz $target failed (exit $fuzz_rc); a crashing input is kept in fuzz/artifacts/$target/" >&2
      exit 1
    fi
  done
  rm -rf "$fuzz_scratch"
else
  echo "== cargo fuzz: skipped (no nightly toolchain with cargo-fuzz here); the corpus was replayed on stable"
fi
