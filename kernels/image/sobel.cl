// Edge magnitude: at each pixel the length of the Sobel gradient of the buffer's first TONES of
// CHANNELS channels (build options), sqrt(sum_c gx_c^2 + gy_c^2), the weights [1 2 1] x [-1 0 1]
// over 8; pixels beyond the edge repeat the edge. include/volart/image_passes.hpp (Sobel).
__kernel void sobel(__global const float* in, int width, int height, __global float* edge) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    const int xs[3] = {max(x - 1, 0), x, min(x + 1, width - 1)};
    const int ys[3] = {max(y - 1, 0), y, min(y + 1, height - 1)};
    const float smooth[3] = {1.0f, 2.0f, 1.0f};
    float sum = 0.0f;
    for (int c = 0; c < TONES; ++c) {
        float gx = 0.0f, gy = 0.0f;
        for (int k = 0; k < 3; ++k) {
            const size_t row = (size_t)ys[k] * (size_t)width, col = (size_t)xs[k];
            gx += smooth[k] * (in[(row + (size_t)xs[2]) * CHANNELS + c] - in[(row + (size_t)xs[0]) * CHANNELS + c]);
            gy += smooth[k] * (in[((size_t)ys[2] * (size_t)width + col) * CHANNELS + c] -
                               in[((size_t)ys[0] * (size_t)width + col) * CHANNELS + c]);
        }
        sum += gx * gx + gy * gy;
    }
    edge[(size_t)y * (size_t)width + (size_t)x] = sqrt(sum) * 0.125f;
}
