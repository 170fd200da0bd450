#!/usr/bin/env bash
# Installs what is missing (Debian 12), builds dishload in Release and runs the main job on the bundled
# default scene (assets/scenes/default.scene).
# Usage: scripts/run_default.sh [build-dir]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
"$here/scripts/install_deps.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2 --target validate_placements
"$build/apps/validate_placements" --scene "$here/assets/scenes/default.scene" --count 16 --out "$build/default_placements.csv"
