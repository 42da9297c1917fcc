#!/usr/bin/env bash
# 03 - the episodic memory: seed a memory directory from the shipped
# fuse-box memory, ask for plans through the actors, look at its versions,
# picture an episode and its recall, export it in the original's ASCII
# formats, import them back as a new version and roll back.
#
#   bash examples/03_memory.sh [BUILD_DIR]      (default: build)
#
# Writes build/demo/memory03/ (the memory), build/demo/memory03-png/ (the
# pictures) and build/demo/memory03-original/ (WMems77N.txt and friends).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
darwin="$build/actors/darwin"
mem="$build/demo/memory03"
rm -rf "$mem" "$build/demo/memory03-png" "$build/demo/memory03-original"
"$darwin" memory init --dir "$mem" --from fuse_box
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$mem" --script /dev/stdin <<'CONSOLE'
memory
plan asm comf in fuse stan
plan asm comf in fuse stan fbox
plan rea fuse in fuse
plan rea fbox
plan grsp fuse
quit
CONSOLE
"$darwin" memory show --dir "$mem"
"$darwin" memory plot --dir "$mem" --episode 1 --out "$build/demo/memory03-png"
"$darwin" memory export --dir "$mem" --to "$build/demo/memory03-original"
"$darwin" memory import --dir "$mem" \
  --episodes "$build/demo/memory03-original/episodes.txt" \
  --note "imported from the original's files"
"$darwin" memory list --dir "$mem"
"$darwin" memory use 1 --dir "$mem"
"$darwin" memory list --dir "$mem"
