#!/usr/bin/env bash
# The paper's phantom (gel block, soft inclusion) scanned by a linear probe sliding across its top
# while pressing 6 mm in and lifting off: B-mode from the phantom's speckle envelope volume,
# elevational beam of 5 samples focused at 30 mm, TGC, 50 dB display; the condensed linear FEM
# (the paper's real-time path) deforms the tissue under the probe every frame.
source "$(dirname "$0")/common.sh"
cat > "$out/scene.json" <<'JSON'
{"mesh": {"demo_phantom": {}},
 "source": {"demo_phantom": {"spacing_mm": 0.25}},
 "model": {"type": "condensed-linear"},
 "probe": {"preset": "linear-38", "depth_mm": 70, "spacing_mm": 0.17},
 "trajectory": {"fps": 6, "keys": [
   {"t": 0, "centre": [30, 33, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
   {"t": 1, "centre": [30, 45, 84], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
   {"t": 2, "centre": [30, 57, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
 "ultrasound": {"frequency_mhz": 7.5, "beam": {"focus_depth_mm": 30, "focal_width_mm": 1.5, "samples": 5}},
 "display": {"tgc": [[0, 0], [70, 8]], "dynamic_range_db": 50},
 "output": {"folder": "frames", "mha": "sweep.mha", "contact_sheet": "contact_sheet.png"}}
JSON
run run "$out/scene.json"
echo "bmode_phantom_sweep: frames, sweep.mha (PLUS sequence) and contact_sheet.png in $out/frames"
