#!/bin/sh
# Reliability probes of the executables (issue 13). Usage:
#   reliability_e2e.sh BIN_DIR SOURCE_DIR WORK_DIR CASE
# A full disk is a file-size limit (ulimit -f, 512-byte blocks; SIGXFSZ ignored, so a write
# past it fails with EFBIG as on a full disk): no root, no mount needed.
set -u
bin="$1"; src="$2"; work="$3"; case="$4"
rm -rf "$work"; mkdir -p "$work"
data="$src/tests/e2e/data"
ci="$src/data/presets/ci.toml"

die() { echo "FAIL ($case): $*" >&2; exit 1; }
# run_limited BLOCKS CMD...: the command under a file-size limit; its status in $rc
run_limited() {
  blocks="$1"; shift
  ( trap '' XFSZ; ulimit -f "$blocks"; exec "$@" ) >"$work/stdout" 2>"$work/stderr"
  rc=$?
}
# expect_named_error NEEDLE...: exit 1 (not a signal), "error: " with every needle, no HDF5 noise
expect_named_error() {
  [ "$rc" -eq 1 ] || die "exit status $rc, expected 1; stderr: $(cat "$work/stderr")"
  grep -q "^error: " "$work/stderr" || die "stderr lacks 'error: ': $(cat "$work/stderr")"
  for needle in "$@"; do
    grep -qF -- "$needle" "$work/stderr" || die "stderr lacks '$needle': $(cat "$work/stderr")"
  done
  if grep -q "HDF5-DIAG\|filesystem error" "$work/stderr"; then die "raw library errors: $(cat "$work/stderr")"; fi
  if grep -q "\.tmp\.[0-9]" "$work/stderr"; then die "an error names a temporary, not the file: $(cat "$work/stderr")"; fi
}
no_temporaries() {
  left=$(find "$1" -name '*.tmp.*' | head -3)
  [ -z "$left" ] || die "temporaries left behind: $left"
}
# A training CSV: E, σt in the paper's ranges; y_a linear in both, y_c constant
training_csv() {
  awk 'BEGIN { print "x1,x2,y_a,y_b,y_c"; for (i = 0; i < 40; i++) { e = 6e6 + 3e6 * ((i * 7) % 40) / 40; s = 400 + 600 * ((i * 13) % 40) / 40;
        printf "%.6g,%.6g,%.6g,%.6g,0.03\n", e, s, 1e-12 * e + 1e-9 * s, 2e-6 + 1e-9 * s } }' > "$1"
}

case "$case" in
  full_disk_pack)
    # 50 KB: the matrix packing (36 KB) fits, the coated one (92 KB) does not
    run_limited 100 "$bin/drilos-pack" --preset ci --out "$work/out"
    expect_named_error "packing_coated.h5" "disk full"
    [ ! -e "$work/out/packing.h5" ] || die "packing.h5 left without its coated partner"
    [ ! -e "$work/out/packing_coated.h5" ] || die "an incomplete packing_coated.h5 under its final name"
    no_temporaries "$work/out"
    ;;
  full_disk_simulate)
    # The run fails at some pressure step; whatever it left resumes to the complete curve
    run_limited 40 "$bin/drilos-simulate" "$data/fcc_small.txt" --rigid --pc-first 500 --pc-last 12000 --pc-step 500 \
      --out "$work/run" --quiet
    expect_named_error "$work/run" "disk full"
    no_temporaries "$work/run"
    [ ! -e "$work/run/run.h5" ] || die "run.h5 written although the run failed"
    "$bin/drilos-simulate" "$data/fcc_small.txt" --rigid --pc-first 500 --pc-last 12000 --pc-step 500 \
      --out "$work/run" --quiet --resume 2>"$work/resume.err" || die "resume after the full disk failed: $(cat "$work/resume.err")"
    [ "$(wc -l < "$work/run/curve.csv")" -eq 25 ] || die "resumed curve has $(wc -l < "$work/run/curve.csv") lines, expected 25"
    ;;
  full_disk_train)
    training_csv "$work/train.csv"
    run_limited 16 "$bin/drilos-train" "$work/train.csv" --inputs x1,x2 --outputs y_a,y_b --n-trees 50 \
      -o "$work/out/forest.h5" --report "$work/out/report.json" --quiet
    expect_named_error "forest.h5"
    [ ! -e "$work/out/forest.h5" ] || die "forest.h5 under its final name"
    [ ! -e "$work/out/report.json" ] || die "report.json without a forest"
    no_temporaries "$work/out"
    ;;
  full_disk_run)
    # drilos run: the pack stage fails cleanly, and a later run does not skip it
    run_limited 100 "$bin/drilos" run --preset ci --out "$work/out" --only pack --quiet
    expect_named_error "disk full"
    [ ! -e "$work/out/packing_coated.h5" ] || die "an incomplete packing_coated.h5 under its final name"
    no_temporaries "$work/out"
    ;;
  only_pack)
    # --only pack runs the pack stage alone: the later stages' inputs are not asked for
    "$bin/drilos" run --preset ci --out "$work/out" --only pack --quiet >"$work/stdout" 2>"$work/stderr" \
      || die "--only pack failed: $(cat "$work/stderr")"
    [ -s "$work/out/packing_coated.h5" ] || die "no packing_coated.h5"
    [ ! -e "$work/out/matrix" ] || die "a later stage ran"
    ;;
  pc_flags_merge_key_by_key)
    # ci.toml: pc_first = 500, pc_last = 6000, pc_step = 500 (and the other stages' sections)
    "$bin/drilos-simulate" "$data/fcc_small.txt" --config "$ci" --rigid --pc-step 1000 --out "$work/a" --quiet \
      2>"$work/a.err" || die "--config ci.toml --pc-step: $(cat "$work/a.err")"
    got=$(awk -F, 'NR > 1 { printf "%s%g", (NR > 2 ? " " : ""), $1 }' "$work/a/curve.csv")
    [ "$got" = "500 1500 2500 3500 4500 5500" ] || die "--pc-step 1000 ran pc = $got, expected 500 1500 … 5500"
    # --preset is the same option as --config (as in drilos run and drilos-pack)
    "$bin/drilos-simulate" "$data/fcc_small.txt" --preset ci --rigid --pc-last 2000 --out "$work/b" --quiet \
      2>"$work/b.err" || die "--preset ci --pc-last: $(cat "$work/b.err")"
    got=$(awk -F, 'NR > 1 { printf "%s%g", (NR > 2 ? " " : ""), $1 }' "$work/b/curve.csv")
    [ "$got" = "500 1000 1500 2000" ] || die "--pc-last 2000 ran pc = $got, expected 500 1000 1500 2000"
    ;;
  pc_steps_error_names_file)
    printf '[drainage]\npc_steps = [100.0, 300.0, 200.0]\n' > "$work/bad_pc.toml"
    "$bin/drilos-simulate" "$data/fcc_small.txt" --config "$work/bad_pc.toml" --rigid --out "$work/r" >"$work/stdout" 2>"$work/stderr"
    rc=$?
    expect_named_error "bad_pc.toml" "pc_steps"
    ;;
  early_validation_empirical)
    sed 's|^\[pipeline\]$|[pipeline]\nempirical = "/nonexistent.csv"|' "$ci" > "$work/bad.toml"
    "$bin/drilos" run --preset "$work/bad.toml" --out "$work/out" --quiet >"$work/stdout" 2>"$work/stderr"
    rc=$?
    expect_named_error "/nonexistent.csv"
    [ ! -e "$work/out/packing.h5" ] || die "the pack stage ran before the empirical file was checked"
    ;;
  early_validation_treatment)
    sed 's|^\[pipeline\]$|[pipeline]\ncoated_treatment = "coatd"|' "$ci" > "$work/bad.toml"
    "$bin/drilos" run --preset "$work/bad.toml" --out "$work/out" --quiet >"$work/stdout" 2>"$work/stderr"
    rc=$?
    expect_named_error "coatd"
    [ ! -e "$work/out/packing.h5" ] || die "the pack stage ran before the treatment was checked"
    ;;
  millimetre_packing)
    # fcc_small in mm-like units (× 1000: radii ~0.1 m, box ~0.6 m) with the section on
    awk '/^#/ { next } { printf "%.9g %.9g %.9g %.9g\n", $1 * 1000, $2 * 1000, $3 * 1000, $4 * 1000 }' \
      "$data/fcc_small.txt" > "$work/mm.txt"
    "$bin/drilos-simulate" "$work/mm.txt" --pc-list 500,1000 --max-steps 100 --out "$work/r" --quiet >"$work/stdout" 2>"$work/stderr"
    rc=$?
    expect_named_error "mm.txt" "section observable" "section_pixel"
    grep -q "^warning: .*mm.txt: particle radii .* SI metres" "$work/stderr" || die "no scale warning: $(cat "$work/stderr")"
    ;;
  duplicate_sphere)
    { cat "$data/fcc_small.txt"; tail -n 1 "$data/fcc_small.txt"; } > "$work/dup.txt"
    "$bin/drilos-simulate" "$work/dup.txt" --rigid --pc-list 500 --out "$work/r" >"$work/stdout" 2>"$work/stderr"
    rc=$?
    expect_named_error "dup.txt" "the same centre"
    ;;
  bad_numbers_refused)
    "$bin/drilos" run --preset ci --jobs -1 --out "$work/a" >"$work/stdout" 2>"$work/stderr"; rc=$?
    [ "$rc" -eq 1 ] || die "--jobs -1: exit status $rc, expected 1"
    grep -q "jobs" "$work/stderr" || die "no message naming --jobs: $(cat "$work/stderr")"
    "$bin/drilos-pack" --preset ci --seed 1e20 --out "$work/b" >"$work/stdout" 2>"$work/stderr"; rc=$?
    [ "$rc" -eq 1 ] || die "--seed 1e20: exit status $rc, expected 1"
    grep -q "1e20" "$work/stderr" || die "no message naming the seed: $(cat "$work/stderr")"
    [ ! -e "$work/b/packing.h5" ] || die "a packing was made with seed 1e20"
    ;;
  filesystem_error_named)
    : > "$work/a_file"
    "$bin/drilos" run --preset ci --out "$work/a_file/out" --quiet >"$work/stdout" 2>"$work/stderr"; rc=$?
    expect_named_error "$work/a_file"
    ;;
  constant_output_warned)
    training_csv "$work/train.csv"
    "$bin/drilos-train" "$work/train.csv" --inputs x1,x2 --outputs y_a,y_c --n-trees 20 -o "$work/forest.h5" --quiet \
      >"$work/stdout" 2>"$work/stderr" || die "training failed: $(cat "$work/stderr")"
    grep -q "^warning: .*'y_c'.*constant" "$work/stderr" || die "no warning for the constant output y_c: $(cat "$work/stderr")"
    if grep -q "'y_a'" "$work/stderr"; then die "warning for the varying output y_a"; fi
    ;;
  calibration_bounds_outside_training)
    training_csv "$work/train.csv"
    "$bin/drilos-train" "$work/train.csv" --inputs x1,x2 --outputs y_a,y_b,y_c --n-trees 20 -o "$work/forest.h5" --quiet \
      2>"$work/train.err" || die "training failed: $(cat "$work/train.err")"
    "$bin/drilos-calibrate" --forest "$work/forest.h5" --empirical "$src/data/empirical_table2.csv" --source empirical \
      --treatment matrix --bound x1=6e7:9e8:log --bound x2=400:1000 --outputs y_a,y_b,y_c -o "$work/cal.toml" \
      --global-evals 60 --local-evals 30 --restarts 0 >"$work/stdout" 2>"$work/stderr" || die "calibration failed: $(cat "$work/stderr")"
    grep -q "^warning: .*x1.*outside.*training" "$work/stderr" || die "no warning for bound x1: $(cat "$work/stderr")"
    if grep -q "^warning: .*bound 'x2'" "$work/stderr"; then die "warning for x2, inside the training range"; fi
    ;;
  *) die "unknown case" ;;
esac
echo "ok ($case)"
