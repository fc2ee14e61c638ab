#!/bin/sh
# The sand-box boundary-condition study (docs/boundary-study.md): the demo matrix packing at
# the paper's micro parameters (E 6.7 MPa, σt 870 Pa), 250 Pa steps to 10 kPa, under
#   (i)   rigid side walls, air at the top            (the paper's / YADE's oedometer)
#   (ii)  rigid side walls, air at the top and sides
#   (iii) membrane sides (unconfined), air at the top  (the PTFE-taped cube)
#   (iv)  membrane sides, air at the top and sides     (an untaped cube in the air)
# each with pendular bridges on and off; prints a, b, c, x*, final Sw and cracks per case.
# Usage: sh scripts/study-boundaries.sh [outdir] [extra drilos-simulate options...]
set -eu
cd "$(dirname "$0")/.."
out="${1:-out/study-boundaries}"
[ $# -gt 0 ] && shift
bin="${DRILOS_BIN:-build/release/pipeline}"
mkdir -p "$out"
[ -f "$out/packing.h5" ] || "$bin/drilos-pack" --preset demo --out "$out"
sides="zmax,xmin,xmax,ymin,ymax"
run() {  # name air-faces lateral [more drilos-simulate options...]
  name=$1 air=$2 lateral=$3
  shift 3
  dir="$out/$name"
  [ -f "$dir/macro.toml" ] && return 0
  "$bin/drilos-simulate" "$out/packing.h5" --young 6.7e6 --bond-strength 870 \
    --pc-first 250 --pc-last 10000 --pc-step 250 --max-steps 5000 \
    --no-permeability --no-tortuosity --no-section --quiet \
    --air-faces "$air" --lateral "$lateral" --out "$dir" "$@"
}
for b in bridges no-bridges; do
  if [ "$b" = bridges ]; then
    set -- "$@"
  else
    set -- "$@" --no-bridges
  fi
  run "i-oedometer-top-$b" zmax fixed "$@"
  run "ii-oedometer-sides-$b" "$sides" fixed "$@"
  run "iii-membrane-top-$b" zmax membrane "$@"
  run "iv-membrane-sides-$b" "$sides" membrane "$@"
done
printf '%-32s %12s %12s %10s %9s %8s %7s\n' case "a [1/Pa]" "b [1/Pa]" "c [-]" "x* [Pa]" "Sw end" cracks
for m in "$out"/*/macro.toml; do
  name=$(basename "$(dirname "$m")")
  val() { sed -n "s/^$1 = \([^ ]*\).*/\1/p" "$m"; }
  printf '%-32s %12s %12s %10s %9s %8s %7s\n' "$name" "$(val a)" "$(val b)" "$(val c)" "$(val x_star)" \
    "$(val final_saturation)" "$(val cracks)"
done
