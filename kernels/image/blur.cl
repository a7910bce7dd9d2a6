// Gaussian blur, one separable pass along x (AXIS 0) or y (1): each float of the buffer (a pixel's
// channel) becomes sum over |k| <= RADIUS of weights[k + RADIUS] * the same channel k pixels along
// the axis, pixels beyond the edge repeating the edge. One float a work-item, with RADIUS and
// CHANNELS build options: the tap loop unrolls and neighbouring work-items read neighbouring
// floats, so PoCL runs them 8 or 16 to an instruction. include/volart/image_passes.hpp (Blur).
__kernel void blur_pass(__global const float* in, int width, int height,
                        __constant float* weights, __global float* out) {
    const int i = get_global_id(0), y = get_global_id(1);
    if (i >= width * CHANNELS || y >= height) return;
    const size_t row = (size_t)y * (size_t)(width * CHANNELS);
    float sum = 0.0f;
#if AXIS == 0
    const int c = i % CHANNELS;  // the float's channel: the edge pixel's is at c, (width-1)C + c
    for (int k = -RADIUS; k <= RADIUS; ++k)
        sum += weights[k + RADIUS] *
               in[row + (size_t)clamp(i + k * CHANNELS, c, (width - 1) * CHANNELS + c)];
#else
    for (int k = -RADIUS; k <= RADIUS; ++k)
        sum += weights[k + RADIUS] *
               in[(size_t)clamp(y + k, 0, height - 1) * (size_t)(width * CHANNELS) + (size_t)i];
#endif
    out[row + (size_t)i] = sum;
}
