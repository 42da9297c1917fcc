#!/usr/bin/env bash
# 05 - goals for the observer (docs/observer.md): the manual's stories of
# sections 5.1 and 5.2 typed at the console of a single-node cell, each on
# a fresh scene and memory: a reach, a grasp and a push from the reach-only
# memory (the single known verbs), the assembly from the fuse-box memory,
# and what happens when the object is not there.
#
#   bash examples/05_goals.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
out="$build/demo/goals05"
run() { # memory, then the console lines on stdin
  rm -rf "$out"
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.dir="$out" --darwin.memory.initial="$1" \
    --script /dev/stdin
}
echo "== 5.2: rea stan, from the basic reach schema"
printf 'rea stan\nquit\n' | run reach_only
echo "== 5.2: grsp fuse, a single known verb"
printf 'grsp fuse\nquit\n' | run reach_only
echo "== 5.2: push stan, a single known verb"
printf 'push stan\nquit\n' | run reach_only
echo "== 5.1: asm comf, typed in the manual's two lines"
printf 'asm\ncomf\nscene\nquit\n' | run fuse_box
echo "== rea comf: no fuse box in this cell, the search fails and memory has no other plan"
printf '! rea comf\nquit\n' | run reach_only
