#!/usr/bin/env bash
# Ultrasound simulated from a real CT head (Debian's invesalius-examples, HU) after Wein et al.
# (MICCAI 2007): a 2 MHz microconvex probe on the right temple sliding 12 mm upward. Impedance and
# attenuation come from HU through the default tissue curve, so the scalp and the skull's surface
# reflect, the skull attenuates (about 45 dB through its 6 mm here) and casts its shadow; TGC
# brings the ventricles up faintly behind it, as in a transcranial scan. No deformation (the
# box mesh only carries the volume).
source "$(dirname "$0")/common.sh"
cranium_ct "$out/cranium.mhd"
run mesh --box 248 248 164 --origin -2 -2 -2 --cells 16 16 10 --elements hex --out "$out/box.vtu"
cat > "$out/scene.json" <<'JSON'
{"mesh": "box.vtu",
 "source": {"ct": "cranium.mhd", "speckle": {"spacing_mm": 0.4}},
 "probe": {"type": "curvilinear", "radius_mm": 20, "fov_deg": 80, "depth_mm": 110, "spacing_mm": 0.3, "elevation_mm": 8},
 "trajectory": {"fps": 4, "keys": [
   {"t": 0, "centre": [52, 131, 84], "axis": [1, 0, 0], "lateral": [0, 1, 0]},
   {"t": 2, "centre": [52, 131, 96], "axis": [1, 0, 0], "lateral": [0, 1, 0]}]},
 "ultrasound": {"frequency_mhz": 2.0, "beam": {"focus_depth_mm": 50, "focal_width_mm": 3, "samples": 5}},
 "display": {"tgc": [[0, 0], [110, 25]], "dynamic_range_db": 60},
 "output": {"folder": "frames", "mha": "sweep.mha", "contact_sheet": "contact_sheet.png"}}
JSON
run run "$out/scene.json"
echo "bmode_ct_head: frames, sweep.mha and contact_sheet.png in $out/frames"
