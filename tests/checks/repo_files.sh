# Sourced by the repository checks (no_external_paths.sh, doc_citations.sh): which files
# they scan and how they report. POSIX sh.

# grep_code ROOT OPTIONS PATTERN: grep (extended regex, with OPTIONS) over the source,
# CMake, preset and script files below ROOT in one call; lines "file:line:…" with paths
# relative to ROOT. Build and output folders and .git are left out.
grep_code() {
  (cd "$1" && find . \( -name .git -o -name 'build' -o -name 'build-*' -o -name out \) -prune -o \
    -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.in' -o -name '*.cmake' \
    -o -name 'CMakeLists.txt' -o -name 'CMakePresets.json' -o -name '*.sh' -o -name '*.toml' \
    -o -path '*/.ci/*' \) -print0 | xargs -0 grep -HE $2 -- "$3" /dev/null | sed 's|^\./||') || true
}

# report ERRORS MESSAGE: the errors on stderr and status 1, or MESSAGE and status 0.
report() {
  if [ -n "$1" ]; then
    printf '%s\n' "$1" >&2
    return 1
  fi
  echo "$2"
}
