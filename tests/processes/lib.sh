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

# wait_for TEXT FILE: until the fixed TEXT is in FILE (at most 600 looks,
# ~60 s: a bound on tries, not a timing check), else the test ends with
# what FILE says.
wait_for() {
  for _ in $(seq 600); do
    grep -qaF -- "$1" "$2" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "FAIL: '$1' never came into $(basename "$2"):"
  sed 's/^/     /' "$2"
  exit 1
}
# wait_count N TEXT FILE: until the fixed TEXT is on N lines of FILE.
wait_count() {
  for _ in $(seq 600); do
    [ "$(grep -acF -- "$2" "$3" 2>/dev/null)" -ge "$1" ] && return 0
    sleep 0.1
  done
  echo "FAIL: '$2' never on $1 lines of $(basename "$3"):"
  sed 's/^/     /' "$3"
  exit 1
}
# free_ports N: N TCP ports of loopback that nothing listens on, bound at
# once and let go (the kernel's choice, so tests running side by side do
# not meet), for the deployments whose nodes must know each other's
# ports before they start. Servers that tell their port are started on
# port 0 instead (listen_address).
free_ports() {
  python3 - "$1" <<'PY'
import socket, sys
socks = []
for _ in range(int(sys.argv[1])):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    socks.append(s)
print(" ".join(str(s.getsockname()[1]) for s in socks))
PY
}
# with_ports SRC DST PORT...: SRC with its port= lines, in order, set to
# the PORTs.
with_ports() {
  local src=$1 dst=$2
  shift 2
  awk -v ports="$*" 'BEGIN { n = split(ports, p, " ") }
    /^port=/ && k < n { print "port=" p[++k]; next } { print }' "$src" >"$dst"
}
# listen_address TEXT FILE: HOST:PORT from FILE's line with TEXT, where a
# server started on port 0 says where it listens ("... on HOST:PORT ...").
# (Used as address=$(listen_address ...): a failure is said on stderr, and
# the empty answer ends a `set -e` test.)
listen_address() {
  wait_for "$1" "$2" >&2
  local line
  line=$(grep -aF -- "$1" "$2" | head -1)
  line=${line#*"$1"} # what follows TEXT: "HOST:PORT ..."
  echo "$line" | grep -oE '[^ ()]+:[0-9]+' | head -1
}
# run_or_fail WHAT COMMAND...: COMMAND's output goes to $tmp/run.out; a
# non-zero exit ends the test with WHAT and that output.
run_or_fail() {
  local what=$1
  shift
  local rc=0
  "$@" >"$tmp/run.out" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "FAIL: $what: exit $rc:"
    sed 's/^/     /' "$tmp/run.out"
    exit 1
  fi
}
