#!/usr/bin/env bash
# A real T1 MR head (mricron-data's ch2: 181 x 217 x 181, 1 mm, LPS after the NIfTI sform) pressed
# on its left side by a 60 mm flat probe, then cut by an oblique plane: a plain slice, a 12 mm
# maximum intensity projection slab and a mean slab, all through the same deformation, with the
# volume's 1-99 % percentile window.
source "$(dirname "$0")/common.sh"
volume=/usr/share/mricron/templates/ch2.nii.gz
[ -f "$volume" ] || "$root/scripts/setup.sh"
run info "$volume" > "$out/volume_info.json"
# A box of linear tets just around the voxel centres (x -90..90, y -91..125, z -71..109).
run mesh --box 184 220 184 --origin -92 -93 -73 --cells 16 20 16 --elements tet --out "$out/box.vtu"
cat > "$out/setup.json" <<'JSON'
{"units": {"length": "mm", "E": "kPa"},
 "materials": [{"name": "head", "id": 0, "E": 10.0, "nu": 0.45}],
 "fixed": {"x_max": -80.0},
 "probe": {"centre": [92, 17, 20], "axis": [-1, 0, 0], "lateral": [0, 1, 0],
           "half_length": 30, "half_width": 30, "depth": 14}}
JSON
run deform --mesh "$out/box.vtu" --setup "$out/setup.json" --model corotational --out "$out/pressed.vtu"
# An oblique near-axial plane through the head's centre, tilted 20 degrees about x.
cat > "$out/plane.json" <<'JSON'
{"origin": [-94.8, -85.99, -18.49], "u": [1, 0, 0], "v": [0, 0.9396926207859084, 0.3420201433256687],
 "spacing": [0.8, 0.8], "size": [238, 275]}
JSON
common=(--mesh "$out/pressed.vtu" --volume "$volume" --plane "$out/plane.json" --window-preset mr --interp cubic)
run slice "${common[@]}" --out "$out/slice.png"
run slice "${common[@]}" --out "$out/mip12mm.png" --slab-mm 12 --slab-mode max
run slice "${common[@]}" --out "$out/mean12mm.png" --slab-mm 12 --slab-mode mean
# Float output keeps the MR intensities; only PNG is windowed.
run slice --mesh "$out/pressed.vtu" --volume "$volume" --plane "$out/plane.json" --interp cubic \
    --out "$out/mip12mm.mha" --slab-mm 12 --slab-mode max
echo "mr_head_slab_mip: images in $out (slice.png, mip12mm.png, mean12mm.png, mip12mm.mha)"
