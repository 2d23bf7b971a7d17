#!/usr/bin/env bash
# warpslice-probe's usage errors: exit status 2, one stderr line in warpslice's error format
# naming the option and what is wrong, and nothing written. Bad input (a missing scene) is 1.
#   probe_usage_test.sh WARPSLICE_PROBE WORK_DIR
set -uo pipefail
probe=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
failures=0
expect() {  # STATUS NEEDLE ARGS...
  local status=$1 needle=$2
  shift 2
  "$probe" "$@" >stdout.txt 2>stderr.txt
  local got=$? lines
  lines=$(wc -l <stderr.txt)
  local last
  last=$(tail -n 1 stderr.txt)
  local suffix=""
  [ "$status" = 2 ] && suffix=" (see warpslice-probe --help)"
  if [ "$got" != "$status" ] || [ "$lines" != 1 ] || [[ "$last" != "warpslice-probe: error: "* ]] ||
     [[ "$last" != *"$needle"* ]] || [[ "$last" != *"$suffix" ]]; then
    echo "FAIL: warpslice-probe $* -> status $got (want $status), $lines stderr line(s): $(cat stderr.txt)"
    failures=$((failures + 1))
  fi
  rm -f stdout.txt stderr.txt
  if [ -n "$(ls -A)" ]; then
    echo "FAIL: warpslice-probe $* left files: $(ls -A)"
    failures=$((failures + 1))
    rm -rf ./*
  fi
}
expect 2 '--frames: must be an integer from 1 to 100000; got "-3"' --headless --frames -3
expect 2 '--frames: must be an integer from 1 to 100000; got "2.5"' --headless --frames 2.5
expect 2 '--fps: must be a finite number > 0; got "0"' --headless --fps 0
expect 2 '--fps: must be a finite number > 0; got "nan"' --headless --fps nan
expect 2 '--model: must be one of none, condensed-linear, linear, corotational, mass-spring; got "fem"' --headless --model fem
expect 2 '--modality: must be one of bmode, slice; got "ct"' --headless --modality ct
expect 2 '--overlay: must be one of ids, edges, inverted, none; got "all"' --headless --overlay all
expect 2 '--width: must be an integer from 320 to 8192; got "1e3"' --width 1e3
expect 2 'not expected: --bogus' --bogus
expect 2 '--trajectory needs --headless' --trajectory path.csv
expect 2 '--probe: must be one of' --headless --probe "$(printf 'x\033[2J')"
expect 1 'missing_scene.json' --headless --scene missing_scene.json --out frames
if grep -q $'\033' <("$probe" --headless --probe "$(printf 'x\033[2J')" 2>&1); then
  echo "FAIL: an escape byte reached the terminal"
  failures=$((failures + 1))
fi
[ "$failures" = 0 ] && echo "probe usage: all cases pass"
exit "$failures"
