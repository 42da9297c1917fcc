# Shared by the process tests (sourced after `cd` to the source tree):
# a scratch directory removed on exit (add cleanup to `on_exit`), and the
# checks, each counted in $passed or ending the test with what it saw.
tmp=$(mktemp -d)
on_exit=""
# shellcheck disable=SC2064
trap 'eval "$on_exit" || true; rm -rf "$tmp"' EXIT
passed=0

# need PATTERN FILE: the regular expression PATTERN matches a line of
# FILE, else say which and show the file.
need() {
  if grep -q -- "$1" "$2"; then
    passed=$((passed + 1))
  else
    echo "FAIL: '$1' not in $(basename "$2"):"
    sed 's/^/     /' "$2"
    exit 1
  fi
}

# need_text TEXT FILE / refuse_text TEXT FILE: the fixed TEXT is (is not)
# in FILE.
need_text() {
  if grep -qF -- "$1" "$2"; then
    passed=$((passed + 1))
  else
    echo "FAIL: '$1' not in $(basename "$2"):"
    sed 's/^/     /' "$2"
    exit 1
  fi
}
refuse_text() {
  if grep -qF -- "$1" "$2"; then
    echo "FAIL: '$1' in $(basename "$2"):"
    sed 's/^/     /' "$2"
    exit 1
  fi
  passed=$((passed + 1))
}
