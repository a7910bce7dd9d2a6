// Empty-space skipping. The grid is cut into bricks of BRICK^3 voxels; brick_minmax records the
// smallest and largest value a trilinear sample in each brick can read (its voxels and the next
// layer, where interpolation reaches), occupancy marks, per render, the bricks whose value range
// can contribute, and skip_distance turns that into the Chebyshev distance (in bricks, capped) to
// the nearest occupied brick: a ray in a brick at distance k leaps out of the empty cube of
// 2k - 1 bricks around it at once.
#include "common/volume.clh"

__kernel void brick_minmax(__global const float* grid, int4 size, int4 bricks,
                           __global float2* out) {
    const int bx = get_global_id(0), by = get_global_id(1), bz = get_global_id(2);
    if (bx >= bricks.x || by >= bricks.y || bz >= bricks.z) return;
    const int x0 = bx * BRICK, y0 = by * BRICK, z0 = bz * BRICK;
    const int x1 = min(x0 + BRICK, size.x - 1), y1 = min(y0 + BRICK, size.y - 1),
              z1 = min(z0 + BRICK, size.z - 1);
    float lo = INFINITY, hi = -INFINITY;  // fmin/fmax skip NaN voxels: they sample as nothing
    for (int z = z0; z <= z1; ++z) {
        for (int y = y0; y <= y1; ++y) {
            const size_t row = voxel_index(size, 0, y, z);
            for (int x = x0; x <= x1; ++x) {
                const float v = grid[row + x];
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
        }
    }
    out[bx + bricks.x * (by + bricks.y * bz)] = (float2)(lo, hi);
}

// The occupancy kernels write 0 for an occupied brick and SKIP_CAP for an empty one, the input of
// skip_distance.
// A brick is occupied when the transfer function is non-zero somewhere in its value range.
// `nonzero_before[i]` counts the table entries below i with opacity > 0, so a range of entries is
// checked in O(1); the entries on both sides of the range count, as lookups interpolate.
__kernel void occupancy_from_table(__global const float2* minmax, int count,
                                   __global const int* nonzero_before, int table_size, float lo,
                                   float inv_range, __global uchar* occupied) {
    const int i = get_global_id(0);
    if (i >= count) return;
    const float2 m = minmax[i];
    if (!(m.x <= m.y)) {  // no finite voxel
        occupied[i] = SKIP_CAP;
        return;
    }
    const float scale = (float)(table_size - 1);
    const int first = (int)floor(clamp((m.x - lo) * inv_range, 0.0f, 1.0f) * scale);
    const int last =
        min((int)ceil(clamp((m.y - lo) * inv_range, 0.0f, 1.0f) * scale), table_size - 1);
    occupied[i] = nonzero_before[last + 1] - nonzero_before[first] > 0 ? 0 : SKIP_CAP;
}

// A brick is occupied when its value range meets [lo, hi]: the iso-value for surfaces, or
// (smallest positive float, inf) for a classified opacity channel.
__kernel void occupancy_from_range(__global const float2* minmax, int count, float lo, float hi,
                                   __global uchar* occupied) {
    const int i = get_global_id(0);
    if (i >= count) return;
    const float2 m = minmax[i];
    occupied[i] = (m.x <= hi && m.y >= lo) ? 0 : SKIP_CAP;
}

// One separable pass of the capped Chebyshev distance along `axis` (0, 1, 2):
// out(b) = min over |d| <= cap of max(|d|, in(b + d e_axis)). Fed with 0 for occupied bricks and
// cap for empty ones, three passes give min(cap, L-infinity distance to an occupied brick).
__kernel void skip_distance(__global const uchar* in, int4 bricks, int axis, int cap,
                            __global uchar* out) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= bricks.x || y >= bricks.y || z >= bricks.z) return;
    const int n = axis == 0 ? bricks.x : axis == 1 ? bricks.y : bricks.z;
    const int at = axis == 0 ? x : axis == 1 ? y : z;
    const int stride = axis == 0 ? 1 : axis == 1 ? bricks.x : bricks.x * bricks.y;
    const int i = x + bricks.x * (y + bricks.y * z);
    int best = in[i];
    for (int d = 1; d < best && d <= cap; ++d) {
        if (at - d >= 0) best = min(best, max(d, (int)in[i - d * stride]));
        if (at + d < n) best = min(best, max(d, (int)in[i + d * stride]));
    }
    out[i] = (uchar)best;
}

// A brick is occupied when it is occupied in either map (0 is occupied).
__kernel void occupancy_union(__global const uchar* a, __global const uchar* b, int count,
                              __global uchar* out) {
    const int i = get_global_id(0);
    if (i >= count) return;
    out[i] = min(a[i], b[i]);
}

// The bricks that the occupied ones reach when swept along `sweep` (in bricks): a brick is
// occupied when an occupied brick's cube meets its own moved by -lambda sweep for some lambda in
// [0, 1] (a hypertexture's drips hang below its surface). The sweep is cut into `steps` pieces
// less than a brick long on every axis; each piece takes every brick offset its box of offsets
// touches, so the continuous sweep is covered.
__kernel void occupancy_sweep(__global const uchar* in, int4 bricks, float4 sweep, int steps,
                              __global uchar* out) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= bricks.x || y >= bricks.y || z >= bricks.z) return;
    const int3 at = (int3)(x, y, z);
    uchar best = in[x + bricks.x * (y + bricks.y * z)];
    for (int j = 0; j < steps && best; ++j) {
        const float3 a = sweep.xyz * ((float)j / (float)steps);
        const float3 b = sweep.xyz * ((float)(j + 1) / (float)steps);
        const int3 lo = convert_int3(floor(fmin(a, b))), hi = convert_int3(ceil(fmax(a, b)));
        for (int dz = lo.z; dz <= hi.z; ++dz) {
            for (int dy = lo.y; dy <= hi.y; ++dy) {
                for (int dx = lo.x; dx <= hi.x; ++dx) {
                    const int3 c = at - (int3)(dx, dy, dz);
                    if (all(c >= 0) && all(c < bricks.xyz))
                        best = min(best, in[c.x + bricks.x * (c.y + bricks.y * c.z)]);
                }
            }
        }
    }
    out[x + bricks.x * (y + bricks.y * z)] = best;
}
