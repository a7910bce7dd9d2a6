#!/bin/sh
# Renders each scene twice, in two processes, and checks that the PNG and EXR bytes are the same.
# Usage: determinism.sh VOLART WORKDIR SCENE...
set -eu
volart=$1 work=$2
shift 2
rm -rf "$work"
for scene in "$@"; do
    "$volart" render "$scene" -o "$work/first" > /dev/null
    "$volart" render "$scene" -o "$work/second" > /dev/null
done
for f in "$work"/first/*; do
    cmp "$f" "$work/second/$(basename "$f")"
done
echo "$# scenes rendered twice: the same bytes ($(ls "$work/first" | wc -l) files)"
