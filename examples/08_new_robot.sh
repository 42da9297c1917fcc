#!/usr/bin/env bash
# 08 - a robot darwin has never seen, from its URDF to measured reaches:
# `robot init` drafts its robot.json (and says what to check), then the
# default commands sample its body schema, train it (until the validation
# error has converged: about 5 minutes on one core of a 2-core machine,
# docs/body_schema_and_pmp.md), check it
# against the URDF, and run 1000 seeded PMP reaches through it, judged on
# the true kinematics.
#
#   bash examples/08_new_robot.sh [BUILD_DIR]      (default: build)
#
# The arm is examples/robots/panda7.urdf (7 joints). Writes
# build/demo/panda7/ (robot.json, the samples, body_schema.json and
# reaches.png). DARWIN_QUICK=1 trains for about a minute instead (40 Adam
# epochs, 300 L-BFGS iterations), to see the steps rather than the accuracy.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
dir="$build/demo/panda7"
short=()
[ "${DARWIN_QUICK:-0}" = 1 ] && short=(--adam-epochs 40 --lbfgs-iterations 300)
"$darwin" robot init --urdf examples/robots/panda7.urdf --out "$dir" --force
"$darwin" body-schema generate --robot "$dir" --samples 300000 \
  --out "$dir/train.samples"
"$darwin" body-schema train --robot "$dir" --data "$dir/train.samples" \
  "${short[@]}"
"$darwin" body-schema evaluate --robot "$dir"
"$darwin" pmp evaluate --robot "$dir" --targets 1000 --plot "$dir/reaches.png"
