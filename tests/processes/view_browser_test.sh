#!/usr/bin/env bash
# The live view's page in headless Chromium against a running node: the
# page connects, `asm comf` typed into its goal box runs to done, the DOM
# shows the plan and the steps' outcomes, and the screenshot's 3D cell
# shows the arm and the objects (tests/web/view_page.mjs).
# Then the view's recording of that run plays in `darwin view --replay`.
#   view_browser_test.sh DARWIN_EXECUTABLE [SCREENSHOT.png]
# (VIEW_QUERY='?quality=high': the page as a GPU draws it, for docs/view.png.)
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
shot=${2:-$tmp/view.png}
command -v chromium >/dev/null || {
  echo "FAIL: chromium is not installed (bash .ci/setup test installs it)"
  exit 1
}
[ -f io/view/web/node_modules/three/build/three.module.js ] || {
  echo "FAIL: three.js is not in io/view/web/node_modules (bash .ci/setup installs it)"
  exit 1
}
on_exit='[ -n "${node:-}" ] && kill -TERM "$node" 2>/dev/null'
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$tmp/memory" --darwin.request-timeout=60s \
  --trace "$tmp/run.jsonl" \
  '--darwin.actors=["hubs", "memory", "pmp", "world", "vision", "opc", "robot_io", "grasp", "align", "observer", "view"]' \
  --darwin.view.any-port --darwin.view.record="$tmp/view.jsonl" \
  --wait </dev/null >"$tmp/node.log" 2>&1 &
node=$!
address=$(listen_address "live view on" "$tmp/node.log")
node --experimental-websocket tests/web/view_page.mjs "http://$address/${VIEW_QUERY:-}" \
  "asm comf" "$shot" >"$tmp/page.log" 2>&1 || {
  echo "FAIL: the page test failed:"
  sed 's/^/     /' "$tmp/page.log"
  echo "the node said:"
  sed 's/^/     /' "$tmp/node.log"
  exit 1
}
need "PASS: the page ran the goal to done" "$tmp/page.log"
need '"state": "done"' "$tmp/page.log"
# The node's trace so far, as the page's Perfetto link serves it.
node -e "fetch('http://$address/trace/perfetto.json').then((r) => r.json())
  .then((j) => console.log('perfetto events', j.traceEvents.length))" \
  >"$tmp/perfetto.log" 2>&1
need "perfetto events [1-9]" "$tmp/perfetto.log"
# The page's console told the goal's story.
need "observer: asm comf done" "$tmp/page.log"
# The messages the page listed are the node's trace's.
need '"type":"darwin::user_goal"' "$tmp/run.jsonl"
kill -INT $node
wait $node
node=

# The recording, played back: a client hears the scene and the goal.
need '"topic":"/scene"' "$tmp/view.jsonl"
need '"state":"done"' "$tmp/view.jsonl"
"$darwin" view --replay "$tmp/view.jsonl" --any-port --speed 4 \
  >"$tmp/replay.log" 2>&1 &
node=$!
address=$(listen_address "live view replay on" "$tmp/replay.log")
node --experimental-websocket tests/web/fox_listen.mjs "ws://$address/" \
  >"$tmp/listen.log" 2>&1 &
listener=$!
wait_for "first message" "$tmp/listen.log"
kill $listener
kill -INT $node
wait $node
node=
# A broken recording is named.
echo '{"t": "soon"}' >"$tmp/broken.jsonl"
set +e
"$darwin" view --replay "$tmp/broken.jsonl" >"$tmp/broken.log" 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || { echo "FAIL: exit $rc for a broken recording"; exit 1; }
need "broken.jsonl:1: not a view recording's line" "$tmp/broken.log"
echo "view_browser_test: $passed checks passed"
