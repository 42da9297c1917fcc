#!/usr/bin/env bash
# A real `darwin controller-sim` process and a darwin node in another one:
# the node grasps the fuse and inserts it over TCP; once the controller is
# killed, the node answers connection_lost instead of hanging.
#   controller_process_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
on_exit='kill -TERM ${ctl:-0} 2>/dev/null'
"$darwin" controller-sim --scene fuse_box --seed 5 --port 0 \
  --token-file "$tmp/token" >"$tmp/ctl.log" 2>&1 &
ctl=$!
address=$(listen_address "listening on" "$tmp/ctl.log")
# Generous: under the sanitizers every rendered frame and PMP solve is
# several times slower, and the insert is one request.
run_node() {
  "$darwin" run --deployment config/deployments/controller_cell.ini \
    --darwin.memory.dir="$tmp/memory" --darwin.request-timeout=30s \
    --darwin.vision.source="tcp://$address" \
    --darwin.robot.controller="tcp://$address" \
    --darwin.robot.token-file="$tmp/token"
}
printf 'grasp fuse#1\ninsert fuse#1 stan#1\nquit\n' | run_node >"$tmp/node.log" 2>&1
need "holding" "$tmp/node.log"
need "inserted after" "$tmp/node.log"
kill -TERM $ctl
wait $ctl 2>/dev/null || true
printf '! arm\nquit\n' | run_node >"$tmp/gone.log" 2>&1
need_text "connection_lost: controller $address" "$tmp/gone.log"
echo "ok: a node acted through a controller-sim process and saw it go"
