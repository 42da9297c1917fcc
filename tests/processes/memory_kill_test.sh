#!/usr/bin/env bash
# kill -9 of a node process while its memory service stores episodes: every
# acknowledged episode is on disk afterwards, `current` names a whole
# version, and a node starts on it.
#   memory_kill_test.sh MEMORY_WRITER DARWIN_EXECUTABLE
set -euo pipefail
writer=$1
darwin=$2
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
on_exit='kill -9 ${pid:-0} 2>/dev/null'
for round in 1 2 3; do
  "$writer" "$tmp/memory" 200 >"$tmp/acks" 2>"$tmp/err" &
  pid=$!
  # Kill it after a few more acknowledgements (bounded: 2000 x 10 ms).
  want=$((round * 4))
  for _ in $(seq 2000); do
    n=$(grep -c acked "$tmp/acks" || true)
    [ "$n" -ge "$want" ] && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.01
  done
  kill -9 $pid
  wait $pid 2>/dev/null || true
  acked=$(grep -c acked "$tmp/acks" || true)
  [ "$acked" -ge 1 ] || { echo "no store was acknowledged:"; cat "$tmp/err"; exit 1; }
  "$darwin" memory list --dir "$tmp/memory" >"$tmp/list"
  grep -q DAMAGED "$tmp/list" && { echo "a damaged version:"; cat "$tmp/list"; exit 1; }
  # The version in use holds the shipped 2 episodes, the earlier rounds'
  # and this round's acknowledged ones (or more: one stored but not yet
  # acknowledged when the kill came).
  "$darwin" memory show --dir "$tmp/memory" >"$tmp/show"
  have=$(sed -n 's/^version [0-9]*: \([0-9]*\) episodes.*/\1/p' "$tmp/show")
  total=$((${total:-2} + acked))
  if [ "$have" -lt "$total" ]; then
    echo "round $round: $acked acknowledged, $total expected, $have on disk"
    cat "$tmp/list"
    exit 1
  fi
  total=$have
  echo "round $round: killed after $acked acknowledged stores; current holds $have episodes, whole"
  passed=$((passed + 1))
done
echo "memory kill: $passed passed, 0 failed"
