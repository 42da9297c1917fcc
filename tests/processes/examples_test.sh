#!/usr/bin/env bash
# Every example runs, in its quick mode (DARWIN_QUICK=1: example 08 trains
# for about a minute), writes only under the build directory, and ends
# with exit 0. Prints each one's run time and last line.
#
#   examples_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$2
cd "$src"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# What the source tree holds outside the build directories, before.
listing() {
  find . -mindepth 1 -maxdepth 1 ! -name 'build*' ! -name .git | sort
}
listing >"$tmp/before"
failed=0
for e in examples/[0-9]*.sh; do
  start=$(date +%s)
  rc=0
  DARWIN_QUICK=1 bash "$e" "$build" >"$tmp/out" 2>&1 || rc=$?
  secs=$(( $(date +%s) - start ))
  last=$(grep -v '^[[:space:]]*$' "$tmp/out" | tail -n 1 || true)
  printf '%-28s exit %d, %3d s: %s\n' "$e" "$rc" "$secs" "$last"
  if [ "$rc" -ne 0 ]; then
    failed=1
    echo "FAIL $e exited $rc; its output:"
    sed 's/^/     /' "$tmp/out" | tail -n 40
  fi
done
listing >"$tmp/after"
if ! diff -u "$tmp/before" "$tmp/after" >"$tmp/diff"; then
  failed=1
  echo "FAIL the examples wrote outside the build directory:"
  grep '^+\./' "$tmp/diff" || true
fi
exit "$failed"
