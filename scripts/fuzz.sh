#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, ASan + UBSan; the fuzz preset) and runs each over its
# seed corpus in tests/fuzz/corpus/<reader>/ for SECONDS seconds (default 60), or for N inputs
# from a fixed seed (--runs N: the same inputs every time, as CI wants).
#   scripts/fuzz.sh [SECONDS | --runs N] [READER...]     e.g. scripts/fuzz.sh 600 vtu metaimage
# New inputs that widen coverage go to build/fuzz/corpus/<reader>/ (the checked-in seeds stay as
# they are); a crash, leak, hang (> 10 s) or an exception other than the readers' InputError and
# IoError stops the run and leaves its input as build/fuzz/artifacts/<reader>/crash-*: turn it into
# a regression test (tests/io/...) and a seed. The executions per target are printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time="${1:-60}")
if [ "${1:-}" = "--runs" ]; then
  limit=(-runs="$2" -seed=1)
  shift 2
else
  shift || true
fi
readers=("$@")
[ ${#readers[@]} -gt 0 ] || readers=(metaimage nifti vtu legacy_vtk gmsh tetgen surface plane probe setup scene)
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
summary=()
for reader in "${readers[@]}"; do
  mkdir -p "build/fuzz/corpus/$reader" "build/fuzz/artifacts/$reader"
  echo "== fuzzing $reader (${limit[*]})"
  log="build/fuzz/$reader.log"
  # -rss_limit_mb: the fuzzers' memory budget is 256 MiB (fuzz_input.hpp); anything far above it is a finding.
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "build/fuzz/tests/fuzz/${reader}_fuzzer" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="build/fuzz/artifacts/$reader/" \
      "build/fuzz/corpus/$reader" "tests/fuzz/corpus/$reader" >"$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $reader FAILED; the input is in build/fuzz/artifacts/$reader/" >&2
    exit 1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  summary+=("$reader $runs")
done
echo "== executions per target"
printf '%s\n' "${summary[@]}"
