#!/bin/sh
# Builds the fuzz targets (the "fuzz" preset: clang-14, libFuzzer, ASan and UBSan) and runs each
# for SECONDS (default 60) from its seeds (tests/fuzz/corpus/TARGET, and the io tests' files in
# tests/io/data or the example scenes), the inputs it finds kept in build-fuzz/corpus. Exits non-zero on any finding
# (crash, sanitizer report, timeout, out of memory); libFuzzer writes the input as
# build-fuzz/crash-* (or timeout-*, oom-*): make it a test.
# Usage: tests/fuzz/run.sh [SECONDS] [TARGET...]   (targets: nrrd nifti vdb scene expression image)
# The mutations follow FUZZ_SEED (default 1, so that CI tries the same inputs each run and a
# finding is not left to chance; 0 for libFuzzer's own seed from the time).
# vdb's input is walked by volart before OpenVDB reads it (docs/reliability.md); OpenVDB's own
# leak on a corrupt tree is suppressed (lsan.supp), so its memory grows in long runs.
set -eu
cd "$(dirname "$0")/../.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
targets=${*:-nrrd nifti vdb scene expression image}
cmake --preset fuzz > /dev/null
for t in $targets; do cmake --build build-fuzz -j "$(nproc)" --target "fuzz_$t" > /dev/null; done
status=0
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp"
for t in $targets; do
    mkdir -p "build-fuzz/corpus/$t"
    echo "fuzz_$t: $seconds s"
    case $t in
        nrrd | nifti | vdb) seeds="../tests/fuzz/corpus/$t ../tests/io/data" ;;
        scene) seeds="../examples/scenes ../examples/image_stages ../tests/pipeline/data" ;;
        *) seeds="../tests/fuzz/corpus/$t" ;;
    esac
    # The image target's one suppressed leak (lsan.supp) is reported with OpenImageIO's frames
    # only when malloc stacks are unwound in full.
    unwind=1
    [ "$t" = image ] && unwind=0
    log="build-fuzz/fuzz_$t.log"
    # shellcheck disable=SC2086 # the seed folders are words
    if ! (cd build-fuzz && ASAN_OPTIONS="fast_unwind_on_malloc=$unwind" "./tests/fuzz/fuzz_$t" "corpus/$t" $seeds \
        -max_total_time="$seconds" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
        -print_final_stats=1 >"../$log" 2>&1); then
        status=1
        tail -n 60 "$log"
    fi
    grep -E "^#[0-9]+.*DONE|stat::number_of_executed_units|stat::peak_rss|ERROR|SUMMARY|Test unit written" "$log" | tail -n 6
done
# Any artifact fails the run (ls of several patterns fails when one matches nothing: one at a time).
for artifact in build-fuzz/crash-* build-fuzz/leak-* build-fuzz/timeout-* build-fuzz/oom-*; do
    [ -e "$artifact" ] && echo "finding: $artifact" && status=1
done
exit $status
