#!/usr/bin/env bash
# Installs the build into a scratch prefix, then configures, builds and runs a project that uses
# find_package(strata) — what a user of the installed library does: the engine example (linked
# with strata::logic) and a program that includes the umbrella header and calls into every
# installed layer (strata::logic, ilp, prob, plan, domain, perception).
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
cmake -S "$src/tests/install/consumer" -B "$work/build" "${gen[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DEXAMPLE="$src/tools/examples/engine_example.cpp" -DALL_LAYERS="$src/tests/umbrella/all_layers.cpp" \
  > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
"$work/build/consumer"
"$work/build/all_layers"
