# Shared by the process tests (sourced after `cd` to the source tree):
# a scratch directory removed on exit (add cleanup to `on_exit`), and the
# checks, each counted in $passed or ending the test with what it saw.
tmp=$(mktemp -d)
on_exit=""
# shellcheck disable=SC2064
trap 'eval "$on_exit" || true; rm -rf "$tmp"' EXIT
passed=0

# found GREP_FLAGS PATTERN FILE: a check that PATTERN is in FILE (the
# flags: -q for a regular expression, -qF for fixed text).
found() {
  if grep "$1" -- "$2" "$3"; then
    passed=$((passed + 1))
  else
    echo "FAIL: '$2' not in $(basename "$3"):"
    sed 's/^/     /' "$3"
    exit 1
  fi
}
# need PATTERN FILE: the regular expression PATTERN matches a line of FILE.
need() { found -q "$1" "$2"; }
# need_text TEXT FILE / refuse_text TEXT FILE: the fixed TEXT is (is not)
# in FILE.
need_text() { found -qF "$1" "$2"; }
refuse_text() {
  if grep -qF -- "$1" "$2"; then
    echo "FAIL: '$1' in $(basename "$2"):"
    sed 's/^/     /' "$2"
    exit 1
  fi
  passed=$((passed + 1))
}
