#!/usr/bin/env bash
# The probe app's real window under Xvfb (Mesa's software OpenGL): a scripted path, a screenshot,
# and the check that the window shows exactly the headless frame of the same pose.
#   probe_window_test.sh WARPSLICE_PROBE PROBE_SCREENSHOT_CHECK WORK_DIR
set -euo pipefail
probe=$1 check=$2 work=$3
frames=24
rm -rf "$work" && mkdir -p "$work"
cd "$work"
# No overlays: the panel then shows the grey image itself, what the headless PNG holds.
xvfb-run -a -s "-screen 0 1400x820x24" "$probe" --screenshot window.png --frames $frames --width 1400 --height 820 --overlay none
"$probe" --headless --frames $frames --out headless
"$check" window.png window.json "headless/frame_$(printf %04d $((frames - 1))).png" $frames

# What docs/probe_app.md shows besides: a recorded path replayed headless gives the same frames; the
# scripted path with another frame rate, model, probe and overlay; the window's rates with --live-timing.
"$probe" --headless --trajectory headless/probe_path.csv --out replay
cmp "headless/frame_$(printf %04d $((frames - 1))).png" "replay/frame_$(printf %04d $((frames - 1))).png"
"$probe" --headless --frames 4 --fps 30 --model linear --probe convex-c5-2 --overlay edges --out options
grep -q '"model": "linear"' options/timings.json
png_width() { od -An -tu1 -j16 -N4 "$1" | awk '{print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4}'; }
# The convex probe's fan is wider than the 38 mm linear array's image.
test "$(png_width options/frame_0003.png)" -gt "$(png_width headless/frame_0000.png)"
xvfb-run -a -s "-screen 0 1400x820x24" "$probe" --screenshot live.png --frames 12 --live-timing
grep -q '"interface_frames": 12' live.json
