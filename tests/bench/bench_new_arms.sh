#!/usr/bin/env bash
# Arms darwin has never seen, from their URDFs with the default commands
# (`robot init`, `body-schema generate` of 300 000 samples, `train`,
# `evaluate`, `pmp evaluate` of 1000 reaches), beside the same data trained
# the way darwin trained before its convergence rules and its width by
# workspace (the joint-count width, 400 Adam epochs on a decaying rate,
# 4000 L-BFGS iterations, no time budget). The two trainings of an arm run
# one after the other; prints per arm and training: the network, the
# training's time, the task workspace's RMS / p95 / max error, and the
# share of reaches within 1 mm. Each training takes 1-10 min on one core.
#
#   bash tests/bench/bench_new_arms.sh [BUILD_DIR] [ARM...]
#   (default arms: panda7 ur6 iiwa7 long7, the URDFs of examples/robots)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
shift || true
arms=("$@")
[ ${#arms[@]} -eq 0 ] && arms=(panda7 ur6 iiwa7 long7)
darwin="$(pwd)/$build/actors/darwin"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
old_width() { # JOINTS: what robot init drafted before
  if [ "$1" -le 6 ]; then echo 32,41; elif [ "$1" = 7 ]; then echo 48,48; else echo 96,96; fi
}
row() { # ARM LABEL DIR: one line of figures
  local t e p
  t=$(grep -o 'trained in [0-9]* s' "$3/train.log" | grep -o '[0-9]*')
  e=$("$darwin" body-schema evaluate --robot "$3" --json |
    python3 -c 'import json,sys; t=json.load(sys.stdin)["task_workspace"]; print("%.3f %.3f %.3f" % (t["rms_mm"], t["p95_mm"], t["max_mm"]))')
  p=$("$darwin" pmp evaluate --robot "$3" --targets 1000 --json |
    python3 -c 'import json,sys; print("%.1f" % json.load(sys.stdin)["within_1mm_pct"])')
  printf '%-7s %-8s %-12s %6s s   RMS/p95/max %s mm   reaches within 1 mm %s %%\n' \
    "$1" "$2" "$(grep -o '"hidden": \[[0-9,]*\]' "$3/robot.json" | grep -o '\[.*\]')" \
    "$t" "$e" "$p"
}
for arm in "${arms[@]}"; do
  new=$tmp/$arm/new old=$tmp/$arm/old
  "$darwin" robot init --urdf "examples/robots/$arm.urdf" --out "$new" >/dev/null
  "$darwin" body-schema generate --robot "$new" --samples 300000 \
    --out "$tmp/$arm/train.samples" >/dev/null
  joints=$(grep -c '<joint .*type="revolute"' "examples/robots/$arm.urdf")
  mkdir -p "$old"
  cp "$new"/*.urdf "$old/"
  sed "s/\"hidden\": \[[0-9,]*\]/\"hidden\": [$(old_width "$joints")]/" \
    "$new/robot.json" >"$old/robot.json"
  "$darwin" body-schema train --robot "$new" --data "$tmp/$arm/train.samples" \
    >"$new/train.log" 2>&1
  "$darwin" body-schema train --robot "$old" --data "$tmp/$arm/train.samples" \
    --adam-window 0 --adam-epochs 400 --lbfgs-iterations 4000 --converge 0 \
    --max-time 0 >"$old/train.log" 2>&1
  row "$arm" before "$old"
  row "$arm" now "$new"
done
