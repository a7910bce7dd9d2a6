#!/usr/bin/env bash
# Makes docs/gallery/fig10_pen_and_ink.png as the paper's Figure 10 shows it: the pen-and-ink
# image large, beside the buffers it was painted from, small: depth (near bright), normals
# (0.5 + N/2), shade, and the vertical and horizontal curvature of depth (grey 0, lighter where
# the surface bends away from the viewer, saturating at 1/30 per mm).
# Usage: docs/gallery/fig10_panel.sh OUT_DIR   (OUT_DIR holds fig10_pen_and_ink.png and .exr from
#        volart render examples/scenes/fig10_pen_and_ink.json -o OUT_DIR)
set -euo pipefail
out="$1"
exr="$out/fig10_pen_and_ink.exr"
small=102
panel="$(dirname "$0")/fig10_pen_and_ink.png"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
thumb() { oiiotool "$exr" --ch "R=$1,G=$2,B=$3" "${@:5}" --clamp:min=0:max=1 --resize ${small}x${small} -o "$tmp/$4.png"; }
thumb Z Z Z depth --mulc -1 --addc 640 --divc 190
thumb N.X N.Y N.Z normal --mulc 0.5 --addc 0.5
thumb shade shade shade shade
thumb curv_v curv_v curv_v curv_v --mulc 15 --addc 0.5
thumb curv_h curv_h curv_h curv_h --mulc 15 --addc 0.5
oiiotool --create 620x512 3 --fill:color=1,1,1 620x512 -o "$tmp/panel.png"
oiiotool "$out/fig10_pen_and_ink.png" "$tmp/panel.png" --paste +0+0 -o "$tmp/panel.png"
y=0
for b in depth normal shade curv_v curv_h; do
    oiiotool "$tmp/$b.png" "$tmp/panel.png" --paste +516+$y -o "$tmp/panel.png"
    y=$((y + small))
done
cp "$tmp/panel.png" "$panel"
echo "wrote $panel"
