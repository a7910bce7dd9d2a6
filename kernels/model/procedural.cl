// Procedural scalar fields evaluated at voxel centres in world space. PROCEDURE selects the field
// at build time: 0 sphere, 1 torus, 2 blobs (see Procedure in include/volart/model.hpp).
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
    int blob_count, pad0, pad1, pad2;
} ProcedureParams;

inline float field_at(const ProcedureParams* P, float3 p) {
#if PROCEDURE == 0
    return P->shape.x - distance(p, P->center.xyz);
#elif PROCEDURE == 1
    const float3 q = p - P->center.xyz;
    const float h = dot(q, P->axis.xyz);
    const float r = length(q - h * P->axis.xyz);
    return P->shape.z - length((float2)(r - P->shape.y, h));
#else
    float sum = 0.0f;
    for (int i = 0; i < P->blob_count; ++i) {
        const float3 d = p - P->blobs[i].xyz;
        sum += exp(-dot(d, d) / (P->blobs[i].w * P->blobs[i].w));
    }
    return sum;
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
