#!/usr/bin/env bash
# The live probe on a real T1 MR head (mricron-data's ch2, 1 mm): a 60 mm linear probe on the
# left side of the head, pressing as it slides; the MR is sliced through linear FEM condensed
# onto every free surface node (seconds, once; then a small solve per frame) with its 1-99 % window (MR makes no ultrasound, so the app shows the slice view).
# With a display the window opens; without one the scripted path's frames are written.
source "$(dirname "$0")/common.sh"
volume=/usr/share/mricron/templates/ch2.nii.gz
[ -f "$volume" ] || "$root/scripts/setup.sh"
probe="$root/build/release/apps/probe_demo/warpslice-probe"
[ -x "$probe" ] || cmake --build --preset release --target warpslice_probe
# Linear tets around the voxel centres (x -90..90, y -91..125, z -71..109), the right side held.
run mesh --box 184 220 184 --origin -92 -93 -73 --cells 12 14 12 --elements tet --out "$out/box.vtu"
cat > "$out/scene.json" <<JSON
{"mesh": "box.vtu",
 "source": {"mr": "$volume"},
 "model": {"type": "condensed-linear", "setup": {"units": {"length": "mm", "E": "kPa"},
   "materials": [{"name": "head", "id": 0, "E": 10.0, "nu": 0.45}], "fixed": {"x_max": -80.0}}},
 "probe": {"type": "linear", "width_mm": 60, "depth_mm": 120, "spacing_mm": 0.3, "elevation_mm": 12},
 "trajectory": {"fps": 30, "keys": [{"t": 0, "centre": [92, 17, 20], "axis": [-1, 0, 0], "lateral": [0, 1, 0]}]}}
JSON
if [ -n "${DISPLAY:-}" ] && [ -z "${CI:-}" ]; then
  exec "$probe" --scene "$out/scene.json"
fi
"$probe" --scene "$out/scene.json" --headless --frames 40 --out "$out/frames"
echo "probe_mr_head: frames in $out/frames (open the window: $probe --scene $out/scene.json)"
