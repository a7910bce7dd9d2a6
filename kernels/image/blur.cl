// Gaussian blur, one separable pass along x (AXIS 0) or y (1): each float of the buffer (pixel,
// channel) becomes sum over |k| <= RADIUS of weights[k + RADIUS] * the same channel k pixels along
// the axis, pixels beyond the edge repeating the edge. One float a work-item, and RADIUS a build
// option, so that the tap loop unrolls and PoCL runs work-items 8 or 16 to an instruction.
// include/volart/image_passes.hpp (Blur) documents it.
__kernel void blur_pass(__global const float* in, int width, int height, int channels,
                        __constant float* weights, __global float* out) {
    const int i = get_global_id(0), y = get_global_id(1);
    if (i >= width * channels || y >= height) return;
    const int x = i / channels, c = i - x * channels;
    float sum = 0.0f;
    for (int k = -RADIUS; k <= RADIUS; ++k) {
#if AXIS == 0
        const int qx = clamp(x + k, 0, width - 1), qy = y;
#else
        const int qx = x, qy = clamp(y + k, 0, height - 1);
#endif
        sum += weights[k + RADIUS] * in[((size_t)qy * (size_t)width + (size_t)qx) * channels + c];
    }
    out[(size_t)y * (size_t)width * channels + (size_t)i] = sum;
}
