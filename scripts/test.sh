#!/bin/sh
# Installs dependencies, builds the release preset and runs the whole test suite.
# Usage: sh scripts/test.sh [ctest arguments...]
set -eu
cd "$(dirname "$0")/.."
sh scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
ctest --preset release -j "$(nproc)" "$@"
