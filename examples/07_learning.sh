#!/usr/bin/env bash
# 07 - cumulative learning and teaching (manual 7.4-7.6, docs/observer.md, Learning):
# from the reach-only memory, `rea fuse` with the fuse gone fails its
# search, memory has no plan, the observer asks for help; the user puts
# the fuse back and types 1, the reach succeeds, and the experience is
# stored as episode 1. Then `rea comf` in a scene without a fuse box fails
# its search too, and memory now recalls that episode from the failure's
# body state: the observer asks from memory (no exploration), the user puts
# a fuse box down, the reach succeeds. Last, NewAsm teaches `asm comf`,
# which this memory did not know, and the taught goal inserts the fuse.
# The script is examples/07_learning.txt; `memory show` prints the
# episodes learnt and taught.
#
#   bash examples/07_learning.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
out="$build/demo/learning07"
rm -rf "$out"
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.initial=reach_only --darwin.memory.dir="$out" \
  --script examples/07_learning.txt |
  grep -v '^  [a-z_]*: up, 0 restart(s)$'
echo "== the episodes learnt and taught"
"$darwin" memory show --dir "$out" | sed -n '/^episode 1/,$p'
