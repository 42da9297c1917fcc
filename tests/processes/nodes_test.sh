#!/usr/bin/env bash
# The three-node deployment (config/deployments/three_nodes.ini) as real
# processes on loopback, started by `darwin launch`:
#   same        `asm comf` over three processes has the outcome it has on
#               one, and over four with vision apart from the world (its
#               frames packed across a link); so do the learning stories
#               of manual 7.4-7.6
#               (examples/07_learning.txt: help, recall from a failure,
#               NewAsm)
#   action      a hung action node, then kill -9 of it with a request in
#   perception  flight (same for perception): the request fails at once
#               naming the node, the launcher restarts it, it rejoins and
#               the goal is done
#   cognition   kill -9 of the observer's node mid-goal (the console on
#               perception): the goal fails with its reason; the restarted
#               node has every episode and runs the next goal
#   stop        a SIGSTOPped node is noticed by its peers, and rejoins
#               after SIGCONT
#   store       memory on a fourth node, killed (SIGKILL, by
#               darwin.debug.kill-after-store) once it persisted a learnt
#               episode and before it acknowledged it: the observer's
#               store fails at once naming the node, is retried with the
#               same key when the node is back, and is acknowledged with the
#               episode stored the first time: stored once, not lost
#   nodes_test.sh DARWIN_EXECUTABLE MODE
set -euo pipefail
darwin=$1
mode=$2
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh

case $mode in
same | action | perception | cognition | stop | store) ;;
*) echo "unknown mode $mode" && exit 2 ;;
esac
# Ports the kernel gave no one (free_ports): the suite runs tests side by
# side.
read -r port1 port2 port3 port4 <<<"$(free_ports 4)"
dep=$tmp/three_nodes.ini
with_ports config/deployments/three_nodes.ini "$dep" "$port1" "$port2" "$port3"
peers=2
if [ "$mode" = store ]; then # memory leaves cognition for a node of its own
  sed -i 's/^actors=\["hubs", "memory", "observer"\]/actors=["hubs", "observer"]/' \
    "$dep"
  printf '%s\n' '[node.memory]' 'host="127.0.0.1"' "port=$port4" \
    'actors=["memory"]' 'options=["debug.kill-after-store=true"]' >>"$dep"
  peers=3
fi
memory=(--darwin.memory.dir="$tmp/memory")

started_twice() { # NODE: the launcher started it once and restarted it once
  if [ "$(grep -c "node '$1' started (pid" "$tmp/out")" != 2 ]; then
    echo "FAIL: node '$1' was not started exactly twice"
    exit 1
  fi
  passed=$((passed + 1))
}
pid_of() { # NODE: its latest pid, from the launcher's log
  grep -o "node '$1' started (pid [0-9]*" "$tmp/out" | tail -1 |
    grep -o '[0-9]*$'
}
# The console reads a fifo: the test types its lines when it wants.
start_launch() { # extra launch options...
  mkfifo "$tmp/in"
  # A longer request timeout (outcomes are checked, not times): on a
  # loaded machine a step slower than the shipped 10 s would be run again;
  # well under the tests' waits (about 60 s), which a request lost with a
  # node may take to time out.
  "$darwin" launch --deployment "$dep" --script "$tmp/in" "${memory[@]}" \
    --darwin.request-timeout=20s "$@" >"$tmp/out" 2>&1 &
  launcher=$!
  on_exit="kill $launcher 2>/dev/null; wait $launcher"
  exec 3>"$tmp/in"
  # Every node has met every other (each logs it once).
  wait_count $((peers + 1)) "all $peers peer(s) up" "$tmp/out"
}
end_launch() { # the console's exit code: 0, or 1 when a line failed
  exec 3>&-
  local rc=0
  wait "$launcher" || rc=$?
  on_exit=""
  if [ "$rc" != 0 ]; then
    echo "FAIL: darwin launch exited with $rc:"
    sed 's/^/     /' "$tmp/out"
    exit 1
  fi
}
# The console's goal lines without the wall time (it varies) and without
# the "goal N: ..." acceptance line, which the console shows only when the
# observer's progress comes after its reply (seen under ASan across nodes);
# the `memory` command's summary without its directory.
outcome() {
  grep -E '^(memory:|observer:|          |memory .*: version )' "$1" |
    grep -vE '^observer: goal [0-9]+: ' |
    sed -E -e 's/wall time [^)]*\)/wall time -)/' \
      -e 's/^memory .*: version /memory DIR: version /'
}
# failed_run FILE: a run that exited non-zero (a script line failed).
failed_run() {
  echo "FAIL: $(basename "$1") exited non-zero:"
  sed 's/^/     /' "$1"
  exit 1
}
# same_outcome NAME: NAME.one and NAME.three tell the same story.
same_outcome() {
  outcome "$tmp/$1.one" >"$tmp/$1.one.goal"
  outcome "$tmp/$1.three" >"$tmp/$1.three.goal"
  if ! diff "$tmp/$1.one.goal" "$tmp/$1.three.goal"; then
    echo "FAIL: $1 over three nodes differs from one node (above)"
    exit 1
  fi
  passed=$((passed + 1))
}

case $mode in
same)
  # Outcomes are compared, not times: a generous request timeout keeps a
  # step slowed by a loaded machine (ASan, the suite beside it) from timing
  # out in one run and not in the other.
  slow=(--darwin.request-timeout=60s)
  printf '%s\n' 'asm comf' >"$tmp/goal.txt"
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.initial=fuse_box --darwin.memory.dir="$tmp/one" "${slow[@]}" \
    --script "$tmp/goal.txt" </dev/null >"$tmp/asm.one" 2>&1 ||
    failed_run "$tmp/asm.one"
  "$darwin" launch --deployment "$dep" --script "$tmp/goal.txt" \
    "${memory[@]}" "${slow[@]}" </dev/null >"$tmp/asm.three" 2>&1 ||
    failed_run "$tmp/asm.three"
  need_text "observer: asm comf done" "$tmp/asm.one"
  need_text "observer: asm comf done" "$tmp/asm.three"
  need_text "peer 'perception' up" "$tmp/asm.three"
  need_text "peer 'action' up" "$tmp/asm.three"
  same_outcome asm
  # Vision on a node of its own: every frame it sees crosses a link from
  # the world's node, packed (lossless, the default) and unpacked.
  apart=$tmp/vision_apart.ini
  sed 's/^actors=\["world", "vision", "opc"\]/actors=["world", "opc"]/' \
    "$dep" >"$apart"
  printf '%s\n' '[node.vision]' 'host="127.0.0.1"' "port=$port4" \
    'actors=["vision"]' >>"$apart"
  "$darwin" launch --deployment "$apart" --script "$tmp/goal.txt" \
    --darwin.memory.dir="$tmp/apart" "${slow[@]}" </dev/null \
    >"$tmp/asm.apart" 2>&1 || failed_run "$tmp/asm.apart"
  need_text "peer 'vision' up" "$tmp/asm.apart"
  outcome "$tmp/asm.apart" >"$tmp/asm.apart.goal"
  if ! diff "$tmp/asm.one.goal" "$tmp/asm.apart.goal"; then
    echo "FAIL: asm comf with vision apart from the world differs (above)"
    exit 1
  fi
  passed=$((passed + 1))
  # Manual 7.4-7.6 from the reach-only memory, on one node and on three.
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.initial=reach_only --darwin.memory.dir="$tmp/one7" "${slow[@]}" \
    --script examples/07_learning.txt </dev/null >"$tmp/learning.one" 2>&1 ||
    failed_run "$tmp/learning.one"
  "$darwin" launch --deployment "$dep" --script examples/07_learning.txt \
    --darwin.memory.initial=reach_only --darwin.memory.dir="$tmp/three7" "${slow[@]}" \
    </dev/null >"$tmp/learning.three" 2>&1 ||
    failed_run "$tmp/learning.three"
  for f in "$tmp/learning.one" "$tmp/learning.three"; do
    need_text "stored the experience as episode 1" "$f"
    need_text "observer: rea comf done" "$f"
    need_text "observer: asm comf done" "$f"
    need "memory .*: version 3, 3 episodes" "$f"
  done
  same_outcome learning
  ;;
action | perception)
  start_launch --traces "$tmp/traces"
  victim=$(pid_of "$mode")
  kill -STOP "$victim"
  echo 'asm comf' >&3
  # Whatever the goal asks of the stopped node first (perception: the
  # look, action: the grasp) stays in flight: seen in cognition's trace,
  # where the node's remote front takes the request to forward it...
  case $mode in
  action) first='"to":"grasp@action#' ;;
  perception) first='"to":"opc@perception#' ;;
  esac
  for _ in $(seq 600); do
    grep -F -- "$first" "$tmp/traces/cognition.jsonl" 2>/dev/null |
      grep -qF '"kind":"request"' && break
    sleep 0.1
  done
  if ! grep -F -- "$first" "$tmp/traces/cognition.jsonl" |
    grep -qF '"kind":"request"'; then
    echo "FAIL: no request to $mode's first service in cognition's trace"
    exit 1
  fi
  sleep 0.2 # (the front forwards it as it takes it)
  # ... and fails at once when the node dies, naming it.
  kill -9 "$victim"
  wait_for "was lost while it handled this request" "$tmp/out"
  need_text "node '$mode' (127.0.0.1:" "$tmp/out"
  wait_for "node '$mode' killed by signal 9 (Killed): restarting it" "$tmp/out"
  wait_for "observer: asm comf done" "$tmp/out"
  wait_count 4 "peer '$mode' up" "$tmp/out"
  echo 'peers' >&3
  end_launch
  need "  $mode (127.0.0.1:[0-9]*, .*): up, lost 1 time(s)" "$tmp/out"
  started_twice "$mode"
  ;;
cognition)
  start_launch --console perception
  echo 'memory' >&3
  wait_for " episodes, " "$tmp/out"
  victim=$(pid_of cognition)
  echo '!asm comf' >&3 # expected to fail: its observer is lost
  wait_for "observer: pnp fuse stan" "$tmp/out"
  kill -9 "$victim"
  wait_for "node 'cognition' killed by signal 9 (Killed): restarting it" \
    "$tmp/out"
  # The goal ends with its reason: its node was lost.
  # The console says so at its next follow ping: answered by the restarted
  # observer ("... on node 'cognition', which restarted too"), failed at
  # once by cognition's remote front when the ping was in flight at the
  # kill ("node 'cognition' (...) ... was lost while it handled ..."), or
  # (seen once under heavy ASan load) timed out.
  wait_for "the goal is lost" "$tmp/out"
  need "^error: the observer .* goal 1 .*: the goal is lost$" "$tmp/out"
  wait_for "peer 'cognition' up" "$tmp/out"
  # Memory as it was (every acknowledged episode on disk); the next goal
  # in a fresh cell (the lost goal's grasp went on without its observer).
  echo 'memory' >&3
  echo 'restart world' >&3
  echo 'asm comf' >&3
  # The lost goal's grasp may still be moving the arm when this one starts
  # (seen under ASan: its close met an empty gripper): then the observer
  # asks for help, and 1 (the scene is fine now) runs the step again.
  answered=0
  for _ in $(seq 900); do
    grep -qaF "observer: asm comf done" "$tmp/out" && break
    asked=$(grep -caF "observer asks: I cannot go on with 'asm comf'" \
      "$tmp/out" || true)
    if [ "$asked" -gt "$answered" ]; then
      echo '1' >&3
      answered=$asked
    fi
    sleep 0.1
  done
  wait_for "observer: asm comf done" "$tmp/out"
  end_launch
  grep -o "memory $tmp/memory: version [0-9]*, [0-9]* episodes" "$tmp/out" \
    >"$tmp/memory.lines"
  if [ "$(wc -l <"$tmp/memory.lines")" != 2 ] ||
    [ "$(sort -u "$tmp/memory.lines" | wc -l)" != 1 ]; then
    echo "FAIL: memory before and after the restart of its node:"
    cat "$tmp/memory.lines"
    exit 1
  fi
  passed=$((passed + 1))
  ;;
stop)
  start_launch
  victim=$(pid_of action)
  kill -STOP "$victim"
  # Both peers notice (after darwin.net.connection-timeout without a
  # heartbeat)...
  wait_count 2 "peer 'action' (127.0.0.1:$port3) lost" "$tmp/out"
  kill -CONT "$victim"
  # It is dialed again by the nodes that dial it (both: 'action' sorts
  # first), and serves.
  wait_count 4 "peer 'action' up" "$tmp/out"
  passed=$((passed + 1))
  echo 'asm comf' >&3
  wait_for "observer: asm comf done" "$tmp/out"
  end_launch
  ;;
store)
  memory=(--darwin.memory.dir="$tmp/memory" --darwin.memory.initial=reach_only)
  start_launch
  # Manual 7.4: the fuse gone, help, the user puts it back and types 1;
  # the reach succeeds and its experience is stored.
  printf '%s\n' 'world remove fuse#1' 'rea fuse' 'world put fuse 620 130 0' 1 >&3
  wait_for "darwin.debug.kill-after-store kills this process" "$tmp/out"
  need_text "memory: persisted episode 1 (version 2)" "$tmp/out"
  wait_for "node 'memory' killed by signal 9 (Killed): restarting it" \
    "$tmp/out"
  wait_for "observer: rea fuse done" "$tmp/out"
  # The first try failed at once, naming the node (no timeout); the retry
  # was acknowledged with the episode persisted before the kill.
  need_text "1 request(s) to memory failed: node 'memory' was lost" "$tmp/out"
  need_text "observer: the store of goal 1's experience was lost (" "$tmp/out"
  need_text "node 'memory' (127.0.0.1:$port4), which hosts memory, was lost while it handled this request" \
    "$tmp/out"
  need_text "trying once more with the same key" "$tmp/out"
  need_text "stored the experience as episode 1 (12 rows, 4 actions, reward 4)" \
    "$tmp/out"
  refuse_text "memory did not store the experience" "$tmp/out"
  echo 'memory' >&3
  end_launch
  # One new version and one new episode: stored once.
  need "memory $tmp/memory: version 2, 2 episodes" "$tmp/out"
  started_twice "memory"
  ;;
esac
if [ -n "${NODES_TEST_OUT:-}" ] && [ -f "$tmp/out" ]; then cp "$tmp/out" "$NODES_TEST_OUT"; fi
echo "nodes_test $mode: $passed checks passed"
