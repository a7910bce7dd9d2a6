#!/usr/bin/env bash
# Makes the gallery's turntables (docs/animation.md): the 36 frames of fig5c_cvg_carving.json and
# of ct_head_hypertexture_fire.json rendered by volart animate at their full size, then each as a
# small GIF (fig5c_turntable.gif, fire_turntable.gif) and every third frame of both as one
# contact sheet (turntables.png). Needs ffmpeg and oiiotool.
# Usage: docs/gallery/turntables.sh VOLART FRAMES_DIR   (e.g. build/volart /tmp/frames)
set -euo pipefail
volart="$1"
frames="$2"
here="$(cd "$(dirname "$0")" && pwd)"
scenes="$here/../../examples/scenes"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
sheet=()
for pair in fig5c_cvg_carving:fig5c_turntable ct_head_hypertexture_fire:fire_turntable; do
    scene="${pair%%:*}" gif="${pair##*:}"
    "$volart" animate "$scenes/$scene.json" -o "$frames/$scene"
    # 224 pixels wide, one palette of 64 colours for the sequence (the repository stays lean), 12
    # frames a second (the scenes' fps).
    ffmpeg -nostdin -y -loglevel error -framerate 12 -i "$frames/$scene/${scene}_%04d.png" \
        -filter_complex "scale=224:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64:stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle" \
        -loop 0 "$here/$gif.gif"
    echo "wrote $here/$gif.gif"
    for k in $(seq 0 3 33); do
        oiiotool "$frames/$scene/${scene}_$(printf %04d "$k").png" --resize 160x160 \
            -o "$tmp/${scene}_$k.png"
        sheet+=("$tmp/${scene}_$k.png")
    done
done
oiiotool "${sheet[@]}" --mosaic:pad=2 12x2 -o "$here/turntables.png"
echo "wrote $here/turntables.png"
