// Compositing one buffer into another in place: each of the target's first MIXED of CHANNELS
// channels t (colour: R, G, B) with the source's value s there (its channel c when it is the
// colour, SOURCE_CHANNELS 4, else its only channel) becomes t + amount (f(t, s) - t), f = t s
// (multiply, MODE 0), 1 - (1 - t)(1 - s) (screen, MODE 1) or t + s (color_c - t) (over, MODE 2: s
// the coverage of `color`); the macros are build options, the buffers one row of `pixels`. LANES
// pixels a work-item: the target's CHANNELS vectors of floats in memory order and the source's
// SOURCE_CHANNELS, each target float's source float, channel mask and colour taken from constant
// positions (shuffles: one pixel a work-item had PoCL gather the interleaved channels, 0.35-0.50 of
// a copy's bandwidth on AVX2). A row's short last packet, and one lane, go float by float.
// include/volart/image_passes.hpp (Composite) documents it.
#include "common/lanes.clh"

#if CHANNELS > 5
#error "composite takes targets of 1 to 5 channels"
#endif

#define COMPOSITED(t, s, over)                        \
    (MODE == 0   ? (t) * (s)                          \
     : MODE == 1 ? 1.0f - (1.0f - (t)) * (1.0f - (s)) \
                 : (t) + (s) * ((over) - (t)))

VOLART_INLINE float color_channel(float4 color, int c) {
    return c == 0 ? color.x : c == 1 ? color.y : color.z;
}

#if LANES > 1
// Vector j of the target's floats from `t`, composited with the source's floats s0 .. s3 (j a
// constant where this inlines: every position below folds).
VOLART_INLINE void composite_vector(__global float* t, pkf s0, pkf s1, pkf s2, pkf s3, const int j,
                                    float amount, float4 color) {
#define FLOAT_(m) (j * LANES + (m))
#define CHANNEL_(m) (FLOAT_(m) % CHANNELS)
#define SOURCE_(m) \
    (FLOAT_(m) / CHANNELS * SOURCE_CHANNELS + (SOURCE_CHANNELS == 1 ? 0 : CHANNEL_(m)))
#define S_(m)                                          \
    (SOURCE_(m) < LANES       ? s0[SOURCE_(m) % LANES] \
     : SOURCE_(m) < 2 * LANES ? s1[SOURCE_(m) % LANES] \
     : SOURCE_(m) < 3 * LANES ? s2[SOURCE_(m) % LANES] \
                              : s3[SOURCE_(m) % LANES])
#define OVER_(m) color_channel(color, CHANNEL_(m))
#define MIXED_(m) (CHANNEL_(m) < MIXED ? -1 : 0)
    const pkf target = ROW_LOAD(t + j * LANES), source = (pkf)PK_EACH_LANE(S_);
    const pkf f = COMPOSITED(target, source, (pkf)PK_EACH_LANE(OVER_));
    ROW_STORE(select(target, target + amount * (f - target), (pki)PK_EACH_LANE(MIXED_)),
              t + j * LANES);
#undef FLOAT_
#undef CHANNEL_
#undef SOURCE_
#undef S_
#undef OVER_
#undef MIXED_
}
#endif

__kernel void composite(__global float* target, __global const float* source, int pixels,
                        float amount, float4 color) {
    const int x = (int)get_global_id(0) * LANES;
    if (x >= pixels) return;
#if LANES > 1
    if (x + LANES <= pixels) {
        __global float* t = target + (size_t)x * CHANNELS;
        __global const float* s = source + (size_t)x * SOURCE_CHANNELS;
        const pkf s0 = ROW_LOAD(s);
        const pkf s1 = SOURCE_CHANNELS > 1 ? ROW_LOAD(s + LANES) : s0;
        const pkf s2 = SOURCE_CHANNELS > 2 ? ROW_LOAD(s + 2 * LANES) : s0;
        const pkf s3 = SOURCE_CHANNELS > 3 ? ROW_LOAD(s + 3 * LANES) : s0;
        composite_vector(t, s0, s1, s2, s3, 0, amount, color);
        if (CHANNELS > 1) composite_vector(t, s0, s1, s2, s3, 1, amount, color);
        if (CHANNELS > 2) composite_vector(t, s0, s1, s2, s3, 2, amount, color);
        if (CHANNELS > 3) composite_vector(t, s0, s1, s2, s3, 3, amount, color);
        if (CHANNELS > 4) composite_vector(t, s0, s1, s2, s3, 4, amount, color);
        return;
    }
#endif
    for (int p = x; p < min(x + LANES, pixels); ++p)
        for (int c = 0; c < MIXED; ++c) {
            const size_t at = (size_t)p * CHANNELS + (size_t)c;
            const float t = target[at];
            const float s = source[(size_t)p * SOURCE_CHANNELS + (SOURCE_CHANNELS == 1 ? 0 : c)];
            target[at] = t + amount * (COMPOSITED(t, s, color_channel(color, c)) - t);
        }
}
