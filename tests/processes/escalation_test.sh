#!/usr/bin/env bash
# Supervision exercised in a real node process: with darwin.debug.faults a
# service is made to fail as if it threw, it restarts under the same name,
# and a crash loop escalates after the restart-intensity limit; `status`
# shows it and requests to it answer `escalated` at once; the log file
# (--log-file) records each restart and the escalation. Without the
# option the console refuses to inject.
#   escalation_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
# Each `encode` (and `memory`) waits for the service's answer (or its
# escalated error): the next fault finds the restarted generation up (two
# faults in a row could find it still restarting, and the second then had
# no child to fail), and the status after the last sees the escalation.
printf 'fault hubs\nencode asm\nfault hubs\nencode asm\nfault hubs\n! encode asm\nmemory\nstatus\nquit\n' |
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.dir="$tmp/memory" --darwin.debug.faults=true \
    --darwin.max-restarts=2 --darwin.restart-window=60s \
    --log-level warn --log-file "$tmp/node.log" >"$tmp/on.log" 2>&1
cat "$tmp/on.log"
need "asm -> " "$tmp/on.log" # the first restart answers again
need "hubs: ESCALATED, 2 restart(s), last failure: darwin::internal: debug fault injected" "$tmp/on.log"
need "error: darwin::escalated: hubs is out of service" "$tmp/on.log"
need "memory: up, 0 restart(s)" "$tmp/on.log" # the others stay up
# The log holds the restarts and the escalation, and (at warn) not the start.
need "warning hubs restarted as generation 1 after darwin::internal: debug fault" "$tmp/node.log"
need "error   hubs escalated after 2 restart(s)" "$tmp/node.log"
if grep -q "up with" "$tmp/node.log"; then
  echo "FAIL: the start logged at --log-level warn"
  exit 1
fi
passed=$((passed + 1))
printf '! fault hubs\nquit\n' |
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.dir="$tmp/memory" >"$tmp/off.log" 2>&1
need "fault injection is off" "$tmp/off.log"
echo "escalation: $passed passed, 0 failed"
