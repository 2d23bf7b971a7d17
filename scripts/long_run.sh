#!/usr/bin/env bash
# The long run at full length: FRAMES (default 100000) frames of the closed probe path through
# corotational FEM and the slicer; prints the JSON report (drift, resident memory, allocations).
#   scripts/long_run.sh [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target warpslice_long_run
build/release/tests/long_run/warpslice_long_run --frames "${1:-100000}"
