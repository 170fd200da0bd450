#!/usr/bin/env bash
# Runs the Open3D baseline (bench/match_open3d.py) on the scans bench_match_sensors wrote, in its own Python
# environment: bench/.venv (or $VENV), created with pip (open3d, numpy) when missing.
# Usage: bench/run_match_open3d.sh SCAN_DIR [--max-scans N] [--sensors a,b] [--views 1,3]
# Open3D's wheel loads Debian's libusb-1.0-0 (libusb-1.0.so.0): if it is missing this script says so and
# installs it with apt-get when run as root, else stops and asks for `sudo apt-get install libusb-1.0-0`.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
venv=${VENV:-$here/.venv}
if ! ldconfig -p | grep -q 'libusb-1\.0\.so\.0'; then
  echo "Open3D needs libusb-1.0.so.0 (Debian package libusb-1.0-0), which is not installed." >&2
  if [ "$(id -u)" = 0 ]; then
    echo "Installing libusb-1.0-0 with apt-get." >&2
    apt-get update -qq && apt-get install -y -qq libusb-1.0-0
  else
    echo "Install it with: sudo apt-get install libusb-1.0-0" >&2
    exit 1
  fi
fi
if ! "$venv/bin/python" -c 'import open3d, numpy' 2>/dev/null; then
  echo "Creating $venv with pip: open3d numpy" >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip
  "$venv/bin/pip" install --quiet open3d numpy
fi
OMP_NUM_THREADS=1 exec "$venv/bin/python" "$here/match_open3d.py" "$@"
