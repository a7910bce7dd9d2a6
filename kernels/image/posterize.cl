// Tone quantisation: each float i of the buffer (pixel i / CHANNELS, channel i % CHANNELS) that is
// one of the first `quantised` channels (colour: R, G, B, not A), clamped to [0, 1], falls into
// one of `levels` equal bands and shows as band / (levels - 1); NaN stays NaN. Four floats a
// work-item in float4 built-ins (CHANNELS a build option): one float a work-item ran at a quarter
// of a copy's bandwidth on AVX2, this at about half. The last work-item takes the tail.
// include/volart/image_passes.hpp (Posterize) documents it.
inline float4 quantised4(float4 v, int4 channel, int quantised, int levels) {
    // Clamped to [0, 1], the band's truncation is its floor.
    const float4 band = fmin(convert_float4(convert_int4(clamp(v, 0.0f, 1.0f) * (float)levels)),
                             (float)(levels - 1));
    return select(band / (float)(levels - 1), v, channel >= (int4)(quantised) | isnan(v));
}

__kernel void posterize(__global float* buffer, int count, int quantised, int levels) {
    const int i = get_global_id(0), at = 4 * i;
    const int4 channel = ((int4)(at) + (int4)(0, 1, 2, 3)) % CHANNELS;
    if (at + 4 <= count) {
        vstore4(quantised4(vload4(i, buffer), channel, quantised, levels), i, buffer);
    } else {
        for (int k = at; k < count; ++k)
            buffer[k] = quantised4((float4)(buffer[k]), (int4)(k % CHANNELS), quantised, levels).x;
    }
}
