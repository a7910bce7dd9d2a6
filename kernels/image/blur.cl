// Gaussian blur, one separable pass along x (AXIS 0) or y (1): each float of the buffer (a pixel's
// channel) becomes sum over |k| <= RADIUS of weights[k + RADIUS] * the same channel k pixels along
// the axis, pixels beyond the edge repeating the edge. RADIUS and CHANNELS are build options.
// include/volart/image_passes.hpp (Blur).
//
// A work-item takes RUN = 16 consecutive floats of a row in float4 loads and stores, summed in
// four independent float4 sums s0 .. s3 (named variables: PoCL kept an array of them in memory).
// With one sum a work-item waited on its chain of fused products, which the processor did not
// overlap with the next work-item's (28 ms for sigma 2 at 1024^2 on AVX2, 19 ms with four; one
// float a work-item was three times slower still). Along y the taps of a 1024-pixel colour image
// lie 16 KiB apart, in one set of the L1 cache. Along x, a work-group whose taps all fall inside
// the row reads them unclamped: the test is the same for the whole group, so PoCL's vectoriser
// keeps it outside its lanes, and clamped indices (gathers) are left to the groups at the row's
// ends. The row's last floats, past a multiple of RUN, go one by one.
#define RUN 16
#define STORE_RUN(p)   \
    vstore4(s0, 0, p); \
    vstore4(s1, 1, p); \
    vstore4(s2, 2, p); \
    vstore4(s3, 3, p)

__kernel void blur_pass(__global const float* in, int width, int height,
                        __constant float* weights, __global float* out) {
    const int i = get_global_id(0), y = get_global_id(1);
    const int row_floats = width * CHANNELS, f = RUN * i;
    if (f >= row_floats || y >= height) return;
    const size_t row = (size_t)y * (size_t)row_floats;
    float4 s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, s3 = 0.0f;
#if AXIS == 0
    const int group_first = RUN * (int)(get_group_id(0) * get_local_size(0));
    const int group_end = group_first + RUN * (int)get_local_size(0);
    if (group_first - RADIUS * CHANNELS >= 0 && group_end + RADIUS * CHANNELS <= row_floats) {
        for (int k = -RADIUS; k <= RADIUS; ++k) {
            const float w = weights[k + RADIUS];
            __global const float* at = in + row + (size_t)(f + k * CHANNELS);
            s0 += w * vload4(0, at);
            s1 += w * vload4(1, at);
            s2 += w * vload4(2, at);
            s3 += w * vload4(3, at);
        }
        STORE_RUN(out + row + (size_t)f);
        return;
    }
    for (int j = f; j < min(f + RUN, row_floats); ++j) {
        const int c =
            j % CHANNELS;  // the float's channel: the edge pixel's is at c, (width-1)C + c
        float one = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            one += weights[k + RADIUS] *
                   in[row + (size_t)clamp(j + k * CHANNELS, c, row_floats - CHANNELS + c)];
        out[row + (size_t)j] = one;
    }
#else
    if (f + RUN <= row_floats) {
        for (int k = -RADIUS; k <= RADIUS; ++k) {
            const float w = weights[k + RADIUS];
            __global const float* at =
                in + (size_t)clamp(y + k, 0, height - 1) * (size_t)row_floats + (size_t)f;
            s0 += w * vload4(0, at);
            s1 += w * vload4(1, at);
            s2 += w * vload4(2, at);
            s3 += w * vload4(3, at);
        }
        STORE_RUN(out + row + (size_t)f);
        return;
    }
    for (int j = f; j < row_floats; ++j) {
        float one = 0.0f;
        for (int k = -RADIUS; k <= RADIUS; ++k)
            one += weights[k + RADIUS] *
                   in[(size_t)clamp(y + k, 0, height - 1) * (size_t)row_floats + (size_t)j];
        out[row + (size_t)j] = one;
    }
#endif
}
