// Tone quantisation: each float i of the buffer (pixel i / CHANNELS, channel i % CHANNELS) that is
// one of the first TONES channels (colour: R, G, B, not A), clamped to [0, 1], falls into one of
// `levels` equal bands and shows as band / (levels - 1); NaN stays NaN. LANES floats a work-item
// (CHANNELS, TONES and LANES build options, the buffer one row of `count` floats): four floats a
// work-item in float4 ran at about half a copy's bandwidth on AVX2.
// include/volart/image_passes.hpp (Posterize) documents it.
#include "common/lanes.clh"

__kernel void posterize(__global float* buffer, int count, int levels) {
    const int at = (int)get_global_id(0) * LANES;
    if (at >= count) return;
    const int floats = min(count - at, LANES);
    const vfloat v = row_load(buffer, (size_t)at, floats);
    const vint channel = (VTOINT(VLANE) + at) % CHANNELS;
    // Clamped to [0, 1], the band's truncation is its floor.
    const vfloat band =
        fmin(VTOFLOAT(VTOINT(clamp(v, 0.0f, 1.0f) * (float)levels)), (float)(levels - 1));
    row_store(VSELECT(band / (float)(levels - 1), v, channel >= TONES | VISNAN(v)), buffer,
              (size_t)at, floats);
}
