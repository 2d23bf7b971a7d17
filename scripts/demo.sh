#!/usr/bin/env bash
# Quick start 1: install what is missing, build, and render the built-in demo scene.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
build/release/apps/warpslice/warpslice demo --out "${1:-demo_out}"
