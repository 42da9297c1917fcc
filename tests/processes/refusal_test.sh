#!/usr/bin/env bash
# A refused peer stays refused (actors/directory.cpp, docs/distribution.md
# "Refused peers"): node beta's deployment places alpha at a port where an
# alpha runs whose own deployment has no beta. alpha refuses beta's hello,
# so beta refuses alpha: its `peers` says "refused" with the reason, and it
# tries again only every 5 s (not at the quick retry of a peer not reached
# yet, which overwrote the refusal).
#   refusal_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
read -r port1 port2 port3 <<<"$(free_ports 3)"
mem="--darwin.memory.dir=$tmp/memory"
deployment() { # FILE NAME PORT NAME PORT
  printf '%s\n' '[darwin]' 'request-timeout=5s' \
    "[node.$2]" 'host="127.0.0.1"' "port=$3" 'actors=["hubs"]' \
    "[node.$4]" 'host="127.0.0.1"' "port=$5" 'actors=["opc"]' >"$1"
}
deployment "$tmp/a.ini" alpha "$port1" gamma "$port2"
deployment "$tmp/b.ini" alpha "$port1" beta "$port3"
"$darwin" run --deployment "$tmp/a.ini" --node alpha --wait "$mem" \
  </dev/null >"$tmp/alpha.log" 2>&1 &
on_exit="kill $! 2>/dev/null"
wait_for "listens for its peers on 127.0.0.1:$port1" "$tmp/alpha.log"
# beta waits up to 3 s for its peer (it never joins), then asks `peers`.
printf '%s\n' peers | "$darwin" run --deployment "$tmp/b.ini" --node beta \
  --darwin.net.peer-wait=3s "$mem" >"$tmp/beta.log" 2>&1 || true
need_text "node 'beta' is not a peer of node 'alpha'" \
  "$tmp/beta.log"
need "alpha .*refused" "$tmp/beta.log"
# One refusal in 3 s: no quick retry.
[ "$(grep -cF "peer refused" "$tmp/beta.log")" -eq 1 ] \
  && passed=$((passed + 1))
refuse_text "cannot reach peer 'alpha'" "$tmp/beta.log"
echo "refusal_test: $passed checks passed"
