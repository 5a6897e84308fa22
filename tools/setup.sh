#!/usr/bin/env bash
# Install Scree's Debian build dependencies (when missing) and build it in build/.
# Usage: tools/setup.sh            (as root, or with sudo available for apt-get)
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="cmake g++ make pkg-config liblua5.4-dev libeigen3-dev libhdf5-dev hdf5-tools catch2 python3 libosmesa6-dev libpng-dev gnuplot-nox clang-format"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCREE_WERROR=ON > build-config.log 2>&1 || { cat build-config.log; exit 1; }
cmake --build build -j2
