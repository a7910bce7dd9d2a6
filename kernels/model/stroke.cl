// f_stroke(X, C_att): stroke_candidates draws one candidate per cell of a world lattice (jitter and
// acceptance from a hash of the cell index and the seed) and stores a record per cell;
// stroke_apply gathers, per voxel, the records of the cells within a stroke's reach in ascending
// cell order and blends their coverage into X; stroke_count counts the accepted records.
// Contraction is off and the host builds with -cl-fp32-correctly-rounded-divide-sqrt, so candidate
// positions are the same on every device and a C++ reference can reproduce them bit for bit.
#pragma OPENCL FP_CONTRACT OFF

#include "common/control.clh"
#include "common/random.clh"

#define STROKE_MAX_ATTRACTORS 16

// Must match StrokeParams in host/model/stroke.cpp.
typedef struct {
    float4 origin;     // xyz: world minimum of the lattice; w: cell edge (spacing)
    int4 cells;        // xyz: cells per axis; w: all cells
    float4 shape;      // x radius, y half length, z softness, w reach in cells (with a margin)
    float4 direction;  // xyz: unit axis for kDirection and the gradient fallback
    float4 accept;     // x density, y jitter, z min_value, w max_value
    int shape_kind;    // 0 sphere, 1 ellipsoid, 2 capsule
    int orientation;   // 0 gradient, 1 direction, 2 random
    int blend;         // 0 max, 1 add, 2 replace
    int value_from_source;
    float value;
    uint seed;
    int attractor_count;
    int pad0;
    float4 attractor[STROKE_MAX_ATTRACTORS];  // xyz position, w strength
    float attractor_radius[STROKE_MAX_ATTRACTORS];
} StrokeParams;

CONTROL_DECLARE(density);

// The hash streams of a cell: jitter x, y, z, acceptance, random axis.
#define STREAM_ACCEPT 3u
#define STREAM_AXIS_Z 4u
#define STREAM_AXIS_PHI 5u

inline float attractor_factor(const StrokeParams* P, float3 c) {
    float sum = 0.0f;
    for (int i = 0; i < P->attractor_count; ++i) {
        const float3 d = c - P->attractor[i].xyz;
        const float r = P->attractor_radius[i];
        sum += P->attractor[i].w * exp(-dot(d, d) / (r * r));
    }
    return fmax(0.0f, 1.0f + sum);
}

inline float3 random_axis(uint cell, uint seed) {
    const float z = 2.0f * random3(cell, STREAM_AXIS_Z, seed) - 1.0f;
    const float phi = 2.0f * random3(cell, STREAM_AXIS_PHI, seed);
    const float s = sqrt(fmax(0.0f, 1.0f - z * z));
    return (float3)(s * cospi(phi), s * sinpi(phi), z);
}

// records[2 c]: centre xyz and the stroke's value, NaN when rejected; records[2 c + 1]: unit axis.
// w2i_*: X's world -> index rows; g2w_*: index-space -> world-space gradient rows.
__kernel void stroke_candidates(__global const float* x, const int4 size, const float4 w2i_0,
                                const float4 w2i_1, const float4 w2i_2, const float4 g2w_0,
                                const float4 g2w_1, const float4 g2w_2, const StrokeParams P,
                                __global float4* records, CONTROL_ARGS(density)) {
    const int cell = get_global_id(0);
    if (cell >= P.cells.w) return;
    const int ci = cell % P.cells.x, cj = (cell / P.cells.x) % P.cells.y;
    const int ck = cell / (P.cells.x * P.cells.y);
    const uint h = (uint)cell;
    const float3 r =
        (float3)(random3(h, 0u, P.seed), random3(h, 1u, P.seed), random3(h, 2u, P.seed));
    const float3 in_cell =
        (float3)((float)ci, (float)cj, (float)ck) + 0.5f + P.accept.y * (r - 0.5f);
    const float3 c = P.origin.xyz + in_cell * P.origin.w;

    const float3 index = affine_point(w2i_0, w2i_1, w2i_2, c);
    TargetVoxel at_c;  // not a voxel: the density control is built to read at its points
    at_c.at = 0;
    at_c.count = 1;
    at_c.p = c;
    at_c.uvw = (index + 0.5f) / convert_float3(size.xyz);
    at_c.row_y = c.y;
    at_c.row_z = c.z;
    at_c.row_v = at_c.uvw.y;
    at_c.row_w = at_c.uvw.z;
    const float p =
        P.accept.x * density(&at_c, CONTROL_PASS(density)).x * attractor_factor(&P, c);
    const float xc = sample_trilinear(x, size, index);
    const bool keep = random3(h, STREAM_ACCEPT, P.seed) < clamp(p, 0.0f, 1.0f) &&
                      xc >= P.accept.z && xc <= P.accept.w;

    float3 axis = P.direction.xyz;
    if (P.orientation == 0) {
        const float3 g = affine_vector(g2w_0, g2w_1, g2w_2, gradient_central(x, size, index));
        const float len = length(g);
        if (len > 0.0f) axis = g / len;
    } else if (P.orientation == 2) {
        axis = random_axis(h, P.seed);
    }
    const float value = P.value_from_source ? xc : P.value;
    records[2 * cell] = (float4)(c, keep ? value : NAN);
    records[2 * cell + 1] = (float4)(axis, 0.0f);
}

// A stroke's coverage at offset d from its centre: from the normalised distance s (1 on the
// stroke's surface), 1 inside a solid stroke, or falling linearly to 0 over the soft edge.
inline float stroke_coverage(const StrokeParams* P, float3 d, float3 axis) {
    const float radius = P->shape.x, half_length = P->shape.y, softness = P->shape.z;
    float s;
    if (P->shape_kind == 1) {
        const float t = dot(d, axis);
        s = length((float2)(t / half_length, length(d - t * axis) / radius));
    } else if (P->shape_kind == 2) {
        const float t = clamp(dot(d, axis), -half_length, half_length);
        s = length(d - t * axis) / radius;
    } else {
        s = length(d) / radius;
    }
    if (softness == 0.0f) return s <= 1.0f ? 1.0f : 0.0f;
    return clamp((1.0f - s) / softness, 0.0f, 1.0f);
}

__kernel void stroke_apply(__global const float* x, __global float* out, const TargetGrid grid,
                           const StrokeParams P, __global const float4* records) {
    FOR_TARGET_ROWS(&grid, j, k) {
        const TargetVoxel t = target_voxel(&grid, j, k);
        const float3 u = (t.p - P.origin.xyz) / P.origin.w;
        const int3 lo = max(convert_int3(floor(u - P.shape.w)), (int3)(0));
        const int3 hi = min(convert_int3(floor(u + P.shape.w)), P.cells.xyz - 1);
        float v = x[t.at];
        for (int ck = lo.z; ck <= hi.z; ++ck) {
            for (int cj = lo.y; cj <= hi.y; ++cj) {
                for (int ci = lo.x; ci <= hi.x; ++ci) {
                    const int cell = ci + P.cells.x * (cj + P.cells.y * ck);
                    const float4 rec = records[2 * cell];
                    if (isnan(rec.w)) continue;
                    const float cov = stroke_coverage(&P, t.p - rec.xyz, records[2 * cell + 1].xyz);
                    if (cov <= 0.0f) continue;
                    if (P.blend == 0) {
                        v = fmax(v, rec.w * cov);
                    } else if (P.blend == 1) {
                        v += rec.w * cov;
                    } else {
                        v = mix(v, rec.w, cov);
                    }
                }
            }
        }
        out[t.at] = v;
    }
}

__kernel void stroke_count(__global const float4* records, const int cells, __global uint* count) {
    const int cell = get_global_id(0);
    if (cell < cells && !isnan(records[2 * cell].w)) atomic_inc(count);
}
