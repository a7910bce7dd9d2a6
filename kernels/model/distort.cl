// f_distort(X, C): every voxel takes X's value at its centre moved by the control volume's
// world-space offset, read trilinearly (LANES voxels a work-item, common/lanes.clh).
// ZERO_OUTSIDE 1: 0 beyond X's box, else the edge voxels.
#include "common/control.clh"

CONTROL_DECLARE(offset);

// w2i: X's world -> index map (the target grid is X's own grid).
__kernel void distort(__global const float* x, __global float* out, const TargetGrid grid,
                      const AffineMap w2i, CONTROL_ARGS(offset)) {
    FOR_TARGET_ROWS(&grid, j, k) {
        const TargetVoxel t = target_voxel(&grid, j, k);
        const VFloat4 d = offset(&t, CONTROL_PASS(offset));
        const vfloat qx = t.p.x + d.x, qy = t.p.y + d.y, qz = t.p.z + d.z;
        const vfloat ix = affine_row(w2i.m, qx, qy, qz), iy = affine_row(w2i.m + 4, qx, qy, qz),
                     iz = affine_row(w2i.m + 8, qx, qy, qz);
        const vfloat v = lanes_trilinear(x, grid.size, ix, iy, iz);
        row_store(grid_inside(grid.size, ZERO_OUTSIDE, ix, iy, iz) ? v : (vfloat)0.0f, out, t.at,
                  t.count);
    }
}
