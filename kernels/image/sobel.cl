// Edge magnitude: at each pixel the length of the Sobel gradient of the buffer's tones (its first
// TONES of CHANNELS channels, build options), sqrt(sum_c gx_c^2 + gy_c^2), the weights
// [1 2 1] x [-1 0 1] over 8; pixels beyond the edge repeat the edge. LANES pixels a work-item
// (image/pixels.clh). Separably: each column's s = up + 2 mid + down and d = down - up, then
// gx = s(x + 1) - s(x - 1) and gy = d(x - 1) + 2 d(x) + d(x + 1). Away from the rows' ends the
// columns' sums are taken on aligned vectors and moved by a pixel by shuffles (3 loads a vector,
// not 8); near them every neighbour is a clamped load, with the same arithmetic, so the bytes do
// not depend on where a packet falls. include/volart/image_passes.hpp (Sobel).
#include "image/pixels.clh"

#define SOBEL_S(up, mid, down) ((up) + 2.0f * (mid) + (down))

VOLART_INLINE vfloat sobel_squared(vfloat s_left, vfloat s_right, vfloat d_left, vfloat d_mid,
                                   vfloat d_right) {
    const vfloat gx = s_right - s_left, gy = d_left + 2.0f * d_mid + d_right;
    return gx * gx + gy * gy;
}

VOLART_INLINE vfloat sobel_edge(VFloat4 squared) {
    return sqrt(pixels_tone_sum(squared, CHANNELS, TONES)) * 0.125f;
}

// Near the rows' ends (and at one lane): the neighbours' floats of vector v by clamped loads.
VOLART_INLINE vfloat sobel_squared_clamped(__global const float* in, size_t up, size_t mid,
                                           size_t down, int x, int width, int v) {
#define SOBEL_AT(row, dx) pixels_load_vector(in, row, x + dx, CHANNELS, width, v)
    const vfloat ul = SOBEL_AT(up, -1), uc = SOBEL_AT(up, 0), ur = SOBEL_AT(up, 1);
    const vfloat ml = SOBEL_AT(mid, -1), mr = SOBEL_AT(mid, 1);
    const vfloat dl = SOBEL_AT(down, -1), dc = SOBEL_AT(down, 0), dr = SOBEL_AT(down, 1);
#undef SOBEL_AT
    return sobel_squared(SOBEL_S(ul, ml, dl), SOBEL_S(ur, mr, dr), dl - ul, dc - uc, dr - ur);
}

VOLART_INLINE vfloat sobel_clamped(__global const float* in, size_t up, size_t mid, size_t down,
                                   int x, int width) {
    VFloat4 g2;
    g2.x = sobel_squared_clamped(in, up, mid, down, x, width, 0);
    g2.y = CHANNELS > 1 ? sobel_squared_clamped(in, up, mid, down, x, width, 1) : 0.0f;
    g2.z = CHANNELS > 2 ? sobel_squared_clamped(in, up, mid, down, x, width, 2) : 0.0f;
    g2.w = CHANNELS > 3 ? sobel_squared_clamped(in, up, mid, down, x, width, 3) : 0.0f;
    return sobel_edge(g2);
}

#if LANES == 1
// A packet is one pixel: its neighbours are single loads either way.
#define sobel_inside(in, up, mid, down, x, width) sobel_clamped(in, up, mid, down, x, width)
#else
// Float m of vector b moved one pixel (CHANNELS floats) right, so that it holds the floats of the
// pixel before (a: the vector before b), or left, the pixel after (c: the vector after).
VOLART_INLINE vfloat sobel_from_left(vfloat a, vfloat b) {
#define SOBEL_L(m) ((m) >= CHANNELS ? b[(m)-CHANNELS] : a[LANES + (m)-CHANNELS])
    return (vfloat)PK_EACH_LANE(SOBEL_L);
#undef SOBEL_L
}

VOLART_INLINE vfloat sobel_from_right(vfloat b, vfloat c) {
#define SOBEL_R(m) ((m) + CHANNELS < LANES ? b[(m) + CHANNELS] : c[(m) + CHANNELS - LANES])
    return (vfloat)PK_EACH_LANE(SOBEL_R);
#undef SOBEL_R
}

// The packet's CHANNELS vectors and one vector each side, whose floats lie on the row (`width`:
// the clamped form's, which this stands for at one lane).
VOLART_INLINE vfloat sobel_inside(__global const float* in, size_t up, size_t mid, size_t down,
                                  int x, int width) {
    vfloat s[CHANNELS + 2], d[CHANNELS + 2];
#pragma unroll
    for (int k = 0; k < CHANNELS + 2; ++k) {
        const size_t at = (size_t)x * CHANNELS + (size_t)((k - 1) * LANES);
        const vfloat u = ROW_LOAD(in + up + at), m = ROW_LOAD(in + mid + at),
                     w = ROW_LOAD(in + down + at);
        s[k] = SOBEL_S(u, m, w);
        d[k] = w - u;
    }
    vfloat g2[4] = {0.0f, 0.0f, 0.0f, 0.0f};
#pragma unroll
    for (int k = 0; k < CHANNELS; ++k)
        g2[k] = sobel_squared(sobel_from_left(s[k], s[k + 1]), sobel_from_right(s[k + 1], s[k + 2]),
                              sobel_from_left(d[k], d[k + 1]), d[k + 1],
                              sobel_from_right(d[k + 1], d[k + 2]));
    return sobel_edge(VFLOAT4(g2[0], g2[1], g2[2], g2[3]));
}
#endif

__kernel void sobel(__global const float* in, int width, int height, __global float* edge) {
    const int x = (int)get_global_id(0) * LANES, y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t row_floats = (size_t)width * CHANNELS;
    const size_t up = (size_t)max(y - 1, 0) * row_floats, mid = (size_t)y * row_floats,
                 down = (size_t)min(y + 1, height - 1) * row_floats;
    // The vectors each side lie on the row where the packet is neither a row's first nor its last.
    const vfloat e = x >= LANES && x + 2 * LANES <= width
                         ? sobel_inside(in, up, mid, down, x, width)
                         : sobel_clamped(in, up, mid, down, x, width);
    pixels_store_channel(e, edge, (size_t)y * (size_t)width, x, width);
}
