// Materialise: a control volume stored into COMPONENTS (1 to 4) channels, the value at each voxel
// centre (LANES voxels a work-item, common/lanes.clh).
#include "common/control.clh"

CONTROL_DECLARE(control);

__kernel void materialise(__global float* out_0, __global float* out_1, __global float* out_2,
                          __global float* out_3, const TargetGrid grid, CONTROL_ARGS(control)) {
    FOR_TARGET_ROWS(&grid, y, z) {
        const TargetVoxel t = target_voxel(&grid, y, z);
        const VFloat4 v = control(&t, CONTROL_PASS(control));
        row_store(v.x, out_0, t.at, t.count);
#if COMPONENTS > 1
        row_store(v.y, out_1, t.at, t.count);
#endif
#if COMPONENTS > 2
        row_store(v.z, out_2, t.at, t.count);
#endif
#if COMPONENTS > 3
        row_store(v.w, out_3, t.at, t.count);
#endif
    }
}
