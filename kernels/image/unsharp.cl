// Unsharp mask's last step: each float of the buffer that is one of a pixel's first TONES of
// CHANNELS channels (build options) becomes v + amount (v - b), b the blurred buffer's, where
// |v - b| > threshold. One float a work-item, a straight-line body.
// include/volart/image_passes.hpp (Unsharp) documents it.
__kernel void unsharp(__global float* buffer, __global const float* blurred, int count,
                      float amount, float threshold) {
    const int i = get_global_id(0);
    if (i >= count) return;
    const float v = buffer[i], d = v - blurred[i];
    buffer[i] = (i % CHANNELS) < TONES && fabs(d) > threshold ? v + amount * d : v;
}
