// Generate: a built-in procedure (common/procedure.clh) evaluated at every voxel centre of a grid,
// LANES voxels a work-item (common/lanes.clh). PROCEDURE names the kind's function at build time
// (e.g. -DPROCEDURE=procedure_torus).
#include "common/control.clh"
#include "common/procedure.clh"

__kernel void procedural_field(__global float* out, const TargetGrid grid,
                               __global const ProcedureParams* params) {
    FOR_TARGET_ROWS(&grid, y, z) {
        const TargetVoxel t = target_voxel(&grid, y, z);
        row_store(PROCEDURE(params, t.p), out, t.at, t.count);
    }
}
