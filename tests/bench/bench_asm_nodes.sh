#!/usr/bin/env bash
# `asm comf` on one node and over three (config/deployments/single_node.ini
# and three_nodes.ini through `darwin launch`), side by side: ROUNDS rounds
# (5), each runs both in turn on a fresh memory directory and the cell of
# the fuse-box scene. Per run: the goal's wall time as the observer reports
# it (from the goal's acceptance to its end), and the whole process's (start,
# the nodes meeting, the goal, the exit). Prints the medians and their
# ratios, and checks that every run ended `done`.
#
#   bash tests/bench/bench_asm_nodes.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
rounds=${2:-5}
darwin="$build/actors/darwin"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Ports of its own: a run of the suite beside it keeps its ports.
base=$((30000 + ($$ % 500) * 4))
sed -e "s/^port=7401/port=$base/" -e "s/^port=7402/port=$((base + 1))/" \
  -e "s/^port=7403/port=$((base + 2))/" \
  config/deployments/three_nodes.ini >"$tmp/three.ini"
echo 'asm comf' >"$tmp/goal.txt"

now() { date +%s.%N; }
# run KIND N: one run, its goal and process wall times appended to KIND.txt
run() {
  local out="$tmp/$1.$2.out" t0 t1
  rm -rf "$tmp/memory"
  t0=$(now)
  if [ "$1" = one ]; then
    "$darwin" run --deployment config/deployments/single_node.ini \
      --darwin.memory.dir="$tmp/memory" --script "$tmp/goal.txt" \
      </dev/null >"$out" 2>&1
  else
    "$darwin" launch --deployment "$tmp/three.ini" \
      --darwin.memory.dir="$tmp/memory" --script "$tmp/goal.txt" \
      </dev/null >"$out" 2>&1
  fi
  t1=$(now)
  if ! grep -q "observer: asm comf done" "$out"; then
    echo "bench_asm_nodes: the $1-node run $2 did not end done:" >&2
    cat "$out" >&2
    exit 1
  fi
  local goal
  goal=$(grep -o "observer: asm comf done (robot time [0-9.]* s, wall time [0-9.]* s" \
    "$out" | grep -o '[0-9.]* s$' | grep -o '^[0-9.]*')
  echo "$goal $(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" \
    >>"$tmp/$1.txt"
}
for n in $(seq "$rounds"); do
  run one "$n"
  run three "$n"
done
median() { # COLUMN FILE
  cut -d' ' -f"$1" "$2" | sort -g | awk '{v[NR] = $1} END {
    if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
g1=$(median 1 "$tmp/one.txt")
g3=$(median 1 "$tmp/three.txt")
p1=$(median 2 "$tmp/one.txt")
p3=$(median 2 "$tmp/three.txt")
echo "asm comf, $rounds rounds, one node and three in turn (medians, s)"
echo
echo "| | goal wall time | whole run |"
echo "|---|---|---|"
printf '| one node | %.2f | %.2f |\n' "$g1" "$p1"
printf '| three nodes | %.2f | %.2f |\n' "$g3" "$p3"
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { print b / a }'; }
printf '| three / one | %.2f | %.2f |\n' "$(ratio "$g1" "$g3")" \
  "$(ratio "$p1" "$p3")"
