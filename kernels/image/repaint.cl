// f_repaint (paper 5, "2+D" pen-and-ink): strokes drawn in image space from the render's buffers.
// Candidates on a jittered grid of `spacing` pixels; a candidate on a hit pixel draws when its
// priority, its cell's rank in a blue-noise mask (host/image/blue_noise.hpp), is below the darkness
// its tone asks, density * (1 - tone)^gamma, so dark areas get more ink and light ones an even few;
// pen strokes follow the direction field both ways from the candidate (streamlines, a pixel a step)
// and stop at silhouettes, stipples are dots. Ink adds up as common/ink.clh says (the same image
// whatever the order). include/volart/image_passes.hpp (Repaint)
// documents it. Build options: REPAINT_STIPPLE (dots, else streamlines), REPAINT_DIRECTION (0 the
// curvature buffer's T1 on the image, 1 the iso-lines of depth, 2 a fixed direction).
#include "common/ink.clh"
#include "common/random.clh"
#include "image/repaint_layout.h"

#define MASK_SIZE 64

inline float2 turned(float2 v, float c, float s) {
    return (float2)(c * v.x - s * v.y, s * v.x + c * v.y);
}

inline bool shows(__global const float* depth, const RepaintParams* R, int x, int y, float z0) {
    if (x < 0 || y < 0 || x >= R->width_px || y >= R->height_px) return false;
    const float z = depth[(size_t)y * (size_t)R->width_px + (size_t)x];
    return !isinf(z) && fabs(z - z0) <= R->max_jump * z0;
}

// The unit stroke direction at pixel (x, y) (x right, y down), 0 where the field has none.
inline float2 field_at(__global const float* depth, __global const float* curvature,
                       const RepaintParams* R, int x, int y) {
    const size_t i = (size_t)y * (size_t)R->width_px + (size_t)x;
#if REPAINT_DIRECTION == 0
    const float3 t1 = vload3(0, curvature + i * 5 + 2);
    float2 d = (float2)(dot(t1, R->right.xyz), -dot(t1, R->up.xyz));
#elif REPAINT_DIRECTION == 1
    // Along the iso-lines of depth: across its gradient (one-sided at a silhouette).
    const float z = depth[i];
    const float zl = shows(depth, R, x - 1, y, z) ? depth[i - 1] : z;
    const float zr = shows(depth, R, x + 1, y, z) ? depth[i + 1] : z;
    const float zu = shows(depth, R, x, y - 1, z) ? depth[i - (size_t)R->width_px] : z;
    const float zd = shows(depth, R, x, y + 1, z) ? depth[i + (size_t)R->width_px] : z;
    float2 d = (float2)(-(zd - zu), zr - zl);
#else
    float2 d = (float2)(1.0f, 0.0f);
#endif
    const float len = length(d);
    if (!(len > 1e-12f)) return (float2)(0.0f);
    return turned(d / len, R->turn_cos, R->turn_sin);
}

// Adds a segment's (or, a == b, a dot's) ink: the pixels within half the width of the segment
// whose projection on it falls in [0, 1) (so that consecutive segments share no pixel), or of the
// dot.
inline void splat_segment(const RepaintParams* R, float2 a, float2 b, __global uint* ink) {
    const float half_w = 0.5f * R->width;
    const float2 ab = b - a;
    const float len2 = dot(ab, ab);
    const int x0 = max((int)floor(fmin(a.x, b.x) - half_w - 1.0f), 0);
    const int x1 = min((int)floor(fmax(a.x, b.x) + half_w + 1.0f), R->width_px - 1);
    const int y0 = max((int)floor(fmin(a.y, b.y) - half_w - 1.0f), 0);
    const int y1 = min((int)floor(fmax(a.y, b.y) + half_w + 1.0f), R->height_px - 1);
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            const float2 q = (float2)((float)x + 0.5f, (float)y + 0.5f) - a;
            float dist;
            if (len2 > 0.0f) {
                const float t = dot(q, ab) / len2;
                if (t < 0.0f || t >= 1.0f) continue;
                dist = length(q - t * ab);
            } else {
                dist = length(q);
            }
            const float cover = clamp(half_w + 0.5f - dist, 0.0f, 1.0f);
            if (!(cover > 0.0f)) continue;
            ink_add(ink, (size_t)y * (size_t)R->width_px + (size_t)x, R->darkness * cover);
        }
    }
}

__kernel void repaint_strokes(__constant const RepaintParams* RP, __global const float* depth,
                              __global const float* shade, __global const float* curvature,
                              __global const float* priorities, __global uint* ink) {
    const RepaintParams R = *RP;
    const uint c = (uint)get_global_id(0);
    if (c >= (uint)R.cells) return;
    const int cx = (int)(c % (uint)R.cells_x), cy = (int)(c / (uint)R.cells_x);
    const float2 at = ((float2)((float)cx, (float)cy) +
                       (float2)(random3(c, 1u, R.seed), random3(c, 2u, R.seed))) *
                      R.spacing;
    const int px = (int)at.x, py = (int)at.y;
    if (px >= R.width_px || py >= R.height_px) return;
    const size_t i = (size_t)py * (size_t)R.width_px + (size_t)px;
    const float z0 = depth[i];
    if (isinf(z0)) return;
    const float tone = clamp(shade[i], 0.0f, 1.0f);
    const float priority =
        priorities[(cy + R.mask_y) % MASK_SIZE * MASK_SIZE + (cx + R.mask_x) % MASK_SIZE];
    if (priority >= R.density * pow(1.0f - tone, R.gamma)) return;
#if REPAINT_STIPPLE
    splat_segment(&R, at, at, ink);
#else
    // Both ways from the candidate, a pixel a step, the field's sign kept from step to step.
    const float2 start = field_at(depth, curvature, &R, px, py);
    if (!(dot(start, start) > 0.0f)) return;
    const int steps = (int)(0.5f * R.length + 0.5f);
    for (int way = 0; way < 2; ++way) {
        float2 p = at, d = way ? -start : start;
        for (int k = 0; k < steps; ++k) {
            const float2 next = p + d;
            const int nx = (int)floor(next.x), ny = (int)floor(next.y);
            if (!shows(depth, &R, nx, ny, z0)) break;
            splat_segment(&R, p, next, ink);
            p = next;
            const float2 f = field_at(depth, curvature, &R, nx, ny);
            if (!(dot(f, f) > 0.0f)) break;
            d = dot(f, d) < 0.0f ? -f : f;
        }
    }
#endif
}

__kernel void repaint_resolve(__constant const RepaintParams* R, __global const uint* ink_sum,
                              __global float* color, __global float* ink_out) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= R->width_px || y >= R->height_px) return;
    const size_t i = (size_t)y * (size_t)R->width_px + (size_t)x;
    const float ink = ink_of(ink_sum[i]);
    vstore4((float4)(mix(R->paper.xyz, R->ink.xyz, ink), 1.0f), i, color);
    ink_out[i] = ink;
}
