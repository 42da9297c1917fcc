#!/usr/bin/env bash
# The command line as a user meets it: every subcommand answers --help
# with its options (exit 0), --version works, an unknown flag exits 2
# naming it (and the closest valid one), a malformed number exits 2 naming
# the flag, a runtime error exits 1.
#   cli_test.sh DARWIN_EXECUTABLE
set -uo pipefail
darwin=$1
cd "$(dirname "$0")/../.."
# shellcheck source=tests/processes/lib.sh
source tests/processes/lib.sh
# (Its checks count failures and go on, to list every bad command at once.)
failed=0

# expect CODE PATTERN ARGS...: exit code CODE, PATTERN in stdout+stderr.
expect() {
  local code=$1 pattern=$2
  shift 2
  "$darwin" "$@" >"$tmp/out" 2>&1 </dev/null
  local rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -qF -- "$pattern" "$tmp/out"; then
    echo "FAIL: darwin $* -> exit $rc (wanted $code, output with '$pattern'):"
    sed 's/^/    /' "$tmp/out" | head -n 20
    failed=$((failed + 1))
  else
    passed=$((passed + 1))
  fi
}

for cmd in "" run rpc "rpc pmp" trace body-schema "body-schema generate" \
  "body-schema train" "body-schema evaluate" "body-schema import" \
  "body-schema export" "body-schema regenerate" memory "memory list" \
  "memory show" "memory use" "memory init" "memory export" "memory import" \
  "memory plot" "memory make-shipped" world "world show" "world render" \
  "world snapshot" "world record" calibrate "calibrate render" \
  "calibrate solve" controller-sim "body-schema synergy" robot \
  "robot init" pmp "pmp evaluate" launch certs "trace merge" options; do
  # shellcheck disable=SC2086
  expect 0 "Usage: darwin $cmd" $cmd --help
done
expect 0 "Usage: darwin memory" memory help
expect 0 "Usage: darwin [OPTIONS] SUBCOMMAND" help
expect 0 "--long-help" run --help
expect 0 "darwin 0." --version

expect 2 "Usage: darwin" # nothing at all: the help, as a usage error
expect 2 "unknown option '--bogus'" body-schema generate --bogus 3
expect 2 "unknown option '--bogus'" world show --bogus 3
expect 2 "did you mean '--seed'" world show --scene fuse_box --sede 3
expect 2 "did you mean '--deployment'" run --deploymnt x
expect 2 "did you mean '--deployment'" run --deploy x
expect 2 "unexpected argument 'lst' (did you mean 'list'?)" memory lst
expect 2 "unexpected argument 'frobnicate' (commands: run, launch" frobnicate
expect 2 "unknown node option '--darwin.world.seeed' (did you mean '--darwin.world.seed'?)" \
  run --darwin.world.seeed=3
expect 2 "unexpected argument 'extra'" trace a.jsonl --to mermaid b.md extra
expect 2 "--views" calibrate render --views abc --out "$tmp/c"
expect 2 "--port" rpc pmp --port 70000
expect 2 "--seed" world show --scene fuse_box --seed -1
expect 2 "--to" trace a.jsonl --to png b
expect 2 "--robot is required" body-schema generate --samples 3 --out x
expect 2 "nothing to import" memory import --dir "$tmp/m"
expect 2 "A subcommand is required" memory
# Deployments of several nodes: the node is asked for, and named.
expect 1 "describes 3 nodes (action, cognition, perception): run one with --node NAME" \
  run --deployment config/deployments/three_nodes.ini
expect 1 "has no node 'brain' (its nodes: action, cognition, perception)" \
  run --deployment config/deployments/three_nodes.ini --node brain
expect 1 "describes one node: --node is for a file with [node.NAME] sections" \
  run --deployment config/deployments/single_node.ini --node cell
expect 1 "describes one node: run it with 'darwin run --deployment" \
  launch --deployment config/deployments/single_node.ini
expect 2 "give FILE --to perfetto|mermaid OUT, or 'merge'" trace
printf '[darwin]\nrequest-timeout=5s\n[node.a]\nport=7001\nactors=["hubs"]\n[node.b]\nport=7001\nactors=["hubs"]\n' >"$tmp/twice.ini"
expect 1 "service 'hubs' is placed on node a and on node b" \
  run --deployment "$tmp/twice.ini" --node a
printf '[darwin]\nrequest-timeout=5s\n[node.a]\nport=7001\nactors=["hubs"]\noptions=["memory.bogus=1"]\n' >"$tmp/opt.ini"
expect 1 "[node.a] option 'memory.bogus=1': unknown option darwin.memory.bogus" \
  run --deployment "$tmp/opt.ini" --node a
# systemd units, one per node.
expect 0 "wrote $tmp/units/darwin-action.service" \
  launch --deployment config/deployments/three_nodes.ini --systemd "$tmp/units"
if grep -q "^Restart=on-failure" "$tmp/units/darwin-cognition.service" &&
  grep -q -- "--node cognition --wait" "$tmp/units/darwin-cognition.service"; then
  passed=$((passed + 1))
else
  echo "FAIL: the cognition unit:"
  cat "$tmp/units/darwin-cognition.service"
  failed=$((failed + 1))
fi

expect 1 "does not exist" memory list --dir "$tmp/nonexistent"
expect 1 "fuse_bux" world show --scene fuse_bux
expect 1 "cannot open deployment file" run --deployment "$tmp/none.ini"
expect 1 "no version 7" memory show 7 --dir config/memory/fuse_box
expect 0 "robot tx90l" world show --scene fuse_box --seed 2
printf '[darwin]\nactors=["hubs", "memory", "hubs"]\n' >"$tmp/twice.ini"
expect 1 "'hubs' twice" run --deployment "$tmp/twice.ini"
expect 1 "--darwin.max-restarts: '-3' is not a whole number >= 1" \
  run --deployment config/deployments/single_node.ini \
  --darwin.max-restarts=-3 --darwin.memory.dir="$tmp/mem"
sed 's/^max-restarts=5/max-restarts=-3/' config/deployments/single_node.ini \
  >"$tmp/negative.ini"
expect 1 "darwin.max-restarts = -3 is not a whole number >= 1" \
  run --deployment "$tmp/negative.ini" --darwin.memory.dir="$tmp/mem"
expect 1 "'-1' is not a whole number from 0 to 65535" \
  run --deployment config/deployments/single_node.ini \
  --darwin.pmp.rpc-port=-1 --darwin.memory.dir="$tmp/mem"

# A new robot: init drafts a robot.json that loads, refuses to overwrite
# it, and names a URDF it cannot read; pmp evaluate judges reaches (the
# URDF's own, without a model here), refuses another robot's model and a
# robot.json with a misspelt key.
expect 1 "cannot read URDF file" robot init --urdf "$tmp/none.urdf" --out "$tmp/r"
expect 0 "7 joints (link0 -> tcp)" robot init --urdf examples/robots/panda7.urdf \
  --out "$tmp/panda7" --samples 20000
expect 1 "exists: give --force" robot init --urdf examples/robots/panda7.urdf \
  --out "$tmp/panda7"
expect 0 "within 1 mm of the target:     100.0 %" pmp evaluate \
  --robot "$tmp/panda7" --urdf --targets 5
expect 1 "is for robot 'rx130b', not 'tx90l'" pmp evaluate --robot tx90l \
  --model config/robots/rx130b/body_schema.json --targets 5
expect 2 "--targets" pmp evaluate --robot tx90l --targets 0
sed 's/"sample_margin_m"/"sample_margin"/' "$tmp/panda7/robot.json" >"$tmp/panda7/typo.json"
expect 1 'did you mean "sample_margin_m"' pmp evaluate \
  --robot "$tmp/panda7/typo.json" --urdf --targets 5

# The log: a level by name, a file that must be somewhere real, node
# events in it while console replies stay on stdout.
expect 2 "--log-level: loud not in" world show --scene fuse_box --log-level loud
expect 1 "there is no folder '$tmp/nowhere'" \
  world show --scene fuse_box --log-file "$tmp/nowhere/x.log"
[ ! -e "$tmp/nowhere" ] || { echo "FAIL --log-file made a folder"; failed=$((failed + 1)); }
echo status | "$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$tmp/mem" --log-file "$tmp/node.log" >"$tmp/stdout" 2>/dev/null
if grep -q "info    darwin node 'cell' up with" "$tmp/node.log" &&
   grep -q "memory: " "$tmp/stdout" && ! grep -q "up with" "$tmp/stdout"; then
  passed=$((passed + 1))
else
  echo "FAIL run --log-file: node events in the file, replies on stdout"
  failed=$((failed + 1))
fi
# The PMP RPC: the third wrong AUTH of a connection closes it (#38 S14).
(umask 077 && printf 'a-token-of-sixteen-or-more\n' >"$tmp/rpc.token")
read -r rpc_port <<<"$(free_ports 1)"
"$darwin" run --deployment config/deployments/single_node.ini \
  --darwin.memory.dir="$tmp/mem" --darwin.pmp.rpc-port="$rpc_port" \
  --darwin.pmp.rpc-token-file="$tmp/rpc.token" --wait </dev/null \
  >"$tmp/rpc.log" 2>&1 &
rpc_node=$!
on_exit="kill $rpc_node 2>/dev/null"
address=$(listen_address "PMP text RPC on" "$tmp/rpc.log")
exec 5<>"/dev/tcp/${address%:*}/${address##*:}"
for k in 1 2 3; do
  printf 'AUTH wrong-%s\n' "$k" >&5
  read -r reply <&5 || reply="(closed)"
done
if [[ $reply == *"3 wrong tokens: connection closed"* ]] && ! read -r -t 10 _ <&5; then
  passed=$((passed + 1))
else
  echo "FAIL pmp rpc: the third wrong AUTH answered '$reply' and did not close"
  failed=$((failed + 1))
fi
exec 5<&- 5>&-
kill $rpc_node 2>/dev/null
wait $rpc_node 2>/dev/null || true
on_exit=""
echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
