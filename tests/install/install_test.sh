#!/usr/bin/env bash
# The installable package: `cmake --install` into a fresh prefix gives the
# darwin binary (which finds the installed config/), libraries, headers and
# a package config; a consumer project builds against it with
# find_package(darwin) and runs; the shipped models are never rewritten in
# an installed tree.
#   install_test.sh BUILD_DIR
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
failed=0
check() { # check WHAT COMMAND...: run, report
  local what=$1
  shift
  if "$@" >"$tmp/out" 2>&1; then
    echo "ok   $what"
  else
    echo "FAIL $what"
    sed 's/^/     /' "$tmp/out" | tail -20
    failed=1
  fi
}
has() { grep -q -- "$1" "$tmp/out" || { echo "FAIL expected '$1' in:"; sed 's/^/     /' "$tmp/out" | tail -20; failed=1; }; }

check "cmake --install" cmake --install "$build" --prefix "$prefix"
for f in bin/darwin lib/libdarwin_io.a lib/libdarwin_neural.a \
         lib/libdarwin_messages.a lib/libdarwin_actors.a lib/libdarwin_pcl.so \
         include/darwin/neural/mlp/mlp.hpp include/darwin/io/robot/body_schema.hpp \
         include/darwin/messages/interfaces.hpp \
         lib/cmake/darwin/darwin-config.cmake \
         share/darwin/config/robots/tx90l/robot.json \
         share/darwin/config/deployments/single_node.ini; do
  [ -e "$prefix/$f" ] || { echo "FAIL not installed: $f"; failed=1; }
done

# What the package exports: Eigen's alignment, never darwin's CPU level;
# the libraries' headers, not the internal ones.
targets=$prefix/lib/cmake/darwin/darwin-targets.cmake
if grep -q -- "-march" "$targets"; then
  echo "FAIL the package exports -march:"; grep -n -- "-march" "$targets"; failed=1
else
  echo "ok   no -march in the exported targets"
fi
grep -q "EIGEN_MAX_STATIC_ALIGN_BYTES=32" "$targets" \
  && echo "ok   Eigen's alignment exported" \
  || { echo "FAIL EIGEN_MAX_ALIGN_BYTES=32 not exported"; failed=1; }
for f in include/darwin/actors/observer_internal.hpp \
         include/darwin/actors/cli/console_internal.hpp \
         include/darwin/actors/cli/cli.hpp; do
  [ -e "$prefix/$f" ] && { echo "FAIL installed: $f"; failed=1; }
done
[ -e "$prefix/include/darwin/actors/cli/console.hpp" ] \
  || { echo "FAIL not installed: the console's header"; failed=1; }

# The installed binary uses the installed config/, wherever the prefix is.
check "installed darwin --version" env -u DARWIN_CONFIG_DIR "$prefix/bin/darwin" --version
has "config: $prefix/share/darwin/config"
# ... and refuses to rewrite the models there.
env -u DARWIN_CONFIG_DIR "$prefix/bin/darwin" body-schema regenerate --robot tx90l \
  >"$tmp/out" 2>&1
rc=$?
[ $rc -eq 1 ] || { echo "FAIL regenerate in an installed tree exited $rc, not 1"; failed=1; }
has "give --out-dir"

# A consumer project: configure, build, run against the install tree.
check "consumer configures" cmake -S "$here/consumer" -B "$tmp/consumer" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release
check "consumer builds" cmake --build "$tmp/consumer"
check "consumer runs (installed config by DARWIN_CONFIG_DIR)" \
  env DARWIN_CONFIG_DIR="$prefix/share/darwin/config" "$tmp/consumer/consumer" tx90l
has "config $prefix/share/darwin/config"
has "tx90l: 500 samples"
has "forward kinematics here and in darwin: the same"
# Built without -march.
if grep -rq -- "-march" "$tmp/consumer/CMakeFiles/consumer.dir/flags.make"; then
  echo "FAIL the consumer was built with -march"; failed=1
fi
check "a TLS consumer's SSL_read is its own (darwin::tls_error_queue)" \
  "$tmp/consumer/tls_consumer"
has "SSL_read: this executable's"
# Installed beside darwin, the consumer finds the prefix's config by itself.
cp "$tmp/consumer/consumer" "$prefix/bin/"
check "consumer in PREFIX/bin finds PREFIX's config" \
  env -u DARWIN_CONFIG_DIR "$prefix/bin/consumer" tx90l
has "config $prefix/share/darwin/config"

[ $failed -eq 0 ] && echo "install: all checks passed"
exit $failed
