#!/bin/sh
# Installs the build tree into a temporary prefix, then configures, builds and runs a tiny
# consumer project (tests/install/consumer) that finds drilos with find_package(drilos) and
# links every exported target. Also runs two installed executables.
#
# Usage: sh install_consumer.sh <build dir> <consumer source dir> <C++ compiler> [launcher]
set -eu
build=$1
consumer=$2
cxx=$3
launcher=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
for f in bin/drilos bin/drilos-pack bin/drilos-simulate bin/drilos-sweep bin/drilos-train \
         bin/drilos-experiment bin/drilos-calibrate bin/drilos-report \
         include/drilos/version.hpp include/drilos/core/dem.hpp include/drilos/ml/forest.hpp \
         include/drilos/calib/inversion.hpp include/drilos/pipeline/stages.hpp \
         include/drilos/base/error.hpp share/drilos/data/presets/ci.toml \
         lib/cmake/drilos/drilosConfig.cmake; do
  test -e "$tmp/prefix/$f" || { echo "error: $tmp/prefix: $f: found nothing, expected an installed file"; exit 1; }
done
cmake -S "$consumer" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" >"$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
DRILOS_DATA_DIR="$tmp/prefix/share/drilos/data" "$tmp/build/consumer"
"$tmp/prefix/bin/drilos-train" --help >/dev/null
"$tmp/prefix/bin/drilos" --help >/dev/null
echo "installed tree usable"
