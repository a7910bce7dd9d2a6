// f_scale(X, C): every voxel multiplied by the control volume at its centre (LANES voxels a
// work-item, common/lanes.clh).
#include "common/control.clh"

CONTROL_DECLARE(factor);

__kernel void scale(__global float* x, const TargetGrid grid, CONTROL_ARGS(factor)) {
    FOR_TARGET_ROWS(&grid, j, k) {
        const TargetVoxel t = target_voxel(&grid, j, k);
        const vfloat f = factor(&t, CONTROL_PASS(factor)).x;
        row_store(row_load(x, t.at, t.count) * f, x, t.at, t.count);
    }
}
