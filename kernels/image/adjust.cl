// Colour adjustments of tones: contrast about mid-grey and brightness, then (colour) saturation
// about the luminance, then gamma on positive values by pixels_pow and pixels_pow3 (PoCL's pow,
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
    // The packet's pixels as quads (image/pixels.clh): a vector of each channel, in an order of
    // the pixels that point-wise work does not mind; the alphas are left as they are.
    const VFloat4 q = pixels_quads(pixels_load(buffer, 0, x, CHANNELS, pixels));
    vfloat r = (q.x - 0.5f) * contrast + 0.5f + brightness;
    vfloat g = (q.y - 0.5f) * contrast + 0.5f + brightness;
    vfloat b = (q.z - 0.5f) * contrast + 0.5f + brightness;
    const vfloat l = 0.2126f * r + 0.7152f * g + 0.0722f * b;
    r = l + saturation * (r - l);
    g = l + saturation * (g - l);
    b = l + saturation * (b - l);
    if (inv_gamma != 1.0f) {
        const PixelsTones3 a = PIXELS_TONES3(r, g, b);
        const PixelsTones3 p = a > 0.0f ? pixels_pow3(a, inv_gamma) : a;
        r = pixels_tone3(p, 0);
        g = pixels_tone3(p, 1);
        b = pixels_tone3(p, 2);
    }
    pixels_store(pixels_quads(VFLOAT4(r, g, b, q.w)), buffer, 0, x, CHANNELS, pixels);
#endif
}
