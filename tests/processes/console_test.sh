#!/usr/bin/env bash
# The remote console between real processes: a node listens
# (darwin.console.port), `darwin console --connect` types a goal and gets
# the same story as the local console; a script with a failed command
# exits 1 naming its line, a line marked '!' may fail; two consoles at
# once; quit ends a session, not the node; SIGINT stops the node.
#   console_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
on_exit='[ -n "${node:-}" ] && kill -TERM "$node" 2>/dev/null'
# (A generous request timeout: on a loaded machine a step slower than the
# shipped 5 s would be run again; this test is about the console.)
# On a port the kernel chooses, read back from the log.
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$tmp/memory" --darwin.memory.initial=fuse_box \
  --darwin.request-timeout=60s \
  --darwin.console.any-port --wait </dev/null >"$tmp/node.log" 2>&1 &
node=$!
address=$(listen_address "remote console on" "$tmp/node.log")
client() { "$darwin" console --connect "$address" --script /dev/stdin; }

# The goal over TCP: the same story, the fuse in the stand.
printf 'asm comf\nscene\nquit\n' | client >"$tmp/goal.log" 2>&1
need "memory:   plan pnp fuse stan, ali fuse stan, int" "$tmp/goal.log"
need "simulator: inserted stan#1" "$tmp/goal.log"
need "observer: asm comf done" "$tmp/goal.log"

# A failed command fails the script and names its line; '!' lines may fail.
set +e
printf 'status\nreach 1 2\n! grasp fuse#9\nping hubs\n' | client >"$tmp/fail.log" 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || { echo "FAIL: exit $rc, not 1"; cat "$tmp/fail.log"; exit 1; }
need "error: 'reach' takes 3 arguments, got 2: reach X Y Z" "$tmp/fail.log"
need "1 command(s) failed (line 2)" "$tmp/fail.log"
need "hubs@cell generation 0" "$tmp/fail.log" # the lines after still ran

# Two consoles at once: one runs a goal, the other asks meanwhile.
printf 'rea stan\n' | client >"$tmp/one.log" 2>&1 &
one=$!
printf 'status\nnames\n' | client >"$tmp/two.log" 2>&1
wait $one
need "observer: rea stan done" "$tmp/one.log"
need "observer: up" "$tmp/two.log"

# Nobody listening: a clear error, exit 1.
set +e
echo status | "$darwin" console --connect 127.0.0.1:1 >"$tmp/none.log" 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || { echo "FAIL: exit $rc with nobody listening"; exit 1; }
need "darwin console: the node at 127.0.0.1:1 refused the connection" "$tmp/none.log"

# The sessions' quit left the node up; SIGINT stops it cleanly.
kill -INT $node
wait $node
node=
need "stopping on signal 2" "$tmp/node.log"
echo "console: $passed passed, 0 failed"
