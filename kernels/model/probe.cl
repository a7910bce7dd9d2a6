// Probing a channel at world points: trilinear samples and central-difference gradients, with the
// same device functions the ray caster uses.
#include "common/volume.clh"

__kernel void probe_sample(__global const float* grid, int4 size, float4 w2i0, float4 w2i1,
                           float4 w2i2, __global const float4* points, int count,
                           __global float* out) {
    const int i = get_global_id(0);
    if (i >= count) return;
    out[i] = sample_trilinear(grid, size, affine_point(w2i0, w2i1, w2i2, points[i].xyz));
}

// g2w*: rows of the map from index-space to world-space gradients (the transposed linear part of
// world -> index).
__kernel void probe_gradient(__global const float* grid, int4 size, float4 w2i0, float4 w2i1,
                             float4 w2i2, float4 g2w0, float4 g2w1, float4 g2w2,
                             __global const float4* points, int count, __global float4* out) {
    const int i = get_global_id(0);
    if (i >= count) return;
    const float3 gi = gradient_central(grid, size, affine_point(w2i0, w2i1, w2i2, points[i].xyz));
    out[i] = (float4)(affine_vector(g2w0, g2w1, g2w2, gi), 0.0f);
}
