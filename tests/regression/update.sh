#!/bin/sh
# Makes or changes regression references (tests/regression/references/<scene>.png) from this
# build's renders: the named scenes, or all of examples/scenes. Look at every image it writes, and
# commit them with the reason they changed.
# Usage: tests/regression/update.sh BUILD_DIR [SCENE_NAME...]
set -eu
build=$1
shift
here=$(cd "$(dirname "$0")" && pwd)
scenes="$here/../../examples/scenes"
mkdir -p "$here/references"
if [ $# -eq 0 ]; then
    set -- $(cd "$scenes" && ls *.json | sed 's/\.json$//')
fi
for name in "$@"; do
    POCL_CACHE_DIR="$build/pocl-cache" "$build/tests/regression/regression_render" \
        "$scenes/$name.json" "$here/references/$name.png" 0 --update
done
