#!/usr/bin/env bash
# The live probe on a real CT head (invesalius-examples, HU): a 2 MHz microconvex probe on the
# right temple, ultrasound from the CT (skull reflection and shadow) through a corotational
# deformation of the scalp side; --modality slice shows the CT itself with a window preset.
# With a display the window opens; without one the scripted path's frames are written, in
# B-mode and as a bone-window CT slice.
source "$(dirname "$0")/common.sh"
cranium_ct "$out/cranium.mhd"
probe="$root/build/release/apps/probe_demo/warpslice-probe"
[ -x "$probe" ] || cmake --build --preset release --target warpslice_probe
# Linear tets over the right half of the head from the temple's skin inwards, held on their far side.
run mesh --box 100 120 100 --origin 50 70 35 --cells 10 12 10 --elements tet --out "$out/box.vtu"
cat > "$out/scene.json" <<'JSON'
{"mesh": "box.vtu",
 "source": {"ct": "cranium.mhd", "speckle": {"spacing_mm": 0.5}},
 "model": {"type": "corotational", "tolerance": 1e-6, "setup": {"units": {"length": "mm", "E": "kPa"},
   "materials": [{"name": "head", "E": 30, "nu": 0.45}], "fixed": {"x_min": 145}}},
 "probe": {"type": "curvilinear", "radius_mm": 20, "fov_deg": 80, "depth_mm": 110, "spacing_mm": 0.3, "elevation_mm": 8},
 "trajectory": {"fps": 30, "keys": [{"t": 0, "centre": [52, 131, 90], "axis": [1, 0, 0], "lateral": [0, 1, 0]}]},
 "ultrasound": {"frequency_mhz": 2.0, "beam": {"focus_depth_mm": 50, "focal_width_mm": 3, "samples": 3}},
 "display": {"tgc": [[0, 0], [110, 25]], "dynamic_range_db": 60}}
JSON
if [ -n "${DISPLAY:-}" ] && [ -z "${CI:-}" ]; then
  exec "$probe" --scene "$out/scene.json"
fi
"$probe" --scene "$out/scene.json" --headless --frames 40 --out "$out/frames"
"$probe" --scene "$out/scene.json" --headless --frames 40 --modality slice --window ct-bone --out "$out/ct_frames"
echo "probe_ct_head: B-mode frames in $out/frames, CT slices in $out/ct_frames (open the window: $probe --scene $out/scene.json)"
