#!/bin/sh
# Installs dependencies, builds the release preset and runs the main job on the demo preset.
# Usage: sh scripts/demo.sh [preset-name-or-file] [output-dir]
set -eu
cd "$(dirname "$0")/.."
preset="${1:-demo}"
out="${2:-out/$preset}"
sh scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
mkdir -p "$out"
build/release/pipeline/drilos-pack --preset "$preset" --out "$out"
