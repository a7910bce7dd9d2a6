// Procedural scalar fields evaluated at voxel centres in world space. PROCEDURE selects the field
// at build time: 0 sphere, 1 torus, 2 blobs, 3 noise, 4 fbm, 5 turbulence (see Procedure in
// include/volart/model.hpp). procedural_field computes one voxel per work-item; the noise kinds
// have procedural_noise_rows as well, 16 voxels of a row per work-item with the float16 noise
// functions, which Generate uses on CPU devices.
#include "common/noise.clh"
#include "common/volume.clh"

#define VOLART_MAX_BLOBS 32

// Must match ProcedureParams in host/model/procedural.cpp.
typedef struct {
    float4 i2w[3];   // voxel index -> world, affine rows
    float4 center;   // xyz
    float4 axis;     // xyz: unit torus axis
    float4 shape;    // x radius, y major, z minor
    float4 blobs[VOLART_MAX_BLOBS];  // xyz centre, w radius
    int4 size;
    int blob_count, octaves, pad1, pad2;
    float4 noise;    // x frequency, y lacunarity, z gain
    float4 offset;   // xyz: added to p * frequency
} ProcedureParams;

inline float field_at(const ProcedureParams* P, float3 p) {
#if PROCEDURE == 0
    return P->shape.x - distance(p, P->center.xyz);
#elif PROCEDURE == 1
    const float3 q = p - P->center.xyz;
    const float h = dot(q, P->axis.xyz);
    const float r = length(q - h * P->axis.xyz);
    return P->shape.z - length((float2)(r - P->shape.y, h));
#elif PROCEDURE == 2
    float sum = 0.0f;
    for (int i = 0; i < P->blob_count; ++i) {
        const float3 d = p - P->blobs[i].xyz;
        sum += exp(-dot(d, d) / (P->blobs[i].w * P->blobs[i].w));
    }
    return sum;
#else
    const float3 q = p * P->noise.x + P->offset.xyz;
#if PROCEDURE == 3
    return improved_noise(q);
#elif PROCEDURE == 4
    return fbm_noise(q, P->octaves, P->noise.y, P->noise.z);
#else
    return turbulence_noise(q, P->octaves, P->noise.y, P->noise.z);
#endif
#endif
}

__kernel void procedural_field(__global float* out, const ProcedureParams params) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    const ProcedureParams* P = &params;
    if (x >= P->size.x || y >= P->size.y || z >= P->size.z) return;
    const float3 p = affine_point(P->i2w[0], P->i2w[1], P->i2w[2],
                                  (float3)((float)x, (float)y, (float)z));
    out[voxel_index(P->size, x, y, z)] = field_at(P, p);
}

#if PROCEDURE >= 3
// Voxels x0 .. x0 + 15 of row (y, z), x0 = 16 * get_global_id(0); a shorter last row piece.
__kernel void procedural_noise_rows(__global float* out, const ProcedureParams params) {
    const int x0 = get_global_id(0) * 16, y = get_global_id(1), z = get_global_id(2);
    const ProcedureParams* P = &params;
    if (x0 >= P->size.x || y >= P->size.y || z >= P->size.z) return;
    const float16 i = (float)x0 + (float16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const float j = (float)y, k = (float)z;
    // affine_point per lane: the y, z and translation parts are common to the row.
    const float3 row = (float3)(P->i2w[0].y * j + P->i2w[0].z * k + P->i2w[0].w,
                                P->i2w[1].y * j + P->i2w[1].z * k + P->i2w[1].w,
                                P->i2w[2].y * j + P->i2w[2].z * k + P->i2w[2].w);
    const float f = P->noise.x;
    const float16 qx = (P->i2w[0].x * i + row.x) * f + P->offset.x;
    const float16 qy = (P->i2w[1].x * i + row.y) * f + P->offset.y;
    const float16 qz = (P->i2w[2].x * i + row.z) * f + P->offset.z;
#if PROCEDURE == 3
    const float16 v = improved_noise16(qx, qy, qz);
#elif PROCEDURE == 4
    const float16 v = fbm_noise16(qx, qy, qz, P->octaves, P->noise.y, P->noise.z);
#else
    const float16 v = turbulence_noise16(qx, qy, qz, P->octaves, P->noise.y, P->noise.z);
#endif
    __global float* dst = out + voxel_index(P->size, x0, y, z);
    if (x0 + 16 <= P->size.x) {
        vstore16(v, 0, dst);
    } else {
        float lanes[16];
        vstore16(v, 0, lanes);
        for (int n = 0; n < P->size.x - x0; ++n) dst[n] = lanes[n];
    }
}
#endif
