#!/usr/bin/env bash
# 09 - the cell over three nodes (docs/distribution.md): perception (world,
# vision, opc), cognition (hubs, memory, observer) and action (pmp,
# robot_io, grasp, align) as three processes on this machine, started by
# `darwin launch`; `asm comf` at cognition's console with its trace per
# node, merged into one timeline; the same over TLS with certificates from
# `darwin certs`; and the systemd units for several machines.
#
#   bash examples/09_nodes.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
out="$build/demo/nodes09"
dep=config/deployments/three_nodes.ini
rm -rf "$out"
mkdir -p "$out"
printf '%s\n' 'asm comf' peers >"$out/goal.txt"

echo "== asm comf over three processes (the other nodes' lines as 'NODE | ...')"
"$darwin" launch --deployment "$dep" --script "$out/goal.txt" \
  --darwin.memory.dir="$out/memory" --traces "$out/traces" --logs "$out/logs"
echo "== one timeline of the three traces"
"$darwin" trace merge "$out/traces/cognition.jsonl" \
  "$out/traces/perception.jsonl" "$out/traces/action.jsonl" \
  --out "$out/merged.jsonl"
"$darwin" trace "$out/merged.jsonl" --to perfetto "$out/merged.json"
"$darwin" trace "$out/merged.jsonl" --goal 1 --to mermaid "$out/goal.md"
echo "   open $out/merged.json in ui.perfetto.dev (a process per node)"

echo "== the same over TLS: a CA and a certificate per node"
"$darwin" certs --deployment "$dep" --out "$out/certs"
"$darwin" launch --deployment "$dep" --script "$out/goal.txt" \
  --darwin.memory.dir="$out/memory" --darwin.net.tls-dir="$out/certs" \
  --logs "$out/logs" 2>&1 | grep -E "TLS|done|peer"

echo "== for several machines: one systemd unit per node"
"$darwin" launch --deployment "$dep" --systemd "$out/units"
sed -n '/^\[Service\]/,/^$/p' "$out/units/darwin-action.service"
