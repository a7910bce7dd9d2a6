// Compositing one buffer into another in place: each of the target's first `mixed` channels t
// (colour: R, G, B) with the source's value s there (its channel c, or its only channel) becomes
// t + amount (f(t, s) - t), f = t s (multiply, mode 0), 1 - (1 - t)(1 - s) (screen, mode 1) or
// t + s (color_c - t) (over, mode 2: s the coverage of `color`).
// include/volart/image_passes.hpp (Composite) documents it.
__kernel void composite(__global float* target, int target_channels, int mixed,
                        __global const float* source, int source_channels, int pixels, int mode,
                        float amount, float4 color) {
    const int i = get_global_id(0);
    if (i >= pixels) return;
    const float over[3] = {color.x, color.y, color.z};
    for (int c = 0; c < mixed; ++c) {
        const size_t at = (size_t)i * (size_t)target_channels + (size_t)c;
        const float t = target[at];
        const float s = source[(size_t)i * (size_t)source_channels + (size_t)(source_channels == 1 ? 0 : c)];
        const float f = mode == 0   ? t * s
                        : mode == 1 ? 1.0f - (1.0f - t) * (1.0f - s)
                                    : t + s * (over[c] - t);
        target[at] = t + amount * (f - t);
    }
}
