#!/usr/bin/env bash
# What the live view costs a goal: `asm comf` on one node with the view
# off, with the view on and a protocol client attached (every topic read,
# nothing drawn: tests/web/fox_listen.mjs), and with the view on and a
# browser attached (headless Chromium showing the page, software WebGL:
# tests/web/view_page.mjs), side by side: ROUNDS rounds (5), each runs the
# three in turn on a fresh memory. Per run: the goal's wall time, from the
# console's line to its end (`darwin console --connect`, to the ms). Prints the medians, their ratios, and the frames the
# page drew a second while the goals ran (it draws when the cell changed).
#
#   bash tests/bench/bench_view.sh [BUILD_DIR] [ROUNDS] [ENGINE]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
rounds=${2:-5}
engine=${3:-kinematic}
darwin="$build/actors/darwin"
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
on_exit='[ -n "${node:-}" ] && kill -TERM "$node" 2>/dev/null; [ -n "${page:-}" ] && kill "$page" 2>/dev/null'
echo 'asm comf' >"$tmp/goal.txt"
camera=carmine
[ "$engine" = mujoco ] && camera=carmine_front

# run off|client|on N: one run; its goal's wall time appended to KIND.txt
run() {
  local actors='["hubs", "memory", "pmp", "world", "vision", "opc", "robot_io", "grasp", "align", "observer"'
  [ "$1" != off ] && actors="$actors, \"view\""
  rm -rf "$tmp/memory" "$tmp/node.log" "$tmp/page.log"
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.dir="$tmp/memory" --darwin.request-timeout=60s \
    --darwin.world.engine="$engine" --darwin.vision.camera="$camera" \
    "--darwin.actors=$actors]" --darwin.view.any-port \
    --darwin.console.any-port --wait </dev/null >"$tmp/node.log" 2>&1 &
  node=$!
  local console
  console=$(listen_address "remote console on" "$tmp/node.log")
  if [ "$1" = on ]; then
    local view
    view=$(listen_address "live view on" "$tmp/node.log")
    ${BROWSER_NICE:+nice -n "$BROWSER_NICE"} node --experimental-websocket tests/web/view_page.mjs "http://$view/${VIEW_QUERY:-}" - - \
      >"$tmp/page.log" 2>&1 &
    page=$!
    wait_for attached "$tmp/page.log"
    sleep 2 # the page has drawn the cell; the goal then runs as it watches
  elif [ "$1" = client ]; then
    local view
    view=$(listen_address "live view on" "$tmp/node.log")
    node --experimental-websocket tests/web/fox_listen.mjs "ws://$view/" \
      >"$tmp/page.log" 2>&1 &
    page=$!
    wait_for attached "$tmp/page.log"
    sleep 1
  fi
  local t0 t1
  t0=$(date +%s.%N)
  "$darwin" console --connect "$console" --script "$tmp/goal.txt" \
    >"$tmp/goal.log" 2>&1
  t1=$(date +%s.%N)
  if [ "$1" = on ]; then
    grep -o 'fps [0-9]*' "$tmp/page.log" | tail -n +3 | cut -d' ' -f2 >>"$tmp/fps.txt" || true
  fi
  if [ "$1" != off ]; then
    kill "$page" 2>/dev/null || true
    wait "$page" 2>/dev/null || true
    page=
  fi
  kill -INT "$node"
  wait "$node" || true
  node=
  if ! grep -q "observer: asm comf done" "$tmp/goal.log"; then
    echo "bench_view: the run with the view $1 ($2) did not end done:" >&2
    cat "$tmp/goal.log" >&2
    exit 1
  fi
  awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }' >>"$tmp/$1.txt"
}
for n in $(seq "$rounds"); do
  run off "$n"
  run client "$n"
  run on "$n"
done
median() {
  sort -g "$1" | awk '{v[NR] = $1} END {
    if (NR == 0) print 0; else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
off=$(median "$tmp/off.txt")
client=$(median "$tmp/client.txt")
on=$(median "$tmp/on.txt")
fps=$(sort -g "$tmp/fps.txt" | tail -1)
echo "asm comf ($engine cell), $rounds rounds, the view off and on in turn (medians)"
echo
echo "| | goal wall time, s | / off |"
echo "|---|---|---|"
ratio() { awk -v a="$off" -v b="$1" 'BEGIN { printf "%.2f", b / a }'; }
printf '| view off | %.3f | 1.00 |\n' "$off"
printf '| view on, a protocol client attached | %.3f | %s |\n' "$client" "$(ratio "$client")"
printf '| view on, a browser attached | %.3f | %s |\n' "$on" "$(ratio "$on")"
echo
echo "the page drew at most ${fps} frames in a second while the goals ran"
