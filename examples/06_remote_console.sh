#!/usr/bin/env bash
# 06 - the remote console, and a crash mid-goal: a node listens for
# consoles (darwin.console.port); one console types `asm comf`, and while
# the observer runs the insertion a second console makes the align service
# fail as if it threw (darwin.debug.faults). The supervisor restarts it;
# the goal still ends, done or failed with its reason (the observer resumes
# the step, or says why not). The scenario "observer: the align service
# crashes mid-insertion and the goal still ends" is the same story on the
# deterministic scheduler.
#
#   bash examples/06_remote_console.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
out="$build/demo/remote06"
rm -rf "$out"
mkdir -p "$out"
port=${DARWIN_CONSOLE_PORT:-10600}
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$out/memory" --darwin.memory.initial=fuse_box \
  --darwin.console.port="$port" --darwin.debug.faults=true \
  --wait </dev/null >"$out/node.log" 2>&1 &
node=$!
trap 'kill -INT $node 2>/dev/null || true; wait $node 2>/dev/null || true' EXIT
for _ in $(seq 200); do
  grep -q "remote console on" "$out/node.log" && break
  sleep 0.05
done
console() { "$darwin" console --connect "127.0.0.1:$port" --script /dev/stdin; }
printf 'asm comf\nscene\n' | console >"$out/goal.txt" 2>&1 &
goal=$!
# When the observer starts the insertion, the second console strikes.
for _ in $(seq 400); do
  grep -q "^observer: ali fuse stan" "$out/goal.txt" && break
  sleep 0.01
done
printf 'fault align\n' | console
wait $goal || true
echo "--- the first console's story:"
cat "$out/goal.txt"
echo "--- the node after it:"
printf 'status\n' | console
