#!/bin/sh
# Fails if a source, CMake, preset or script file of the repository refers to a directory
# outside it: a parent-directory "shared" folder or any "shared" directory path (the project
# material that sits beside a working copy, but not beside a fresh clone). Test data lives in
# tests/data instead.
#
# Usage: sh tests/checks/no_external_paths.sh <repository root>
#        sh tests/checks/no_external_paths.sh --self-test
# Exit 0 when clean; 1 with one "error: <file>:<line>: ..." line per hit.
set -eu
. "$(dirname "$0")/repo_files.sh"

# Written with a bracket so that this file does not match itself.
pattern='(\.\./shared|(^|[^A-Za-z0-9_])shared[/])'

scan() {
  hits=$(grep_code "$1" -n "$pattern" |
    sed "s|^\([^:]*\):\([0-9]*\):\(.*\)|error: \1:\2: found '\3', expected no path outside the repository (copy the data into tests/data)|")
  report "$hits" "no references outside the repository under $1"
}

if [ "${1:-}" = "--self-test" ]; then
  # The check must catch a planted reference and pass a clean tree.
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/src"
  printf '%s\n' '// clean: std::shared_ptr, shared by two pores' > "$tmp/src/ok.cpp"
  scan "$tmp" >/dev/null || { echo "self-test: clean tree flagged" >&2; exit 1; }
  printf '%s\n' 'set(D ${PROJECT_SOURCE_DIR}/../share''d)' > "$tmp/src/CMakeLists.txt"
  if scan "$tmp" 2>/dev/null; then echo "self-test: parent-directory reference not caught" >&2; exit 1; fi
  rm "$tmp/src/CMakeLists.txt"
  printf '%s\n' '# see /work/share''d/data/rf' > "$tmp/src/run.sh"
  if scan "$tmp" 2>/dev/null; then echo "self-test: absolute reference not caught" >&2; exit 1; fi
  echo "self-test ok"
  exit 0
fi

[ $# -eq 1 ] || { echo "usage: $0 <repository root> | --self-test" >&2; exit 2; }
scan "$1" || exit 1
