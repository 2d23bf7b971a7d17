#!/usr/bin/env bash
# Installs the Debian packages warpslice builds with, if any is missing (sudo when not root).
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libfmt-dev libopenexr-dev libpng-dev zlib1g-dev libnifti2-dev
  libtinyxml2-dev nlohmann-json3-dev libcli11-dev libtet1.5-dev mricron-data
  libsuitesparse-dev libopenblas-dev libopenmesh-dev libgdcm-dev
  libgtest-dev libbenchmark-dev
  # the Python module and its tests, for Debian's /usr/bin/python3; batch sweeps on Dask
  python3-dev pybind11-dev python3-numpy python3-pytest python3-distributed python3-dask python3-zarr
  python3-matplotlib
  # warpslice-probe's window, and its screenshot test under Xvfb with Mesa's software OpenGL
  libglfw3-dev libgl-dev libimgui-dev libstb-dev xvfb xauth libgl1-mesa-dri
  # the libFuzzer targets (scripts/fuzz.sh): clang 14 and its sanitizer and fuzzer runtimes
  clang-14 libclang-rt-14-dev
  # the ThreadSanitizer build (the thread-sanitize preset): clang's OpenMP runtime and its Archer tool
  libomp-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all build dependencies are installed"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
