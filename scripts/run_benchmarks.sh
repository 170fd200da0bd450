#!/usr/bin/env bash
# Builds the benchmarks in Release and runs each one, printing its table; the JSON lines are collected in
# build-bench/bench_results.jsonl. Usage: scripts/run_benchmarks.sh [bench_name ...]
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
echo "JSON lines: $build/bench_results.jsonl"
