// Rays from random image points (paper 2.2: rays need not be pixels, and one ray may write several
// pixels): after raycast.cl has stored each ray's result as a record, every pixel takes the result
// of the nearest ray within the footprint (a Voronoi fill; the background where none reaches).
// splat_claim has each ray claim the pixels of its footprint with a key of (distance, ray) through
// atomic_min, which gives the same winner whatever order the claims come in, so renders are
// deterministic; splat_resolve writes each pixel's winner through the generated write stage.
#include "render/ray.clh"
#include "render/result.clh"

// Keys: the squared distance in units of the footprint's, in 11 bits, above the ray's number.
#define SPLAT_RAY_BITS 20
#define SPLAT_NONE 0x7fffffff

__kernel void splat_clear(__global int* claims, int n) {
    const int i = get_global_id(0);
    if (i < n) claims[i] = SPLAT_NONE;
}

__kernel void splat_claim(__constant const RenderParams* P, __global int* claims) {
    const uint id = (uint)get_global_id(0);
    float2 q;
    if (!ray_image_point(P, id, &q)) return;
    const float r = P->footprint;
    const int x0 = max((int)floor(q.x - r), 0), x1 = min((int)floor(q.x + r), P->width - 1);
    const int y0 = max((int)floor(q.y - r), 0), y1 = min((int)floor(q.y + r), P->height - 1);
    const float inv_r2 = 1.0f / (r * r);
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            const float2 d = (float2)((float)x + 0.5f, (float)y + 0.5f) - q;
            const float d2 = dot(d, d) * inv_r2;
            if (d2 > 1.0f) continue;
            const int key = ((int)(d2 * 2047.0f) << SPLAT_RAY_BITS) | (int)id;
            atomic_min(&claims[(size_t)y * (size_t)P->width + (size_t)x], key);
        }
    }
}

__kernel void splat_resolve(__constant const RenderParams* P, __global const int* claims,
                            __global const float* records, OUTPUT_PARAMS) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= P->width || py >= P->height) return;
    const size_t pixel = (size_t)py * (size_t)P->width + (size_t)px;
    const int key = claims[pixel];
    const RayResult r = key == SPLAT_NONE
                            ? empty_result()
                            : load_record(records, (uint)key & ((1u << SPLAT_RAY_BITS) - 1u));
    write_result(P, &r, pixel, OUTPUT_PASS);
}
