#!/bin/sh
# Installs dependencies, builds the release preset and runs the whole two-stage pipeline
# (pack → sweep → train → calibrate → re-simulate, for the matrix then the coated sample,
# then the report) on the demo preset. Rerunning resumes where it stopped.
# Usage: sh scripts/demo.sh [preset-name-or-file] [output-dir]
set -eu
cd "$(dirname "$0")/.."
preset="${1:-demo}"
out="${2:-out/$preset}"
sh scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
mkdir -p "$out"
build/release/pipeline/drilos run --preset "$preset" --out "$out"
echo "report: $out/report.md"
