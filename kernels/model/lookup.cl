// f_lookup as a modelling filter: classification of a whole channel into the opacity and colour
// channels of a volume object, with the same table lookup the ray caster uses per sample.
#include "common/transfer.clh"

__kernel void lookup_classify(__global const float* source, __global const float4* table,
                              int table_size, float lo, float inv_range, ulong count,
                              __global float* opacity, __global float* red, __global float* green,
                              __global float* blue) {
    const size_t i = get_global_id(0);
    if (i >= count) return;
    const float4 c = tf_lookup(table, table_size, lo, inv_range, source[i]);
    red[i] = c.x;
    green[i] = c.y;
    blue[i] = c.z;
    opacity[i] = c.w;
}
