// Gaussian blur, one separable pass along x (axis 0) or y (1): out = sum over |k| <= radius of
// weights[k + radius] * in(p + k e_axis), pixels beyond the edge repeating the edge, every one of
// the buffer's `channels`. include/volart/image_passes.hpp (Blur) documents it.
__kernel void blur_pass(__global const float* in, int width, int height, int channels, int axis,
                        __global const float* weights, int radius, __global float* out) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    for (int c = 0; c < channels; ++c) {
        float sum = 0.0f;
        for (int k = -radius; k <= radius; ++k) {
            const int qx = axis == 0 ? clamp(x + k, 0, width - 1) : x;
            const int qy = axis == 1 ? clamp(y + k, 0, height - 1) : y;
            sum += weights[k + radius] * in[((size_t)qy * (size_t)width + (size_t)qx) * channels + c];
        }
        out[((size_t)y * (size_t)width + (size_t)x) * channels + c] = sum;
    }
}
