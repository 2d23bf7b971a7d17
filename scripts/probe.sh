#!/usr/bin/env bash
# The live probe demo: install what is missing, build, and open warpslice-probe on the demo
# phantom (arguments go to it, e.g. --scene S.json). Without a display it runs headless and
# writes the scripted path's frames into probe_frames/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target warpslice_probe warpslice_cli
probe=build/release/apps/probe_demo/warpslice-probe
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
  exec "$probe" "$@"
fi
echo "probe: no display: running headless (open a window with xvfb-run -a $probe --screenshot shot.png)" >&2
exec "$probe" --headless --out probe_frames "$@"
