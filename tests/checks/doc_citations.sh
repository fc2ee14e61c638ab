#!/bin/sh
# Every documentation citation in the code resolves.
#
# Scans the source, CMake, preset and script files of a repository tree for
#   - citations of a page under docs/ ("docs/physics.md §5", "docs/formats.md §1.1",
#     "docs/physics.md §4–6"): the page must exist, and each cited section number must be a
#     heading of it ("## 5. …", "### 1.1 …");
#   - other paths into the repository to .md files ("tests/data/rf/README.md"): the file must exist;
#   - the names of pages that no longer exist (the design notes' physics page with a
#     section sign, the module manuals README.<module>.md, "README.md §"): always an error;
# and checks that the links between the pages (README.md, docs/*.md) point at existing
# files.
#
# Usage: sh tests/checks/doc_citations.sh <repository root>
#        sh tests/checks/doc_citations.sh --self-test
# Exit 0 when everything resolves; 1 with one "error: <file>:<line>: ..." line per problem.
set -eu
export LC_ALL=C
. "$(dirname "$0")/repo_files.sh"

# Files whose stale citations are being fixed elsewhere (the lead rewrites them on main):
# the old page names are tolerated there, the docs/ citations still checked. Remove a line
# once its file cites docs/.
pending='core/src/coupling/drainage_run.cpp
core/include/drilos/core/drainage_run.hpp
core/src/coupling/observe.hpp
core/src/coupling/observe.cpp
core/src/coupling/observables_surface.cpp
core/src/coupling/run_file.cpp
core/src/coupling/run_file.hpp
core/src/coupling/simulation_settings.cpp
core/src/drainage/invasion.cpp
core/include/drilos/core/drainage.hpp'

# Stale page names.
stale='(PHYSICS(\.md)? ?§|README\.[a-z]+\.md|README(\.md)? ?§)'
docref='docs/[A-Za-z0-9_.-]+\.md( ?§ ?([0-9]+(\.[0-9]+)*(–[0-9]+(\.[0-9]+)*)?|[A-Za-z][A-Za-z0-9_ -]*[A-Za-z0-9]))?'
mdpath='[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)+\.md'

# cite ROOT PATTERN: "file:line:match" per citation in the code; this file (which plants
# bad citations for its self-test) left out.
cite() {
  grep_code "$1" -no "$2" | grep -v "^tests/checks/doc_citations\\.sh:" || true
}

# section_named PAGE NAME: a heading that contains NAME (any case)
section_named() {
  grep -E '^#+ ' "$1" | grep -qiF -- "$2"
}

# section_exists PAGE NUMBER: a heading "#… NUMBER. title" or "#… NUMBER title"
section_exists() {
  num=$(printf '%s' "$2" | sed 's/\./\\./g')
  grep -Eq "^#+ ${num}\.? " "$1"
}

scan() {
  root=$1
  errors=$(
    cite "$root" "$stale" | while IFS=: read -r rel line hit; do
      printf '%s\n' "$pending" | grep -qx "$rel" && continue
      echo "error: $rel:$line: found '$hit', expected a citation of a page under docs/"
    done
    cite "$root" "$docref" | while IFS=: read -r rel line hit; do
      page=${hit%%.md*}.md
      if [ ! -f "$root/$page" ]; then
        echo "error: $rel:$line: found '$hit', expected an existing page ($page is missing)"
        continue
      fi
      case $hit in *§*) ;; *) continue ;; esac
      sec=$(printf '%s' "${hit#*§}" | sed 's/^ //')
      case $sec in
        [0-9]*)
          for s in $(printf '%s' "$sec" | sed 's/–/ /'); do
            section_exists "$root/$page" "$s" ||
              echo "error: $rel:$line: found '$hit', expected a section $s in $page"
          done ;;
        *)
          section_named "$root/$page" "$sec" ||
            echo "error: $rel:$line: found '$hit', expected a heading with '$sec' in $page" ;;
      esac
    done
    cite "$root" "$mdpath" | while IFS=: read -r rel line hit; do
      case $hit in docs/*) continue ;; esac
      # Only paths into the repository (output paths such as out/report.md are not files here)
      [ -d "$root/${hit%%/*}" ] || continue
      [ -f "$root/$hit" ] ||
        echo "error: $rel:$line: found '$hit', expected an existing file"
    done
    for page in "$root"/README.md "$root"/docs/*.md; do
      [ -f "$page" ] || continue
      dir=$(dirname "$page")
      grep -noE '\]\([A-Za-z0-9_./-]+\.md' "$page" | while IFS=: read -r line hit; do
        target=${hit#](}
        [ -f "$dir/$target" ] ||
          echo "error: ${page#"$root"/}:$line: found link '$target', expected an existing page"
      done
    done
  )
  report "$errors" "every documentation citation under $root resolves"
}

if [ "${1:-}" = "--self-test" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/docs" "$tmp/src"
  printf '# P\n\n## 4. Drainage\n\n## 5. Forces\n\n### 5.1 Pressure\n\n## 6. Records\n' > "$tmp/docs/physics.md"
  printf '# R\n\nSee [physics](docs/physics.md).\n' > "$tmp/README.md"
  printf '%s\n' '// ok: docs/physics.md §5, docs/physics.md §5.1, docs/physics.md §4–6, docs/physics.md' \
    '// named: (docs/physics.md § pressure), docs/physics.md § drainage. More' \
    > "$tmp/src/ok.cpp"
  scan "$tmp" >/dev/null || { echo "self-test: a resolving tree was flagged" >&2; exit 1; }
  expect_failure() {
    if scan "$tmp" 2>/dev/null; then echo "self-test: $1 not caught" >&2; exit 1; fi
    rm -f "$tmp/src/bad.cpp"
  }
  printf '%s\n' '// docs/physics.md §7' > "$tmp/src/bad.cpp"
  expect_failure "a missing section"
  printf '%s\n' '// docs/physics.md §4–8' > "$tmp/src/bad.cpp"
  expect_failure "a missing end of a section range"
  printf '%s\n' '// (docs/physics.md § equilibrium)' > "$tmp/src/bad.cpp"
  expect_failure "a missing named section"
  printf '%s\n' '// docs/nowhere.md' > "$tmp/src/bad.cpp"
  expect_failure "a missing page"
  printf '%s\n' '// PHYSI''CS §2' > "$tmp/src/bad.cpp"
  expect_failure "a stale physics citation"
  printf '%s\n' '// layout in README.m''l.md' > "$tmp/src/bad.cpp"
  expect_failure "a stale module manual"
  printf '%s\n' '// src/none/README.md' > "$tmp/src/bad.cpp"
  expect_failure "a missing repository file"
  printf '# P\n\n[x](missing.md)\n' > "$tmp/docs/other.md"
  if scan "$tmp" 2>/dev/null; then echo "self-test: a broken page link not caught" >&2; exit 1; fi
  echo "self-test ok"
  exit 0
fi

[ $# -eq 1 ] || { echo "usage: $0 <repository root> | --self-test" >&2; exit 2; }
scan "$1" || exit 1
