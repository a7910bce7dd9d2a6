// NaN voxels of a channel, filled before rendering (host/render/nan_fill.hpp says what they mean).
//   chunk_lowest: each work-item writes the smallest non-NaN value of CHUNK consecutive voxels
//                 (+INF if none) into partial[work-item]
//   lowest:       one work-item folds the partials into lowest[0]
//   nan_fill:     each voxel: itself unless NaN; else the mean of its non-NaN neighbours among the
//                 26 around it inside the grid, and with none the channel's smallest value (0
//                 where the channel has no value at all)
#include "common/volume.clh"

__kernel void chunk_lowest(__global const float* v, ulong count, __global float* partial) {
    const size_t chunk = get_global_id(0), begin = chunk * CHUNK;
    if (begin >= count) return;
    const size_t end = min(begin + (size_t)CHUNK, (size_t)count);
    float lowest = INFINITY;  // fmin skips NaN
    for (size_t i = begin; i < end; ++i) lowest = fmin(lowest, v[i]);
    partial[chunk] = lowest;
}

__kernel void lowest(__global const float* partial, int chunks, __global float* out) {
    float s = INFINITY;
    for (int k = 0; k < chunks; ++k) s = fmin(s, partial[k]);
    out[0] = s;
}

__kernel void nan_fill(__global const float* in, __global float* out, int4 n,
                       __global const float* lowest) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= n.x || y >= n.y || z >= n.z) return;
    const size_t at = voxel_index(n, x, y, z);
    const float v = in[at];
    if (!isnan(v)) {
        out[at] = v;
        return;
    }
    float sum = 0.0f;
    int count = 0;
    for (int dz = max(z - 1, 0); dz <= min(z + 1, n.z - 1); ++dz)
        for (int dy = max(y - 1, 0); dy <= min(y + 1, n.y - 1); ++dy)
            for (int dx = max(x - 1, 0); dx <= min(x + 1, n.x - 1); ++dx) {
                const float u = in[voxel_index(n, dx, dy, dz)];
                if (!isnan(u)) {
                    sum += u;
                    ++count;
                }
            }
    out[at] = count > 0 ? sum / (float)count : lowest[0] == INFINITY ? 0.0f : lowest[0];
}
