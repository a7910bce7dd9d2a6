#!/bin/sh
# volart animate as a scheduler runs it: the sequence in two halves, as two processes at once,
# gives the frames of one run, byte for byte; a frame lost in between is rendered again and
# nothing else is (resume). Usage: animate_shared.sh VOLART SCENE WORKDIR
set -eu
volart=$1 scene=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
"$volart" animate "$scene" -o "$work/one" --quiet
"$volart" animate "$scene" -o "$work/halves" --frames 0-3 --quiet &
first=$!
"$volart" animate "$scene" -o "$work/halves" --frames 4- --quiet &
second=$!
wait "$first"
wait "$second"
count=0
for f in "$work"/one/*; do
    cmp "$f" "$work/halves/$(basename "$f")"
    count=$((count + 1))
done
[ "$count" -eq 16 ] || { echo "expected 8 frames of PNG and EXR, found $count files"; exit 1; }
[ "$(ls "$work/halves" | wc -l)" -eq 16 ] || { echo "the halves wrote other files"; exit 1; }
rm "$work/halves/blobs_0005.exr"
"$volart" animate "$scene" -o "$work/halves" --frames 1-7:2 > "$work/resume.txt"
cat "$work/resume.txt"
grep -q "^1 frames rendered, 3 written before and skipped" "$work/resume.txt"
for f in "$work"/one/*; do cmp "$f" "$work/halves/$(basename "$f")"; done
echo "halves and resume match one run"
