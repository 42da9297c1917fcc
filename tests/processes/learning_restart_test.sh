#!/usr/bin/env bash
# Manual 7.5 after a restart of the node's process: one `darwin run`
# process lives the 7.4 story (the fuse gone, help, the user puts it back
# and types 1: the experience is stored); it exits. A second process on the
# same memory directory is given `rea comf` in a cell without a fuse box:
# the search fails and memory's new plan goes on with help at once, from
# the stored episode, without an exploration call.
#   learning_restart_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
run() { # SCRIPT OUT
  "$darwin" run --deployment config/deployments/single_node.ini \
    --darwin.memory.initial=reach_only --darwin.memory.dir="$tmp/memory" \
    --script "$1" </dev/null >"$2" 2>&1
}
printf '%s\n' 'world remove fuse#1' 'rea fuse' 'world put fuse 620 130 0' 1 \
  >"$tmp/74.txt"
run "$tmp/74.txt" "$tmp/74.out"
need_text "stored the experience as episode 1 (12 rows, 4 actions, reward 4)" \
  "$tmp/74.out"
need_text "observer: rea fuse done" "$tmp/74.out"
# The second process: the same memory directory, read back from disk.
printf '%s\n' 'rea comf' 'world put comf 520 -250 0' 1 memory >"$tmp/75.txt"
run "$tmp/75.txt" "$tmp/75.out"
need_text "fin: failed (not_found: comf" "$tmp/75.out"
need_text "memory:   new plan help, fin, rea, int (reward 4; failure context" \
  "$tmp/75.out"
refuse_text "asking for help, then" "$tmp/75.out"
need_text "observer: rea comf done" "$tmp/75.out"
refuse_text "stored the experience" "$tmp/75.out"
need_text "2 episodes" "$tmp/75.out"
echo "learning_restart_test: $passed checks passed"
