// Colour adjustments of tones: contrast about mid-grey and brightness, then (colour) saturation
// about the luminance, then gamma on positive values by pixels_pow (PoCL's pow, and its exp2 and
// log2 on vectors, are calls), skipped at gamma 1 (the powers take two thirds of the time).
// CHANNELS (a build option) is 4 for colour, whose R, G and B are tones and A coverage, or 1 for
// any other buffer, every float a tone. LANES pixels a work-item (image/pixels.clh), the buffer
// one row of `pixels`. include/volart/image_passes.hpp (Adjust).
#include "image/pixels.clh"

__kernel void adjust(__global float* buffer, int pixels, float brightness, float contrast,
                     float saturation, float inv_gamma) {
    const int x = (int)get_global_id(0) * LANES;
    if (x >= pixels) return;
    VFloat4 c = pixels_channels(pixels_load(buffer, 0, x, CHANNELS, pixels), CHANNELS);
    c.x = (c.x - 0.5f) * contrast + 0.5f + brightness;
#if CHANNELS == 1
    if (inv_gamma != 1.0f) c.x = VSELECT(c.x, pixels_pow(c.x, inv_gamma), c.x > 0.0f);
#else
    c.y = (c.y - 0.5f) * contrast + 0.5f + brightness;
    c.z = (c.z - 0.5f) * contrast + 0.5f + brightness;
    const vfloat l = 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
    c.x = l + saturation * (c.x - l);
    c.y = l + saturation * (c.y - l);
    c.z = l + saturation * (c.z - l);
    if (inv_gamma != 1.0f) {
        const PixelsTones3 t = PIXELS_TONES3(c.x, c.y, c.z);
        const PixelsTones3 g = t > 0.0f ? pixels_pow3(t, inv_gamma) : t;
        c.x = pixels_tone(g, 0);
        c.y = pixels_tone(g, 1);
        c.z = pixels_tone(g, 2);
    }
#endif
    pixels_store(pixels_floats(c, CHANNELS), buffer, 0, x, CHANNELS, pixels);
}
