// The gradient volume of a channel: central differences at every voxel (clamped at the edges), in
// index units. Interpolating it trilinearly gives exactly the ray caster's gradient definition,
// central differences of the trilinear field one voxel apart, for 8 float4 reads a sample instead
// of 48 floats.
#include "common/volume.clh"

__kernel void gradient_volume(__global const float* grid, int4 size, __global float4* out) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= size.x || y >= size.y || z >= size.z) return;
    const float gx = grid[voxel_index(size, min(x + 1, size.x - 1), y, z)] -
                     grid[voxel_index(size, max(x - 1, 0), y, z)];
    const float gy = grid[voxel_index(size, x, min(y + 1, size.y - 1), z)] -
                     grid[voxel_index(size, x, max(y - 1, 0), z)];
    const float gz = grid[voxel_index(size, x, y, min(z + 1, size.z - 1))] -
                     grid[voxel_index(size, x, y, max(z - 1, 0))];
    out[voxel_index(size, x, y, z)] = (float4)(0.5f * gx, 0.5f * gy, 0.5f * gz, 0.0f);
}
