#!/usr/bin/env bash
# Install Scree's Debian build dependencies (when missing) and build it in build/.
# Usage: tools/setup.sh            (as root, or with sudo available for apt-get)
#        tools/setup.sh --fuzz     also clang with libFuzzer and its OpenMP runtime (fuzz/run.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="cmake g++ make pkg-config liblua5.4-dev libeigen3-dev libhdf5-dev hdf5-tools catch2 python3 libosmesa6-dev libpng-dev gnuplot-nox clang-format parallel"
[ "${1:-}" != --fuzz ] || PKGS="$PKGS clang libclang-rt-dev libomp-dev"
# the tests that open a run with ParaView (pvpython) and with h5py and matplotlib (ctest paraview,
# hdf5_recipe), installed without their recommends: about 206 MB to download, 1.1 GB on disk
VIEW_PKGS="python3-paraview python3-h5py python3-matplotlib"
absent() {
  local out=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || out="$out $p"
  done
  echo "$out"
}
missing=$(absent $PKGS)
missing_view=$(absent $VIEW_PKGS)
if [ -n "$missing$missing_view" ]; then
  echo "setup: installing$missing$missing_view"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  [ -z "$missing" ] || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
  [ -z "$missing_view" ] || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing_view
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCREE_WERROR=ON > build-config.log 2>&1 || { cat build-config.log; exit 1; }
cmake --build build -j2
