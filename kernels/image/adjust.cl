// Colour adjustments of a pixel's tones (image/tones.clh): contrast about mid-grey and brightness,
// then (colour) saturation about the luminance, then gamma on positive values, by tones_pow
// (image/tones.clh: PoCL's pow, and its exp2 and log2 on vectors, are calls).
// include/volart/image_passes.hpp (Adjust) documents it.
#include "image/tones.clh"

__kernel void adjust(__global float* buffer, int pixels, float brightness, float contrast,
                     float saturation, float inv_gamma) {
    const int i = get_global_id(0);
    if (i >= pixels) return;
    tones v = (TONES_AT(buffer, i) - 0.5f) * contrast + 0.5f + brightness;
#if CHANNELS == 4
    const float l = dot(v, (float3)(0.2126f, 0.7152f, 0.0722f));
    v = l + saturation * (v - l);
#endif
    const tones g = tones_pow(v, inv_gamma);
    TONES_STORE(v > 0.0f ? g : v, buffer, i);
}
