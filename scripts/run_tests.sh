#!/usr/bin/env bash
# Installs what is missing (Debian 12), builds dishload in Release and runs the whole test suite with ctest.
# Usage: scripts/run_tests.sh [build-dir]     (CI=true turns warnings into errors)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
"$here/scripts/install_deps.sh"
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDISHLOAD_WERROR=$werror
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2 --timeout 900
