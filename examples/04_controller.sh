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
# Motion needs the token in this file (created, mode 600, when missing).
token="$out/controller.token"
"$darwin" controller-sim --scene fuse_box --seed 3 --port "$port" \
  --token-file "$token" >"$out/controller.log" 2>&1 &
ctl=$!
trap 'kill -TERM $ctl 2>/dev/null || true; wait $ctl 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  grep -q listening "$out/controller.log" 2>/dev/null && break
  sleep 0.1
done
cat "$out/controller.log"
echo "--- a raw session without the token: it may read, not move:"
printf 'hello\nstate\ngrip stop\nmove 0 0 0 0 0 0\nload /etc/passwd 1\nlaunch\n' |
  "$darwin" rpc pmp --port "$port"
echo "--- with the token (what robot_io sends), a tester's trajectory is refused:"
printf 'hello %s\ntraj 2\npts 0 0 0.5235987756 1.7453292520 0 0.8726646260 0\npts 0.001 3.1 0.5235987756 1.7453292520 0 0.8726646260 0\n' \
  "$(cat "$token")" | "$darwin" rpc pmp --port "$port" | sed "s/$(cat "$token")/TOKEN/"
echo "--- a darwin node acting through it:"
"$darwin" run --deployment config/deployments/controller_cell.ini \
  --darwin.memory.dir="$out/memory_tcp" \
  --darwin.vision.source="tcp://127.0.0.1:$port" \
  --darwin.robot.controller="tcp://127.0.0.1:$port" \
  --darwin.robot.token-file="$token" <<'SCRIPT'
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
  --darwin.robot.controller="tcp://127.0.0.1:$port" \
  --darwin.robot.token-file="$token" <<'SCRIPT'
! arm
! grasp fuse#1
status
quit
SCRIPT
