#!/usr/bin/env bash
# Flies every lockstep config of launch_configs/ with this tree's build and with the build of
# BASE (a commit), and compares their flight.csv byte for byte. A refactor that must not
# change any flight passes this against the commit before it:
#
#   tests/compare_flights.sh b6ed277
#
# BASE is built in a git worktree under target-compare/ (its own cargo target dir, seeded from
# this tree's so the dependencies are not compiled again). Real-time configs are skipped: a
# real-time flight depends on the wall clock and is not bit-reproducible by design.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: tests/compare_flights.sh BASE_COMMIT}
work=$PWD/target-compare
base_tree=$work/base
mkdir -p "$work"
if [[ ! -d $base_tree ]]; then
  git worktree add --detach "$base_tree" "$base" >/dev/null
else
  git -C "$base_tree" checkout --quiet --detach "$base"
fi
if [[ ! -d $base_tree/target && -d target/release ]]; then
  mkdir -p "$base_tree/target" && cp -a target/release "$base_tree/target/"
fi
echo "== building this tree and $base"
cargo build --release --locked --workspace --bins
(cd "$base_tree" && cargo build --release --locked --workspace --bins)
fail=0
for cfg in launch_configs/*.toml; do
  name=$(basename "$cfg" .toml)
  if grep -Eq '^\s*mode\s*=\s*"realtime"' "$cfg"; then
    echo "skip $name (real time)"
    continue
  fi
  new=$work/new/$name old=$work/old/$name
  rm -rf "$new" "$old"
  target/release/zulu fly "$cfg" --out "$new" >/dev/null 2>&1 || true
  "$base_tree/target/release/zulu" fly "$cfg" --out "$old" >/dev/null 2>&1 || true
  if [[ ! -s $old/flight.csv ]]; then
    echo "FAIL $name: $base wrote no flight.csv"; fail=1
  elif cmp -s "$new/flight.csv" "$old/flight.csv"; then
    echo "same $name ($(wc -l <"$new/flight.csv") rows)"
  else
    echo "DIFF $name: flight.csv differs from $base's"; fail=1
  fi
done
exit $fail
