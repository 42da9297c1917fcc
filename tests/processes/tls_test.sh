#!/usr/bin/env bash
# The TLS links between nodes (docs/distribution.md, "Authenticated links"):
# `darwin certs` for the three-node deployment; `asm comf` over TLS; a node
# with a certificate of another CA, or none, cannot join (and does not
# disturb the others); bad certificate files stop a node at start; nothing
# listens beyond loopback without TLS unless configured.
#   tls_test.sh DARWIN_EXECUTABLE
set -euo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
read -r port1 port2 port3 <<<"$(free_ports 3)"
dep=$tmp/three_nodes.ini
with_ports config/deployments/three_nodes.ini "$dep" "$port1" "$port2" "$port3"
memory=(--darwin.memory.dir="$tmp/memory")
"$darwin" certs --deployment "$dep" --out "$tmp/certs" >"$tmp/certs.out"
need_text "a new CA signed 3 node certificate(s):" "$tmp/certs.out"
[ "$(stat -c %a "$tmp/certs/action.key")" = 600 ] && passed=$((passed + 1))
"$darwin" certs --node action --out "$tmp/other" >/dev/null

# 1. The whole goal over TLS.
printf '%s\n' 'asm comf' >"$tmp/goal.txt"
# (request-timeout 20 s: on a loaded machine a step slower than the
# shipped 10 s would be run again; this test is about the links.)
run_or_fail "asm comf over TLS" "$darwin" launch --deployment "$dep" \
  --script "$tmp/goal.txt" "${memory[@]}" --darwin.request-timeout=20s \
  --darwin.net.tls-dir="$tmp/certs" </dev/null
need_text "listens for its peers on 127.0.0.1:$port2 (TLS, certificates in" \
  "$tmp/run.out"
need_text "observer: asm comf done" "$tmp/run.out"

# 2. action with a certificate of another CA, then with none: the nodes
# that dial it say why it cannot join; their own link stays up.
node() { # NAME LOG OPTIONS...
  local name=$1 log=$2
  shift 2
  "$darwin" run --deployment "$dep" --node "$name" --wait "${memory[@]}" \
    "$@" </dev/null >"$log" 2>&1 &
  on_exit="${on_exit:+$on_exit; }kill $! 2>/dev/null"
}
# (--log-level debug: each dial is logged, so the test waits for retries,
# not for a time.)
node perception "$tmp/p.log" --darwin.net.tls-dir="$tmp/certs" --log-level debug
node cognition "$tmp/c.log" --darwin.net.tls-dir="$tmp/certs" --log-level debug
node action "$tmp/a.log" --darwin.net.tls-dir="$tmp/other"
action=$!
wait_count 1 "peer 'perception' up" "$tmp/c.log"
wait_count 1 "the TLS handshake failed - its certificate and this node's must come from the same CA" \
  "$tmp/p.log"
wait_count 1 "the TLS handshake failed" "$tmp/c.log"
# Both dial action again after their refused handshake (5 s later: many
# heartbeats on the good link meanwhile).
wait_count 2 "dialing peer 'action'" "$tmp/p.log"
wait_count 2 "dialing peer 'action'" "$tmp/c.log"
refuse_text "peer 'action' up" "$tmp/p.log"
refuse_text "peer 'action' up" "$tmp/c.log"
# (CAF's TLS sessions would drop the good link at each heartbeat after a
# failed handshake: actors/directory.cpp clears OpenSSL's error queue.)
refuse_text "lost" "$tmp/c.log"
kill "$action"
wait "$action" || true
node action "$tmp/a2.log"
action=$!
wait_count 1 "(plain TCP)" "$tmp/a2.log"
# Two more dials of each at the plain node: the first of them refused.
seen=$(grep -acF "dialing peer 'action'" "$tmp/c.log")
wait_count $((seen + 2)) "dialing peer 'action'" "$tmp/c.log"
seen=$(grep -acF "dialing peer 'action'" "$tmp/p.log")
wait_count $((seen + 2)) "dialing peer 'action'" "$tmp/p.log"
refuse_text "peer 'action' up" "$tmp/c.log"
refuse_text "peer 'perception' up" "$tmp/a2.log"
kill "$action"
wait "$action" || true

# 3. Certificate files that cannot be this node's: it does not start.
refuse_start() { # TEXT DIR
  if "$darwin" run --deployment "$dep" --node action --darwin.net.tls-dir="$2" \
    </dev/null >"$tmp/bad.out" 2>&1; then
    echo "FAIL: action started with the certificates in $2"
    exit 1
  fi
  need_text "$1" "$tmp/bad.out"
}
mkdir "$tmp/mixed"
cp "$tmp/certs/ca.pem" "$tmp/mixed/"
cp -p "$tmp/other/action.pem" "$tmp/other/action.key" "$tmp/mixed/"
refuse_start "action.pem does not verify against the CA" "$tmp/mixed"
cp -p "$tmp/certs/cognition.pem" "$tmp/mixed/action.pem"
cp -p "$tmp/certs/cognition.key" "$tmp/mixed/action.key"
refuse_start "action.pem is the certificate of node 'cognition', not 'action'" \
  "$tmp/mixed"
cp -p "$tmp/certs/action.pem" "$tmp/mixed/action.pem"
refuse_start "action.key is not the key of" "$tmp/mixed"
rm "$tmp/mixed/action.key"
refuse_start "action.key does not exist (make the files with 'darwin certs')" \
  "$tmp/mixed"
cp -p "$tmp/certs/action.key" "$tmp/mixed/action.key"
chmod 644 "$tmp/mixed/action.key"
refuse_start "action.key is readable by others: chmod 600" "$tmp/mixed"

# 4. Beyond loopback only over TLS, or when told.
if "$darwin" run --deployment "$dep" --node action --darwin.net.host=0.0.0.0 \
  </dev/null >"$tmp/any.out" 2>&1; then
  echo "FAIL: action listened on 0.0.0.0 without TLS"
  exit 1
fi
need_text "darwin.net.host 0.0.0.0 is not a loopback address: a node listens beyond loopback only over TLS" \
  "$tmp/any.out"
sed "s/^host=\"127.0.0.1\"/host=\"10.1.2.3\"/" "$dep" >"$tmp/far.ini"
if "$darwin" run --deployment "$tmp/far.ini" --node action \
  --darwin.net.host=127.0.0.1 </dev/null >"$tmp/far.out" 2>&1; then
  echo "FAIL: action dialed 10.1.2.3 without TLS"
  exit 1
fi
need_text "is at 10.1.2.3, not a loopback address: links beyond loopback use TLS" \
  "$tmp/far.out"
echo "tls_test: $passed checks passed"
