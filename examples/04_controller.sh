#!/usr/bin/env bash
# 04 - acting over a socket: `darwin controller-sim` runs the simulated cell
# (robot, gripper, camera) as its own process and serves the
# darwin-controller line protocol; a darwin node whose robot_io and vision
# talk to it over TCP grasps the fuse and inserts it into the stand. Then
# the controller is killed and the node reports connection_lost instead of
# hanging, and a raw protocol session shows the lines themselves.
#
#   bash examples/04_controller.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
port=${DARWIN_CONTROLLER_PORT:-7300}
out="$build/demo"
mkdir -p "$out"
"$darwin" controller-sim --scene fuse_box --seed 3 --port "$port" \
  >"$out/controller.log" 2>&1 &
ctl=$!
trap 'kill -TERM $ctl 2>/dev/null || true; wait $ctl 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  grep -q listening "$out/controller.log" 2>/dev/null && break
  sleep 0.1
done
cat "$out/controller.log"
echo "--- a raw session (what robot_io sends):"
printf 'hello\nstate\ngrip stop\nlaunch\n' |
  "$darwin" rpc pmp --port "$port"
echo "--- a darwin node acting through it:"
"$darwin" run --deployment config/deployments/controller_cell.ini \
  --darwin.memory.dir="$out/memory_tcp" \
  --darwin.vision.source="tcp://127.0.0.1:$port" \
  --darwin.robot.controller="tcp://127.0.0.1:$port" <<'SCRIPT'
arm
scene
grasp fuse#1
insert fuse#1 stan#1
quit
SCRIPT
echo "--- the controller goes away:"
kill -TERM $ctl; wait $ctl 2>/dev/null || true
"$darwin" run --deployment config/deployments/controller_cell.ini \
  --darwin.memory.dir="$out/memory_tcp" \
  --darwin.request-timeout=4s \
  --darwin.vision.source="tcp://127.0.0.1:$port" \
  --darwin.robot.controller="tcp://127.0.0.1:$port" <<'SCRIPT'
arm
grasp fuse#1
status
quit
SCRIPT
