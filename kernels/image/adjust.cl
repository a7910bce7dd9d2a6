// Colour adjustments of tones: contrast about mid-grey and brightness, then (colour) saturation
// about the luminance, then gamma on positive values by pixels_pow and pixels_pow4 (PoCL's pow,
// and its exp2 and log2 on vectors, are calls), skipped at gamma 1 (the powers take two thirds of
// the time).
// CHANNELS (a build option) is 4 for colour, whose R, G and B are tones and A coverage, or 1 for
// any other buffer, every float a tone. LANES pixels a work-item (image/pixels.clh), the buffer
// one row of `pixels`. include/volart/image_passes.hpp (Adjust).
#include "image/pixels.clh"

__kernel void adjust(__global float* buffer, int pixels, float brightness, float contrast,
                     float saturation, float inv_gamma) {
    const int x = (int)get_global_id(0) * LANES;
    if (x >= pixels) return;
#if CHANNELS == 1
    VFloat4 c = pixels_channels(pixels_load(buffer, 0, x, CHANNELS, pixels), CHANNELS);
    c.x = (c.x - 0.5f) * contrast + 0.5f + brightness;
    if (inv_gamma != 1.0f) c.x = VSELECT(c.x, pixels_pow(c.x, inv_gamma), c.x > 0.0f);
    pixels_store(pixels_floats(c, CHANNELS), buffer, 0, x, CHANNELS, pixels);
#else
    // The floats as they lie, each vector's floats every channel of LANES / 4 pixels (at one lane
    // vector k is channel k): no transposition, and the powers of the alphas discarded.
    const VFloat4 f = pixels_load(buffer, 0, x, CHANNELS, pixels);
    VFloat4 t;
    t.x = (f.x - 0.5f) * contrast + 0.5f + brightness;
    t.y = (f.y - 0.5f) * contrast + 0.5f + brightness;
    t.z = (f.z - 0.5f) * contrast + 0.5f + brightness;
    t.w = (f.w - 0.5f) * contrast + 0.5f + brightness;
    VFloat4 s;
#define ADJUST_VECTOR(k, m)                                                                    \
    {                                                                                          \
        const vfloat l = 0.2126f * pixels_spread(t, k, 0) + 0.7152f * pixels_spread(t, k, 1) + \
                         0.0722f * pixels_spread(t, k, 2);                                     \
        s.m = l + saturation * (t.m - l);                                                      \
    }
    ADJUST_VECTOR(0, x)
    ADJUST_VECTOR(1, y)
    ADJUST_VECTOR(2, z)
    ADJUST_VECTOR(3, w)
#undef ADJUST_VECTOR
    if (inv_gamma != 1.0f) {
        const PixelsTones4 a = PIXELS_TONES4(s.x, s.y, s.z, s.w);
        const PixelsTones4 g = a > 0.0f ? pixels_pow4(a, inv_gamma) : a;
        s = VFLOAT4(pixels_tone4(g, 0), pixels_tone4(g, 1), pixels_tone4(g, 2), pixels_tone4(g, 3));
    }
    VFloat4 out;
    out.x = VSELECT(s.x, f.x, pixels_is_alpha(0));
    out.y = VSELECT(s.y, f.y, pixels_is_alpha(1));
    out.z = VSELECT(s.z, f.z, pixels_is_alpha(2));
    out.w = VSELECT(s.w, f.w, pixels_is_alpha(3));
    pixels_store(out, buffer, 0, x, CHANNELS, pixels);
#endif
}
