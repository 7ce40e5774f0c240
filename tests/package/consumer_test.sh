#!/usr/bin/env bash
# The installed package from a program of its own: `cmake --install` of this build into a clean
# prefix, then examples/consumer configured with find_package(skymbd) against that prefix only,
# built, and run (a pendulum built in code; it checks its period against the closed form); the
# Python package from the prefix too.
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 source=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
step() {  # runs a step, its output kept in a log and shown when it fails
  local name=$1; shift
  if ! "$@" > "$work/$name.log" 2>&1; then
    echo "consumer_test: $name failed:"; cat "$work/$name.log"; exit 1
  fi
}
step install cmake --install "$build" --prefix "$work/prefix"
test -f "$work/prefix/include/skymbd/skymbd.hpp"
test -f "$work/prefix/lib/cmake/skymbd/skymbdConfig.cmake" || test -f "$work/prefix/lib64/cmake/skymbd/skymbdConfig.cmake" ||
  { ls -R "$work/prefix" | head -40; exit 1; }
step configure cmake -S "$source/examples/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
step build cmake --build "$work/consumer"
"$work/consumer/pendulum"
# the installed CLI runs from the prefix too
"$work/prefix/bin/skymbd" --version
# the installed Python package, when the build has one: imported from the prefix alone (its
# RPATH finds the prefix's libskymbd.so), and the Python example run against it
pkg=$(find "$work/prefix" -path '*dist-packages/skymbd/__init__.py' | head -1)
if [ -n "$pkg" ]; then
  pydir=$(dirname "$(dirname "$pkg")")
  (cd "$work" && env -u PYTHONPATH PYTHONPATH="$pydir" /usr/bin/python3 -c "
import skymbd, sys
assert skymbd.__file__.startswith('$work/prefix'), skymbd.__file__
print('python:', skymbd.load('$source/examples/fourbar.yaml'))")
  (cd "$work" && PYTHONPATH="$pydir" /usr/bin/python3 "$source/examples/python/pendulum.py")
fi
