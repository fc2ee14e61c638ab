#!/bin/sh
# Checks a pipeline report: calibrated values (at mean, ±se, mean) inside the sweep ranges
# of the paper (§2.6), and a numeric test R² for each output a, b, c of each stage.
# Usage: sh check_report.sh OUT_DIR   (prints "report ok" on success)
set -eu
md="$1/report.md"
test -s "$md" || { echo "no $md"; exit 1; }
test -s "$1/report.json" || { echo "no report.json"; exit 1; }
# The re-simulations at the mean ± se parameters, and the count of values within se
for s in matrix coated; do
  grep -q '^\[plus_se\]' "$1/$s/resim.toml" && grep -q '^\[minus_se\]' "$1/$s/resim.toml" ||
    { echo "no [plus_se]/[minus_se] runs in $1/$s/resim.toml"; exit 1; }
done
grep -Eq '^\*\*Re-simulated values within the empirical mean ± se: [0-6] of 6\*\*' "$md" ||
  { echo "no count of re-simulated values within se in $md"; exit 1; }
awk -F'|' '
  function inside(v, lo, hi) { return v + 0 >= lo && v + 0 <= hi }
  function trim(s) { gsub(/^ +| +$/, "", s); return s }
  /^## Stage/ { stage = $0 }
  {
    name = trim($2)
    lo = 0; hi = 0
    if (name == "matrix_young_Pa") { lo = 6e6; hi = 9e6 }
    if (name == "matrix_bond_strength_Pa") { lo = 400; hi = 1000 }
    if (name == "coating_young_Pa") { lo = 6e6; hi = 22e6 }
    if (name == "coating_bond_strength_Pa") { lo = 2e5; hi = 1e14 }
    if (hi > 0) {
      n_par++
      for (k = 3; k <= 6; k++) if (!inside(trim($k), lo, hi)) { print "out of range: " name " " $k; bad = 1 }
    }
    if ((name == "a" || name == "b" || name == "c") && trim($3) ~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) n_r2++
  }
  END {
    if (n_par != 4) { print "calibrated parameter rows: " n_par ", expected 4"; bad = 1 }
    if (n_r2 != 6) { print "R² rows: " n_r2 ", expected 6"; bad = 1 }
    if (bad) exit 1
    print "report ok"
  }' "$md"
