#!/bin/sh
# Installs the Debian packages drilos needs; does nothing when they are all present.
# Idempotent: safe to run before every build. OpenMPI (libopenmpi-dev, openmpi-bin) is optional
# for the product (multi-node sweeps); installed here so CI builds and tests the MPI path.
set -eu
pkgs="g++ cmake ninja-build pkg-config libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
libnlopt-cxx-dev libhdf5-dev libgtest-dev libcli11-dev libtomlplusplus-dev libomp-dev
libopenmpi-dev openmpi-bin"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "install-deps: all packages present"
  exit 0
fi
echo "install-deps: installing$missing"
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
# shellcheck disable=SC2086
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
