// Tone quantisation: each float i of the buffer (pixel i / CHANNELS, channel i % CHANNELS) that is
// one of the first `quantised` channels (colour: R, G, B, not A), clamped to [0, 1], falls into
// one of `levels` equal bands and shows as band / (levels - 1); NaN stays NaN. One float a
// work-item, a straight-line body (CHANNELS a build option) that PoCL runs 8 or 16 to an
// instruction.
// include/volart/image_passes.hpp (Posterize) documents it.
__kernel void posterize(__global float* buffer, int count, int quantised, int levels) {
    const int i = get_global_id(0);
    if (i >= count) return;
    const float v = buffer[i];
    const float band = fmin(floor(clamp(v, 0.0f, 1.0f) * (float)levels), (float)(levels - 1));
    buffer[i] = (i % CHANNELS) < quantised && !isnan(v) ? band / (float)(levels - 1) : v;
}
