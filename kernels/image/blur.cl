// Gaussian blur, one separable pass along x (AXIS 0) or y (1): each float of the buffer (a pixel's
// channel) becomes sum over |k| <= RADIUS of weights[k + RADIUS] * the same channel k pixels along
// the axis, pixels beyond the edge repeating the edge. RADIUS and CHANNELS are build options.
// include/volart/image_passes.hpp (Blur).
//
// A work-item takes LANES consecutive floats of a row (common/lanes.clh: vectors of the device's
// width, read whole: with float4 loads in one work-item of 16 floats, PoCL's vectoriser turned
// them into gathers across work-items, a quarter of a copy's bandwidth on AVX2). Along x the taps
// are the vectors k * CHANNELS floats away, read unclamped where they all lie on the row (every
// work-item but those at the row's ends), else lane by lane, as is a row's short last piece. Two
// sums, of the even and the odd taps, halve the chain of fused products each waits on.
#include "common/lanes.clh"

// Tap k of the floats f .. f + LANES - 1 of row y, lane by lane, each float's pixel clamped onto
// the image (floats past the row's end read its last float's tap).
VOLART_INLINE vfloat blur_tap_clamped(__global const float* in, int f, int y, int k, int width,
                                      int height) {
    const int row_floats = width * CHANNELS;
#if AXIS == 0
#define BLUR_TAP(m)                                               \
    in[(size_t)y * (size_t)row_floats +                           \
       (size_t)clamp(min(f + (m), row_floats - 1) + k * CHANNELS, \
                     min(f + (m), row_floats - 1) % CHANNELS,     \
                     row_floats - CHANNELS + min(f + (m), row_floats - 1) % CHANNELS)]
#else
#define BLUR_TAP(m)                                               \
    in[(size_t)clamp(y + k, 0, height - 1) * (size_t)row_floats + \
       (size_t)min(f + (m), row_floats - 1)]
#endif
#if LANES == 1
    return BLUR_TAP(0);
#else
    return (vfloat)PK_EACH_LANE(BLUR_TAP);
#endif
#undef BLUR_TAP
}

__kernel void blur_pass(__global const float* in, int width, int height,
                        __constant float* weights, __global float* out) {
    const int f = (int)get_global_id(0) * LANES, y = get_global_id(1);
    const int row_floats = width * CHANNELS;
    if (f >= row_floats || y >= height) return;
    const size_t row = (size_t)y * (size_t)row_floats;
    const int count = min(LANES, row_floats - f);
    if (count < LANES ||
        (AXIS == 0 && (f - RADIUS * CHANNELS < 0 || f + LANES + RADIUS * CHANNELS > row_floats))) {
        vfloat sum = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            sum += weights[k + RADIUS] * blur_tap_clamped(in, f, y, k, width, height);
        row_store(sum, out, row + (size_t)f, count);
        return;
    }
#if AXIS == 0
#define BLUR_TAP(k) ROW_LOAD(in + row + (size_t)(f + (k)*CHANNELS))
#else
#define BLUR_TAP(k) \
    ROW_LOAD(in + (size_t)clamp(y + (k), 0, height - 1) * (size_t)row_floats + (size_t)f)
#endif
    // 2 RADIUS + 1 taps: pairs from -RADIUS, then the last.
    vfloat even = weights[2 * RADIUS] * BLUR_TAP(RADIUS), odd = 0.0f;
#pragma unroll
    for (int k = -RADIUS; k < RADIUS; k += 2) {
        even += weights[k + RADIUS] * BLUR_TAP(k);
        odd += weights[k + 1 + RADIUS] * BLUR_TAP(k + 1);
    }
#undef BLUR_TAP
    row_store(even + odd, out, row + (size_t)f, LANES);
}
