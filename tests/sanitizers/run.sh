#!/bin/sh
# The test suites under AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer: the fuzz
# preset's build (build-fuzz/: clang-14, every object sanitized) of the Catch suites, which hold the
# kernel, io, error and pipeline labels' cases, each run once at the device's own lanes ([slow]
# cases left out). The OpenCL runtime's own leaks and reports in other projects' headers are
# suppressed (lsan.supp, ubsan.supp: nothing of volart's). Exits non-zero on a failed case or any
# sanitizer report; the log of a failing suite is printed.
# Usage: tests/sanitizers/run.sh   (POCL_CACHE_DIR: the kernel cache, build/pocl-cache by default)
set -eu
cd "$(dirname "$0")/../.."
root=$PWD
suites="io/test_io test_core test_model test_image test_distance test_render test_pipeline"
cmake --preset fuzz >/dev/null
targets=""
for s in $suites; do targets="$targets $(basename "$s")"; done
# shellcheck disable=SC2086 # the targets are words
cmake --build build-fuzz -j "$(nproc)" --target $targets >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$root/build/pocl-cache}"
export ASAN_OPTIONS=detect_leaks=1
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/tests/sanitizers/ubsan.supp"
# LeakSanitizer's own stop-the-world tracer sometimes dies at exit while the runtime's worker
# threads wind down ("Tracer caught signal 11", google/sanitizers#1353): a crash of the checker, not
# a leak report. Such a run is made again, at most twice, so the leak check still runs to the end.
run_suite() {
    tries=0
    while :; do
        (cd build-fuzz/tests && "./$1" "~[slow]" >"$root/$2" 2>&1) && return 0
        grep -q "^Tracer caught signal" "$2" && [ "$tries" -lt 2 ] || return 1
        tries=$((tries + 1))
        echo "sanitized $(basename "$1"): LeakSanitizer's tracer crashed at exit; again ($tries)"
    done
}
status=0
for s in $suites; do
    log="build-fuzz/sanitized-$(basename "$s").log"
    start=$(date +%s)
    if run_suite "$s" "$log" &&
        ! grep -qE "runtime error:|ERROR: (Address|Leak)Sanitizer" "$log"; then
        echo "sanitized $(basename "$s"): $(grep -E "test cases" "$log" | tail -n 1) ($(($(date +%s) - start)) s)"
    else
        echo "sanitized $(basename "$s"): FAILED"
        cat "$log"
        status=1
    fi
done
exit $status
