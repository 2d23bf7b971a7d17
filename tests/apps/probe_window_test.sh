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
