#!/bin/sh
# Installs dependencies, builds the release preset and runs the whole test suite.
# Usage: sh scripts/test.sh [ctest arguments...]
set -eu
cd "$(dirname "$0")/.."
sh scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
# Idle OpenMP threads sleep instead of spinning: with the tests run in parallel on a
# small machine, spinning threads of one test steal the cores of the others (2-thread DEM
# tests ran up to 50x slower on a busy 2-core box). Results do not depend on it.
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
ctest --preset release -j "$(nproc)" "$@"
