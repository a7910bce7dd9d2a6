#!/bin/sh
# Runs the Catch suites again and again on fresh random seeds at random lane widths, to find the
# seeds on which a comparison with a reference fails (a tolerance or an ambiguity rule too tight)
# before CI draws one. Each failure is printed with the command that replays it, and its log is
# kept in build/seed-sweep/. Not part of the test command: a round of the seven suites takes
# about 2.5 minutes on a 2-core machine.
# Usage: tests/seed_sweep.sh [ROUNDS] [SUITE...]   (default 8 rounds of every suite; the suites
#        as paths under build/tests, e.g. test_model io/test_io). Exits 1 if any run failed, 2 on
#        bad arguments.
set -eu
cd "$(dirname "$0")/.."
root=$PWD
rounds=${1:-8}
[ $# -gt 0 ] && shift
case $rounds in
'' | *[!0-9]*) echo "seed_sweep: ROUNDS must be a whole number, got '$rounds'" >&2 && exit 2 ;;
esac
suites=${*:-"test_model test_render test_image test_distance test_pipeline io/test_io test_core"}
for s in $suites; do
    if [ ! -x "build/tests/$s" ]; then
        echo "seed_sweep: no suite build/tests/$s (build it first)" >&2
        exit 2
    fi
done
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$root/build/pocl-cache}"
mkdir -p build/seed-sweep
failed=0
round=1
while [ "$round" -le "$rounds" ]; do
    for s in $suites; do
        # Four random bytes: the seed, and the lanes (1, 4, 8 or 16) for filters and rays.
        bytes=$(od -An -N5 -tu1 /dev/urandom)
        seed=$(echo "$bytes" | awk '{printf "%.0f", (($1 * 256 + $2) * 256 + $3) * 256 + $4}')
        lanes=$(echo "$bytes" | awk '{split("1 4 8 16", w, " "); print w[$5 % 4 + 1]}')
        log="build-seed-sweep-$$.log"
        env="VOLART_TEST_SEED=$seed VOLART_FILTER_LANES=$lanes VOLART_RAY_LANES=$lanes"
        replay="(cd build/tests && $env ./$s)"
        if (cd build/tests && VOLART_TEST_SEED=$seed VOLART_FILTER_LANES=$lanes \
            VOLART_RAY_LANES=$lanes "./$s" >"$root/build/seed-sweep/$log" 2>&1); then
            echo "round $round $(basename "$s") seed $seed lanes $lanes: passed"
            rm -f "build/seed-sweep/$log"
        else
            kept="build/seed-sweep/$(basename "$s")-$seed-lanes$lanes.log"
            mv "build/seed-sweep/$log" "$kept"
            echo "round $round $(basename "$s") seed $seed lanes $lanes: FAILED ($kept)"
            echo "    replay: $replay"
            failed=1
        fi
    done
    round=$((round + 1))
done
exit $failed
