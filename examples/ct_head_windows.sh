#!/usr/bin/env bash
# A real CT head (Debian's invesalius-examples: 256 x 256 x 108 voxels, 0.96 x 0.96 x 1.5 mm, HU)
# sheared by a prescribed displacement of its top (bottom fixed), shown as an axial slice and a
# coronal reformat in the soft-tissue (W400/L40) and bone (W2500/L480) windows, plus the float
# images in HU.
source "$(dirname "$0")/common.sh"
cranium_ct "$out/cranium.mhd"
run info "$out/cranium.mhd" > "$out/volume_info.json"
# Hexahedra just around the voxel centres (0..244 x 0..244 x 0..160.5 mm).
run mesh --box 248 248 164 --origin -2 -2 -2 --cells 16 16 10 --elements hex --out "$out/box.vtu"
cat > "$out/setup.json" <<'JSON'
{"units": {"length": "mm", "E": "kPa"},
 "materials": [{"name": "head", "id": 0, "E": 20.0, "nu": 0.45}],
 "fixed": {"z_max": 0.0},
 "prescribed": [{"name": "top", "nodes": {"z_min": 160.0}, "u": [12, 0, 0]}]}
JSON
run deform --mesh "$out/box.vtu" --setup "$out/setup.json" --model linear --out "$out/sheared.vtu"
cat > "$out/axial.json" <<'JSON'
{"origin": [0, 0, 90], "u": [1, 0, 0], "v": [0, 1, 0], "spacing": [0.9570312, 0.9570312], "size": [256, 256]}
JSON
cat > "$out/coronal.json" <<'JSON'
{"origin": [0, 122, 170], "u": [1, 0, 0], "v": [0, 0, -1], "spacing": [0.9570312, 0.9570312], "size": [256, 190]}
JSON
for view in axial coronal; do
  common=(--mesh "$out/sheared.vtu" --volume "$out/cranium.mhd" --plane "$out/$view.json" --background -1024)
  run slice "${common[@]}" --out "$out/${view}_soft_tissue.png" --window-preset ct-soft-tissue
  run slice "${common[@]}" --out "$out/${view}_bone.png" --window-preset ct-bone
  run slice "${common[@]}" --out "$out/${view}_hu.mha" --element-ids "$out/${view}_ids.mha"
done
echo "ct_head_windows: images in $out (axial_/coronal_ soft_tissue.png, bone.png, hu.mha)"
