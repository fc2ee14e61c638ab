#!/bin/sh
# End-to-end checks of drilos-pack. Usage: pack_e2e.sh DRILOS_PACK SOURCE_DIR WORK_DIR CASE
#   ok            ci preset → both files and a summary; same seed → same bytes; other seed → other bytes
#   unknown_key   a mistyped key in [packing] → exit 1, "error:" naming the file and the key, no output
#   mistyped      a string where a number is expected → same
#   bad_value     a negative primary diameter → same
#   no_preset     an unknown preset name → same
set -eu
exe="$1"; src="$2"; work="$3"; case="$4"
rm -rf "$work"; mkdir -p "$work"
ci="$src/data/presets/ci.toml"

die() { echo "FAIL ($case): $*" >&2; exit 1; }

# expect_error PRESET NEEDLE...: exit status 1, every needle in stderr, no output file
expect_error() {
  preset="$1"; shift
  if "$exe" --preset "$preset" --out "$work/out" >"$work/stdout" 2>"$work/stderr"; then
    die "exit status 0, expected 1"
  else
    rc=$?
  fi
  [ "$rc" -eq 1 ] || die "exit status $rc, expected 1"
  grep -q "^error: " "$work/stderr" || die "stderr lacks 'error: ': $(cat "$work/stderr")"
  for needle in "$@"; do
    grep -qF -- "$needle" "$work/stderr" || die "stderr lacks '$needle': $(cat "$work/stderr")"
  done
  [ ! -e "$work/out/packing.h5" ] || die "packing.h5 left behind"
  [ ! -e "$work/out/packing_coated.h5" ] || die "packing_coated.h5 left behind"
  if [ -d "$work/out" ] && [ -n "$(ls -A "$work/out")" ]; then die "files left in out/: $(ls "$work/out")"; fi
  echo "ok ($case): $(cat "$work/stderr")"
}

# with_line TEXT SECTION: the ci preset with TEXT inserted after the SECTION header
with_line() {
  awk -v text="$1" -v sec="$2" '{ print } $0 == sec { print text }' "$ci" > "$work/bad.toml"
}

case "$case" in
  ok)
    "$exe" --preset ci --out "$work/a" > "$work/a.log"
    [ -s "$work/a/packing.h5" ] || die "no packing.h5"
    [ -s "$work/a/packing_coated.h5" ] || die "no packing_coated.h5"
    for needle in "porosity" "aggregates" "bonds" "generation time"; do
      grep -q "$needle" "$work/a.log" || die "summary lacks '$needle'"
    done
    DRILOS_DATA_DIR="$src/data" "$exe" --preset ci --out "$work/b" --threads 1 > /dev/null
    cmp -s "$work/a/packing.h5" "$work/b/packing.h5" || die "same seed, different packing.h5"
    cmp -s "$work/a/packing_coated.h5" "$work/b/packing_coated.h5" || die "same seed, different packing_coated.h5"
    "$exe" --preset "$ci" --out "$work/c" --seed 2 > /dev/null
    if cmp -s "$work/a/packing.h5" "$work/c/packing.h5"; then die "seeds 1 and 2 gave the same file"; fi
    cat "$work/a.log"
    ;;
  unknown_key) with_line "porosty = 0.4" "[packing]"; expect_error "$work/bad.toml" "bad.toml" "packing.porosty" ;;
  mistyped) with_line 'n_sites = "many"' "[packing.fine]"; sed -i '/^n_sites = 42$/d' "$work/bad.toml"
            expect_error "$work/bad.toml" "bad.toml" "packing.fine.n_sites" "an integer" ;;
  bad_value) sed 's/^primary_diameter = 0.25e-3$/primary_diameter = -0.25e-3/' "$ci" > "$work/bad.toml"
             expect_error "$work/bad.toml" "bad.toml" "packing.coarse.primary_diameter" ;;
  no_preset) expect_error "no_such_preset" "no_such_preset" ;;
  *) die "unknown case" ;;
esac
