#!/usr/bin/env bash
# The paper's phantom pressed and imaged by each probe type: the probe's own face (flat for the
# linear and phased arrays, convex for the curvilinear one) presses 6 mm into the top, then the
# same probe images the deformed phantom through its field of view.
source "$(dirname "$0")/common.sh"
run demo --coarse --out "$out/demo" >/dev/null   # the phantom's B-mode reference volume
run mesh --phantom --max-volume 300 --out "$out/phantom.vtu"
cat > "$out/setup.json" <<'JSON'
{"units": {"length": "mm", "E": "kPa"},
 "materials": [{"name": "gel", "id": 1, "E": 15.0, "nu": 0.48}, {"name": "inclusion", "id": 2, "E": 5.0, "nu": 0.48}],
 "cell_material_field": "material_id",
 "fixed": {"z_max": 0.0}}
JSON
for preset in linear-38 convex-c5-2 phased-p4-2; do
  # The face centre is where the pressed face is: 6 mm below the top (z = 90) along the axis.
  cat > "$out/$preset.json" <<JSON
{"preset": "$preset", "centre": [30, 45, 84], "axis": [0, 0, -1], "lateral": [1, 0, 0], "depth_mm": 90, "spacing_mm": 0.2}
JSON
  run deform --mesh "$out/phantom.vtu" --setup "$out/setup.json" --model corotational \
      --probe "$out/$preset.json" --indentation 6 --out "$out/$preset.vtu"
  run slice --mesh "$out/$preset.vtu" --volume "$out/demo/reference_volume.mha" --probe "$out/$preset.json" \
      --probe-background 24 --out "$out/$preset.png" --element-ids "$out/${preset}_ids.mha"
done
echo "phantom_probes: frames in $out (linear-38.png, convex-c5-2.png, phased-p4-2.png)"
