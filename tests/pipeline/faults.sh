#!/bin/sh
# Faults a CLI run must survive (issue 15, docs/reliability.md): a full disk (a small tmpfs), a
# read-only output folder, SIGKILL in the middle of a write, and two processes writing the same
# output with one fresh kernel cache. Each must leave the previous file or the complete new one,
# never a partial file or a stray temporary, and a failure must say what happened.
# Usage: faults.sh VOLART SCRATCH_FOLDER
set -eu
volart=$1
work=$2
prev=$work/previous
fail() {
    echo "FAIL: $*" >&2
    exit 1
}
no_strays() {
    strays=$(find "$1" -name '.*.partial-*')
    [ -z "$strays" ] || fail "stray temporaries in $1: $strays"
}
same() { cmp -s "$1" "$2" || fail "$1 changed"; }

# A full disk: a 3 MiB tmpfs holding the previous PNG and EXR (2.4 MB), so that the new EXR does
# not fit. Run by this script in a mount namespace of its own, so that the tmpfs goes with it. (A
# file-size limit is no stand-in: PoCL's LLVM, writing temporaries of its own, aborts the process.)
full_disk() {
    out=$work/full
    mount -t tmpfs -o size=3m tmpfs "$out"
    cp "$prev/default.png" "$prev/default.exr" "$out/"
    if "$volart" render -o "$out" >"$work/full.log" 2>&1; then
        fail "the render onto a full disk succeeded"
    fi
    grep -q "No space left on device" "$work/full.log" || fail "no reason given: $(cat "$work/full.log")"
    grep -q "default\.\(png\|exr\)" "$work/full.log" || fail "the file is not named: $(cat "$work/full.log")"
    same "$out/default.png" "$prev/default.png"
    same "$out/default.exr" "$prev/default.exr"
    no_strays "$out"
}
if [ -n "${FAULTS_FULL_DISK:-}" ]; then
    full_disk
    exit 0
fi

rm -rf "$work"
mkdir -p "$work"
# A first render: the previous result, and the default scene's kernels in the cache.
"$volart" render -o "$prev" >/dev/null

echo "# a full disk"
mkdir "$work/full"
if unshare -m sh -c "mount -t tmpfs -o size=1m tmpfs '$work/full'" 2>/dev/null; then
    FAULTS_FULL_DISK=1 unshare -m sh "$0" "$volart" "$work"
else
    echo "# skipped: no tmpfs can be mounted here (not root, or no mount namespaces)"
fi

echo "# a read-only output folder"
out=$work/readonly
mkdir "$out"
chmod 555 "$out"
# root writes anywhere: without the capabilities that override permissions it is any other user
drop=""
[ "$(id -u)" -ne 0 ] || drop="setpriv --bounding-set=-dac_override,-dac_read_search --inh-caps=-all"
if $drop "$volart" render -o "$out" >"$work/readonly.log" 2>&1; then
    fail "the render into a read-only folder succeeded"
fi
grep -q "Permission denied" "$work/readonly.log" || fail "no reason given: $(cat "$work/readonly.log")"
[ -z "$(ls -A "$out")" ] || fail "the read-only folder holds $(ls -A "$out")"
chmod 755 "$out"

echo "# SIGKILL in the middle of writing a volume (the default scene's, 14 MB of gzip: about 1 s)"
out=$work/killed
mkdir "$out"
generate() { "$volart" model -o "$out/v.nrrd"; }
generate >/dev/null
cp "$out/v.nrrd" "$work/v_complete.nrrd"
left=0
for delay in 0.3 0.5 0.7 0.9 1.1 1.3; do
    generate >/dev/null 2>&1 &
    pid=$!
    sleep "$delay"
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    # the previous file or the complete new one (the same bytes: renders are deterministic)
    same "$out/v.nrrd" "$work/v_complete.nrrd"
    [ -z "$(find "$out" -name '.*.partial-*')" ] || left=$((left + 1))
done
echo "# $left of 6 kills left a temporary behind; the next run removes them"
generate >/dev/null
same "$out/v.nrrd" "$work/v_complete.nrrd"
no_strays "$out"

echo "# two processes write the same output, with one fresh kernel cache"
out=$work/shared
export POCL_CACHE_DIR="$work/fresh-cache"
"$volart" render -o "$out" >"$work/shared1.log" 2>&1 &
first=$!
"$volart" render -o "$out" >"$work/shared2.log" 2>&1 || fail "the second render: $(cat "$work/shared2.log")"
wait "$first" || fail "the first render: $(cat "$work/shared1.log")"
same "$out/default.png" "$prev/default.png"
same "$out/default.exr" "$prev/default.exr"
no_strays "$out"
echo "all faults survived"
