#!/usr/bin/env bash
# 02 - the neural PMP over the original's text RPC: boot a node with the PMP
# on the iCub's learnt body schema, then replay the manual's session
# (section 6.3: "MICG (-350 80 80)" then "REA") with `darwin rpc pmp`, the
# counterpart of `yarp rpc /PMP/PMPreply:io`.
#
#   bash examples/02_pmp_rpc.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
port=${DARWIN_PMP_PORT:-10500}
# Execution over the RPC (MSIM 1) needs the node's token: AUTH, which
# `darwin rpc pmp --token-file` sends first.
mkdir -p "$build/demo"
token="$build/demo/rpc.token"
[ -f "$token" ] || (umask 077 && head -c 16 /dev/urandom | od -An -tx1 | tr -d ' \n' >"$token")
"$build/actors/darwin" run --deployment config/deployments/single_node.ini \
  --darwin.pmp.robot=icub --darwin.pmp.rpc-port="$port" \
  --darwin.memory.dir="$build/demo/memory02" \
  --darwin.pmp.rpc-token-file="$token" --wait </dev/null &
node=$!
trap 'kill -TERM $node 2>/dev/null || true; wait $node 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break
  sleep 0.1
done
echo "--- without the token, execution is refused:"
printf 'MSIM 1\n' | "$build/actors/darwin" rpc pmp --port "$port"
echo "--- the manual's session, with the token:"
"$build/actors/darwin" rpc pmp --port "$port" --token-file "$token" \
  < examples/02_pmp_session.txt
