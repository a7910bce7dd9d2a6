// The transfer-function table of one render with its opacities corrected for the step size:
// a' = 1 - (1 - a)^step, where the table holds the opacity of one voxel of thickness. Done once per
// render over the table instead of once per sample (a power costs as much as a trilinear sample).
__kernel void step_corrected_table(__global const float4* table, int table_size, float step,
                                   __global float4* out) {
    const int i = get_global_id(0);
    if (i >= table_size) return;
    const float4 c = table[i];
    out[i] = (float4)(c.xyz, 1.0f - pow(1.0f - fmin(c.w, 1.0f), step));
}
