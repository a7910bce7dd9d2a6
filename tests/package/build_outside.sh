#!/usr/bin/env bash
# Installs the build in BUILD_DIR under a fresh prefix (`cmake --install --prefix`), builds the
# outside project tests/package against it with find_package(volart), runs it on CT, and runs the
# installed CLI, which must find its image module under the prefix.
# Usage: build_outside.sh BUILD_DIR SOURCE_DIR CT.nrrd
set -euo pipefail
build="$1" source="$2" ct="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
test -f "$prefix/include/volart/render.hpp"
test -x "$prefix/bin/volart"
cmake -S "$source/tests/package" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" -DMINIMAL_RENDER_SOURCE="$source/examples/minimal_render.cpp" \
      -DVOLART_DEFAULT_CT="$ct" > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
module="$(find "$prefix" -name 'libvolart_image_io.so')"
VOLART_IMAGE_MODULE="$module" "$work/build/minimal_render" "$ct" "$work/minimal.png"
test -s "$work/minimal.png"
# The installed CLI loads the module from bin/../lib/volart, although this prefix is not the one
# the build was configured with (glibc's LD_DEBUG maps each file it loads).
LD_DEBUG=files "$prefix/bin/volart" render -o "$work/out" > "$work/render.log" 2> "$work/ld.log"
test -s "$work/out/default.png"
grep -q "file=$prefix/lib.*/volart/libvolart_image_io.so .*generating link map" "$work/ld.log" ||
    { echo "the installed CLI did not load $module"; grep image_io "$work/ld.log"; exit 1; }
echo "outside project built and run against $prefix"
