// Edge magnitude: at each pixel the length of the Sobel gradient of the buffer's tones (its first
// TONES of CHANNELS channels, build options), sqrt(sum_c gx_c^2 + gy_c^2), the weights
// [1 2 1] x [-1 0 1] over 8; pixels beyond the edge repeat the edge. LANES pixels a work-item
// (image/pixels.clh): the gradients of every float of the packet, then their squares as channels.
// include/volart/image_passes.hpp (Sobel).
#include "image/pixels.clh"

// The packet's floats' gx^2 + gy^2, vector v of them (all 8 neighbours' floats at once spilled).
// `inside`: the neighbours lie on the row, read without clamps (a constant where this inlines).
VOLART_INLINE vfloat sobel_squared(__global const float* in, size_t up, size_t mid, size_t down,
                                   int x, int width, int v, const bool inside) {
#define SOBEL_AT(row, dx)                                      \
    (inside ? pixels_load_inside(in, row, x + dx, CHANNELS, v) \
            : pixels_load_vector(in, row, x + dx, CHANNELS, width, v))
    const vfloat ul = SOBEL_AT(up, -1), uc = SOBEL_AT(up, 0), ur = SOBEL_AT(up, 1);
    const vfloat ml = SOBEL_AT(mid, -1), mr = SOBEL_AT(mid, 1);
    const vfloat dl = SOBEL_AT(down, -1), dc = SOBEL_AT(down, 0), dr = SOBEL_AT(down, 1);
#undef SOBEL_AT
    const vfloat gx = ur + 2.0f * mr + dr - ul - 2.0f * ml - dl;
    const vfloat gy = dl + 2.0f * dc + dr - ul - 2.0f * uc - ur;
    return gx * gx + gy * gy;
}

VOLART_INLINE vfloat sobel_edge(__global const float* in, size_t up, size_t mid, size_t down, int x,
                                int width, const bool inside) {
    VFloat4 g2;
    g2.x = sobel_squared(in, up, mid, down, x, width, 0, inside);
    g2.y = CHANNELS > 1 ? sobel_squared(in, up, mid, down, x, width, 1, inside) : 0.0f;
    g2.z = CHANNELS > 2 ? sobel_squared(in, up, mid, down, x, width, 2, inside) : 0.0f;
    g2.w = CHANNELS > 3 ? sobel_squared(in, up, mid, down, x, width, 3, inside) : 0.0f;
    const VFloat4 c = pixels_channels(g2, CHANNELS);
    vfloat sum = c.x;
    if (TONES > 1) sum += c.y;
    if (TONES > 2) sum += c.z;
    if (TONES > 3) sum += c.w;
    return sqrt(sum) * 0.125f;
}

__kernel void sobel(__global const float* in, int width, int height, __global float* edge) {
    const int x = (int)get_global_id(0) * LANES, y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t row_floats = (size_t)width * CHANNELS;
    const size_t up = (size_t)max(y - 1, 0) * row_floats, mid = (size_t)y * row_floats,
                 down = (size_t)min(y + 1, height - 1) * row_floats;
    const vfloat e = x >= 1 && x + LANES + 1 <= width
                         ? sobel_edge(in, up, mid, down, x, width, true)
                         : sobel_edge(in, up, mid, down, x, width, false);
    pixels_store_channel(e, edge, (size_t)y * (size_t)width, x, width);
}
