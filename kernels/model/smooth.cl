// f_smooth: one axis of a separable Gaussian blur of a channel (host/model/smooth.cpp runs it
// along x, y and z): each voxel takes the weighted sum of the voxels within `radius` along `axis`,
// the grid's edge voxels repeating beyond it. One voxel a work-item; neighbouring work-items read
// neighbouring floats along x, so every axis streams memory.
__kernel void smooth_axis(__global const float* src, __global float* dst, int4 n, int axis,
                          int radius, __global const float* weights) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= n.x || y >= n.y || z >= n.z) return;
    const int3 at = (int3)(x, y, z);
    const int size = axis == 0 ? n.x : axis == 1 ? n.y : n.z;
    const int i = axis == 0 ? x : axis == 1 ? y : z;
    const size_t stride = axis == 0 ? 1 : axis == 1 ? (size_t)n.x : (size_t)n.x * (size_t)n.y;
    const size_t base = (size_t)x + (size_t)n.x * ((size_t)y + (size_t)n.y * (size_t)z) -
                        (size_t)i * stride;
    float sum = 0.0f;
    for (int k = -radius; k <= radius; ++k)
        sum += weights[k + radius] * src[base + (size_t)clamp(i + k, 0, size - 1) * stride];
    dst[base + (size_t)i * stride] = sum;
}
