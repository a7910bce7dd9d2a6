// Edge magnitude: at each pixel the length of the Sobel gradient of the buffer's tones,
// sqrt(sum_c gx_c^2 + gy_c^2), the weights [1 2 1] x [-1 0 1] over 8; pixels beyond the edge
// repeat the edge. A pixel's tones are read as one vector (image/tones.clh).
// include/volart/image_passes.hpp (Sobel).
#include "image/tones.clh"

__kernel void sobel(__global const float* in, int width, int height, __global float* edge) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t up = (size_t)max(y - 1, 0) * (size_t)width, mid = (size_t)y * (size_t)width,
                 down = (size_t)min(y + 1, height - 1) * (size_t)width;
    const size_t left = (size_t)max(x - 1, 0), right = (size_t)min(x + 1, width - 1);
    const size_t centre = (size_t)x;
    const tones gx = TONES_AT(in, up + right) + 2.0f * TONES_AT(in, mid + right) +
                     TONES_AT(in, down + right) - TONES_AT(in, up + left) -
                     2.0f * TONES_AT(in, mid + left) - TONES_AT(in, down + left);
    const tones gy = TONES_AT(in, down + left) + 2.0f * TONES_AT(in, down + centre) +
                     TONES_AT(in, down + right) - TONES_AT(in, up + left) -
                     2.0f * TONES_AT(in, up + centre) - TONES_AT(in, up + right);
    edge[mid + centre] = sqrt(dot(gx, gx) + dot(gy, gy)) * 0.125f;
}
