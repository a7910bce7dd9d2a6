// Tone quantisation: each of the first `quantised` of a pixel's `channels` (colour: R, G, B, not
// A), clamped to [0, 1], falls into one of `levels` equal bands and shows as band / (levels - 1).
// NaN stays NaN. include/volart/image_passes.hpp (Posterize) documents it.
__kernel void posterize(__global float* buffer, int pixels, int channels, int quantised,
                        int levels) {
    const int i = get_global_id(0);
    if (i >= pixels) return;
    for (int c = 0; c < quantised; ++c) {
        const size_t at = (size_t)i * (size_t)channels + (size_t)c;
        const float v = clamp(buffer[at], 0.0f, 1.0f);
        const float band = fmin(floor(v * (float)levels), (float)(levels - 1));
        buffer[at] = isnan(buffer[at]) ? buffer[at] : band / (float)(levels - 1);
    }
}
