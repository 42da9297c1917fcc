#!/usr/bin/env bash
# 05 - goals for the observer (docs/observer.md): the manual's stories of
# sections 5.1 and 5.2 typed at the console of a single-node cell, each on
# a fresh scene and memory, as the scenarios of tests/actors/stories_test.cpp
# and observer_actor_test.cpp run them: reaches, a grasp and pushes in the
# whole fuse-box world from the reach-only memory (the single known verbs),
# the assembly from the fuse-box memory (on the TX90L and on the iCub), an object that is not there, and
# (7.4) asking the user for help when memory has no plan after a failure.
#
#   bash examples/05_goals.sh [BUILD_DIR]      (default: build)
#
# Each story's script is the printf line: replay one by hand with
#   darwin run --deployment config/deployments/single_node.ini \
#     --darwin.world.scene=assembly --darwin.memory.initial=reach_only
# and type its lines.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
out="$build/demo/goals05"
run() { # scene, memory, [more options], then the console lines on stdin
  rm -rf "$out"
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.world.scene="$1" --darwin.memory.dir="$out" \
    --darwin.memory.initial="$2" "${@:3}" --script /dev/stdin |
    grep -v '^  [a-z_]*: up, 0 restart(s)$' # the boot's status
}
for noun in fuse stan comf; do
  echo "== 5.2: rea $noun, from the basic reach schema"
  printf 'rea %s\narm\nquit\n' "$noun" | run assembly reach_only
done
echo "== 5.2: grsp fuse, a single known verb: the fuse is lifted"
printf 'grsp fuse\nscene\nquit\n' | run assembly reach_only
for noun in stan comf; do
  echo "== 5.2: push $noun, a single known verb: it moves on the table"
  printf 'scene\npush %s\nscene\nquit\n' "$noun" | run assembly reach_only
done
echo "== 5.1: asm comf, typed in the manual's two lines"
printf 'asm\ncomf\nscene\nquit\n' | run fuse_box fuse_box
echo "== 5.1 on the iCub: asm comf at the iCub's table, with the iCub hand"
printf 'asm comf\nscene\nquit\n' |
  run icub_table fuse_box --darwin.pmp.robot=icub --darwin.vision.camera=icub_table
echo "== rea comf where there is no fuse box: the search fails, memory is asked"
echo "   again with the failed search's body state and has no other plan; the"
echo "   observer asks for help, the user gives up (0)"
printf 'rea comf\n! 0\nquit\n' | run fuse_box reach_only
echo "== 7.4: the fuse is gone; the observer asks for help, the user puts it"
echo "   back and types 1: the search runs again and the reach succeeds"
printf 'world remove fuse#1\nrea fuse\nworld put fuse 620 130 0\n1\nquit\n' |
  run fuse_box reach_only
