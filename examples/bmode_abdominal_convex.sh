#!/usr/bin/env bash
# An abdominal-style label phantom (skin fat, liver-like tissue, a stiff hyperechoic lesion, a soft
# anechoic cyst, a bone-like plate) scanned by a convex C5-2 probe pressing 10 mm in as it slides:
# ultrasound from the labels and the tissue table (reflections, transmission losses, attenuation at
# 3.5 MHz: the plate casts an acoustic shadow, the cyst brightens what lies under it), speckle
# synthesized for the region the probe images; hexahedra from the labels, linear FEM condensed
# onto the probe's nodes, the stiff lesion 6x and the cyst 0.2x the tissue's stiffness.
source "$(dirname "$0")/common.sh"
/usr/bin/python3 "$here/make_abdominal_phantom.py" "$out/labels.mha"
run mesh --labels "$out/labels.mha" --block 10 --out "$out/abdomen.vtu"
cat > "$out/scene.json" <<'JSON'
{"mesh": "abdomen.vtu",
 "source": {"labels": "labels.mha", "speckle": {"spacing_mm": 0.3}},
 "tissues": {"labels": {"5": {"name": "stiff lesion", "impedance_mrayl": 1.70, "attenuation_db_cm_mhz": 0.8,
                              "echogenicity": 1.8}}},
 "model": {"type": "condensed-linear", "setup": {
   "units": {"length": "mm", "E": "kPa"},
   "materials": [{"name": "soft tissue", "id": 1, "E": 10, "nu": 0.45}, {"name": "fat", "id": 2, "E": 5, "nu": 0.45},
                 {"name": "cyst", "id": 3, "E": 2, "nu": 0.45}, {"name": "bone", "id": 4, "E": 100000, "nu": 0.3},
                 {"name": "stiff lesion", "id": 5, "E": 60, "nu": 0.45}],
   "cell_material_field": "material_id", "fixed": {"z_max": 0.5}}},
 "probe": {"preset": "convex-c5-2", "depth_mm": 90, "spacing_mm": 0.3},
 "trajectory": {"fps": 4, "keys": [
   {"t": 0, "centre": [74, 20, 100], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
   {"t": 1.5, "centre": [80, 20, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
   {"t": 3, "centre": [86, 20, 98], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
 "ultrasound": {"frequency_mhz": 3.5, "beam": {"focus_depth_mm": 50, "focal_width_mm": 3, "samples": 5}},
 "display": {"tgc": [[0, 0], [90, 30]], "dynamic_range_db": 60},
 "output": {"folder": "frames", "mha": "sweep.mha", "contact_sheet": "contact_sheet.png"}}
JSON
run run "$out/scene.json"
echo "bmode_abdominal_convex: frames, sweep.mha and contact_sheet.png in $out/frames"
