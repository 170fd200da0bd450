#!/usr/bin/env bash
# Builds the benchmarks in Release and runs each one, printing its table; the JSON lines are collected in
# build-bench/bench_results.jsonl. Usage: scripts/run_benchmarks.sh [bench_name ...]
# Opt-in: DISHLOAD_BENCH_PEERS=1 also runs the peer comparison (bench/peers/run_peers.sh: MuJoCo and PyBullet
# on the same drops; it needs the network once, for pip) and appends its JSON line.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build-bench
"$here/scripts/install_deps.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDISHLOAD_BUILD_TESTS=OFF >/dev/null
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$here"/bench/bench_*.cpp; do names+=("$(basename "${f%.cpp}")"); done
fi
cmake --build "$build" -j2 --target "${names[@]}"
: > "$build/bench_results.jsonl"
for n in "${names[@]}"; do
  echo "=== $n"
  "$build/bench/$n" | tee "$build/$n.out"
  grep '^{' "$build/$n.out" | tail -n 1 >> "$build/bench_results.jsonl"
done
if [ "${DISHLOAD_BENCH_PEERS:-0}" = 1 ]; then
  echo "=== validate_peers (bench/peers/run_peers.sh)"
  DISHLOAD_BENCH_BUILD=$build "$here/bench/peers/run_peers.sh"
  grep '^{' "$build/peers/run.out" | tail -n 1 >> "$build/bench_results.jsonl"
fi
echo "JSON lines: $build/bench_results.jsonl"
