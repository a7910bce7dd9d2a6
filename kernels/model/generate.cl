// Materialises an expression (include/volart/expression.hpp) into a channel: every voxel gets the
// value of the generated function volart_expression at its centre. The function's OpenCL C is
// emitted by Expression::ToOpenCL and appended to this file at build time by the host.
#include "common/noise.clh"
#include "common/volume.clh"

float volart_expression(float3 p, float3 uvw, __global const float* params);

// i2w_*: rows of voxel index -> the grid's own space; params: one float per parameter (a dummy
// element when the expression has none).
__kernel void generate_expression(__global float* out, const int4 size, const float4 i2w_0,
                                  const float4 i2w_1, const float4 i2w_2,
                                  __global const float* params) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= size.x || y >= size.y || z >= size.z) return;
    const float3 index = (float3)((float)x, (float)y, (float)z);
    const float3 p = affine_point(i2w_0, i2w_1, i2w_2, index);
    const float3 uvw = (index + 0.5f) / convert_float3(size.xyz);
    out[voxel_index(size, x, y, z)] = volart_expression(p, uvw, params);
}
