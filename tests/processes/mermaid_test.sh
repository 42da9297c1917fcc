#!/usr/bin/env bash
# The Mermaid diagrams darwin writes (a goal's trace converted whole and
# for the goal alone) and the ones it ships (docs/pictures) are parsed by
# mermaid itself (tests/web, installed from npm by .ci/setup).
#
#   mermaid_test.sh DARWIN SOURCE_DIR
set -euo pipefail
darwin=$1
src=$2
. "$src/tests/processes/lib.sh"
web="$src/tests/web"
if [ ! -d "$web/node_modules/mermaid" ]; then
  echo "FAIL mermaid is not installed in $web/node_modules: run 'bash .ci/setup test' (it runs npm ci there)"
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$src"
# One goal; its outcome is not what is checked here (under the sanitizers
# a step may time out and the goal ask for help), its trace is.
printf 'asm comf\n' >"$tmp/goals.txt"
"$darwin" run --deployment config/deployments/single_node.ini \
  --trace "$tmp/t.jsonl" --darwin.request-timeout=60s \
  --darwin.memory.dir="$tmp/memory" --script "$tmp/goals.txt" \
  >"$tmp/goal.out" 2>&1 || true
if [ ! -s "$tmp/t.jsonl" ]; then
  echo "FAIL: the goal's run wrote no trace:"
  sed 's/^/     /' "$tmp/goal.out"
  exit 1
fi
run_or_fail "the trace as Mermaid" "$darwin" trace "$tmp/t.jsonl" --to mermaid "$tmp/all.md"
run_or_fail "the goal as Mermaid" "$darwin" trace "$tmp/t.jsonl" --goal 1 --to mermaid "$tmp/goal.md"
node "$web/mermaid_parse.mjs" "$tmp/all.md" "$tmp/goal.md" docs/pictures/*.md
echo "mermaid: every diagram parsed"
