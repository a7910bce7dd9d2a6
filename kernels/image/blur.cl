// Gaussian blur, one separable pass along x (AXIS 0) or y (1): each float of the buffer (a pixel's
// channel) becomes sum over |k| <= RADIUS of weights[k + RADIUS] * the same channel k pixels along
// the axis, pixels beyond the edge repeating the edge. RADIUS and CHANNELS are build options, so
// the tap loop unrolls. include/volart/image_passes.hpp (Blur).
//
// A work-item takes four consecutive floats of a row in float4 loads and stores (one float a
// work-item ran at a third of this speed on AVX2). Along x, a work-group whose taps all fall inside
// the row reads them unclamped: the test is the same for the whole group, so PoCL's vectoriser
// keeps it outside its lanes, and clamped indices (gathers) are left to the groups at the row's
// ends. The row's last floats, past a multiple of four, go one by one.

__kernel void blur_pass(__global const float* in, int width, int height,
                        __constant float* weights, __global float* out) {
    const int i = get_global_id(0), y = get_global_id(1);
    const int row_floats = width * CHANNELS, f = 4 * i;
    if (f >= row_floats || y >= height) return;
    const size_t row = (size_t)y * (size_t)row_floats;
#if AXIS == 0
    const int group_first = 4 * (int)(get_group_id(0) * get_local_size(0));
    const int group_end = group_first + 4 * (int)get_local_size(0);
    if (group_first - RADIUS * CHANNELS >= 0 && group_end + RADIUS * CHANNELS <= row_floats) {
        float4 sum = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            sum += weights[k + RADIUS] * vload4(0, in + row + (size_t)(f + k * CHANNELS));
        vstore4(sum, 0, out + row + (size_t)f);
        return;
    }
    for (int j = f; j < min(f + 4, row_floats); ++j) {
        const int c =
            j % CHANNELS;  // the float's channel: the edge pixel's is at c, (width-1)C + c
        float sum = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            sum += weights[k + RADIUS] *
                   in[row + (size_t)clamp(j + k * CHANNELS, c, row_floats - CHANNELS + c)];
        out[row + (size_t)j] = sum;
    }
#else
    if (f + 4 <= row_floats) {
        float4 sum = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            sum += weights[k + RADIUS] *
                   vload4(0, in + (size_t)clamp(y + k, 0, height - 1) * (size_t)row_floats +
                                 (size_t)f);
        vstore4(sum, 0, out + row + (size_t)f);
        return;
    }
    for (int j = f; j < row_floats; ++j) {
        float sum = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            sum += weights[k + RADIUS] *
                   in[(size_t)clamp(y + k, 0, height - 1) * (size_t)row_floats + (size_t)j];
        out[row + (size_t)j] = sum;
    }
#endif
}
