#!/usr/bin/env bash
# A real `darwin controller-sim` process and a darwin node in another one:
# the node grasps the fuse and inserts it over TCP; a client that leaves
# in the middle of a trajectory is logged; once the controller is killed,
# the node answers connection_lost instead of hanging.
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
# A client that announces a trajectory of 10 points, sends 3 and goes: the
# controller logs where the arm stopped (from the session's destructor,
# whose log must outlive it: #38 S6).
exec 5<>"/dev/tcp/${address%:*}/${address##*:}"
printf 'hello %s\n' "$(cat "$tmp/token")" >&5
read -r reply <&5
case $reply in *" control") ;; *) echo "FAIL: hello answered '$reply'" && exit 1 ;; esac
printf 'state\n' >&5
read -r state <&5
joints=$(echo "$state" | awk '{ for (i = 3; i < NF; i++) printf " %s", $i }')
printf 'traj 10\n' >&5
read -r reply <&5
for t in 0.1 0.2 0.3; do
  printf 'pts %s%s\n' "$t" "$joints" >&5
  read -r reply <&5
  [ "${reply%% *}" = ok ] || { echo "FAIL: pts answered '$reply'" && exit 1; }
done
exec 5>&- 5<&-
wait_for "connection lost during a trajectory after point 3 of 10" "$tmp/ctl.log"
kill -TERM $ctl
wait $ctl 2>/dev/null || true
printf '! arm\nquit\n' | run_node >"$tmp/gone.log" 2>&1
need_text "connection_lost: controller $address" "$tmp/gone.log"
echo "ok: a node acted through a controller-sim process and saw it go"
