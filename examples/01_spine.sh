#!/usr/bin/env bash
# 01 - the spine: boot a single-node darwin from its deployment file, talk to
# supervised services by name (the hubs' word code, plans from memory, a PMP
# reach through the TX90L's learnt body schema, grasping the fuse and
# inserting it into the stand), restart one, look at the trace, and run
# the same goal in the physics cell.
#
#   bash examples/01_spine.sh [BUILD_DIR]      (default: build)
#
# It writes build/demo/spine.jsonl (the raw trace), spine.json (open it in
# https://ui.perfetto.dev) and spine.md (a Mermaid sequence diagram), and
# the same for the goal alone (spine_goal.json, spine_goal.md).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out="$build/demo"
mkdir -p "$out"
"$build/actors/darwin" run \
  --deployment config/deployments/single_node.ini \
  --trace "$out/spine.jsonl" \
  --darwin.memory.dir="$out/memory" \
  --script examples/01_spine.txt
"$build/actors/darwin" trace "$out/spine.jsonl" --to perfetto "$out/spine.json"
"$build/actors/darwin" trace "$out/spine.jsonl" --to mermaid "$out/spine.md"
# The goal alone (asm comf, goal 1), as a picture of the observer at work.
"$build/actors/darwin" trace "$out/spine.jsonl" --goal 1 --to perfetto "$out/spine_goal.json"
"$build/actors/darwin" trace "$out/spine.jsonl" --goal 1 --to mermaid "$out/spine_goal.md"
echo
echo "The restart and the reach as the trace saw them (from $out/spine.md):"
grep -E "Note over|pmp_request|pmp_reply|generation 1" "$out/spine.md" | head -n 12

# The same goal in the physics cell (MuJoCo): the arm driven by its
# actuators, the fuse held by the fingers' friction, the frames rendered
# with the arm in view (the camera across the table sees past it), and the
# insertion judged by where the physics leaves the fuse: the step's report
# ends with that verdict ("simulator: inserted stan#1 hole 0, its tip
# 12.0 mm below the entry ...") beside the robot's own.
echo
echo "asm comf in the physics cell (docs/physics.md):"
rm -rf "$out/memory_physics"
"$build/actors/darwin" run \
  --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$out/memory_physics" \
  --darwin.world.engine=mujoco --darwin.vision.camera=carmine_front \
  --script examples/01_physics.txt
