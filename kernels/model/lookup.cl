// f_lookup as a modelling filter: channels defined by the transfer-function table (the one the
// ray caster reads per sample) looked up from a control volume of any kind, LANES voxels a
// work-item (common/lanes.clh). OUTPUTS (1 to 4) is the number of channels written.
#include "common/control.clh"
#include "common/transfer.clh"

CONTROL_DECLARE(source);

// out_k (k < OUTPUTS) gets component component.s[k] (0 red, 1 green, 2 blue, 3 opacity).
__kernel void lookup(__global float* out_0, __global float* out_1, __global float* out_2,
                     __global float* out_3, const int4 component, const TargetGrid grid,
                     __global const float* table, __global const float* pairs,
                     const int table_size, const float lo, const float inv_range,
                     CONTROL_ARGS(source)) {
    FOR_TARGET_ROWS(&grid, j, k) {
        const TargetVoxel t = target_voxel(&grid, j, k);
        const vfloat v = source(&t, CONTROL_PASS(source)).x;
#ifdef CONTROL_KEEP_NAN
        const TableEntry e = tf_entry(table_size, lo, inv_range, v, true);
#else
        const TableEntry e = tf_entry(table_size, lo, inv_range, v, false);  // control.clh: no NaN
#endif
#define LOOKUP_OUT(n, c) \
    row_store(tf_component(table, pairs, table_size, e, c), out_##n, t.at, t.count)
        LOOKUP_OUT(0, component.s0);
#if OUTPUTS > 1
        LOOKUP_OUT(1, component.s1);
#endif
#if OUTPUTS > 2
        LOOKUP_OUT(2, component.s2);
#endif
#if OUTPUTS > 3
        LOOKUP_OUT(3, component.s3);
#endif
    }
}
