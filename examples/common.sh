# Shared by the example scripts: build warpslice if needed, and give each example a folder.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
warpslice="$root/build/release/apps/warpslice/warpslice"
if [ ! -x "$warpslice" ]; then
  "$root/scripts/setup.sh"
  cmake --preset release -S "$root" >/dev/null
  cmake --build --preset release --target warpslice_cli
fi
here="$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)"
out="${EXAMPLES_OUT:-$root/examples_out}/$(basename "${BASH_SOURCE[1]}" .sh)"
mkdir -p "$out"
run() { echo "+ warpslice $*" >&2; "$warpslice" "$@"; }
# The CT head of Debian's invesalius-examples as a MetaImage in HU (installed if missing).
cranium_ct() {
  local project=/usr/share/doc/invesalius-examples/examples/Cranium.inv3
  if [ ! -f "$project" ]; then
    local sudo=""; [ "$(id -u)" -eq 0 ] || sudo=sudo
    $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends invesalius-examples
  fi
  /usr/bin/python3 "$root/examples/inv3_to_mhd.py" "$project" "$1"
}
