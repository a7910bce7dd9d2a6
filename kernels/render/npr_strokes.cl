// f_npr-shade (paper 4.2), the shading stage's strokes: candidates seeded on a lattice fixed to the
// object, each drawing its stroke where it lies on the visible surface of the render's depth
// buffer, splatted anti-aliased over the pixels; include/volart/npr.hpp gives the definition.
//   npr_strokes  one lattice cell a work-item: its candidate, its strokes (one per layer) and
//                their ink, summed per pixel as common/ink.clh says (the same sum whatever order
//                the strokes come in: deterministic)
//   npr_resolve  one pixel a work-item: ink = 1 - exp(-sum) on paper, and the buffers ink, tone and
//                stroke
// Build options: those of the render (the flat camera of render/ray.clh), STROKE_STYLE (the style's
// function below, host/render/npr.cpp's table) and DIRECTION (the first layer's direction: 0 from
// the normal, 1 from NprParams::world_direction, 2 from the curvature buffer's T1).
#include "common/ink.clh"
#include "render/ray.clh"

// A stroke on the image: a line through `centre` along unit `axis`, `length` long and `width`
// wide, its middle moved sideways by `bend` pixels.
typedef struct {
    float2 centre, axis;
    float length, width, darkness, bend;
} Stroke;

// What a style sees of a candidate: its image point, the first layer's unit direction there, the
// projected normal's length (0 facing the viewer, 1 edge-on), the tone and four random numbers of
// the layer.
typedef struct {
    float2 at, along;
    float slant, tone;
    float4 rnd;
} StrokeSite;

inline float2 turn(float2 v, float c, float s) { return (float2)(c * v.x - s * v.y, s * v.x + c * v.y); }

// Pencil (Fig 7a): one stroke along the turned projected normal; light thins the strokes out and
// makes them paler and narrower.
inline bool npr_pencil(__constant const NprParams* S, const StrokeSite* s, int layer,
                       Stroke* st) {
    const float shadow = 1.0f - s->tone;
    if (layer > 0 || s->rnd.x >= S->density * (1.0f - S->light * s->tone)) return false;
    st->axis = s->along;
    st->length = S->length * (0.35f + 0.65f * s->slant) * (0.75f + 0.5f * s->rnd.y);
    st->width = S->width * (0.75f + 0.5f * shadow);
    st->darkness = S->darkness * (0.4f + 0.6f * shadow);
    st->bend = S->wobble * st->length * (2.0f * s->rnd.z - 1.0f);
    return true;
}

// Prioritised hatching (Fig 7b): layer k, turned by kHatchTurn[k], draws its strokes of priority
// rnd.x below clamp(D * layers - k, 0, 1) for the darkness D that the tone asks.
__constant float2 kHatchTurn[4] = {(float2)(1.0f, 0.0f), (float2)(0.0f, 1.0f),
                                   (float2)(0.70710678f, 0.70710678f),
                                   (float2)(0.70710678f, -0.70710678f)};
inline bool npr_hatching(__constant const NprParams* S, const StrokeSite* s, int layer,
                         Stroke* st) {
    const float dark = S->density * (1.0f - s->tone);
    if (s->rnd.x >= clamp(dark * (float)S->layers - (float)layer, 0.0f, 1.0f)) return false;
    st->axis = turn(s->along, kHatchTurn[layer].x, kHatchTurn[layer].y);
    st->length = S->length * (0.8f + 0.4f * s->rnd.y);
    st->width = S->width;
    st->darkness = S->darkness;
    st->bend = S->wobble * st->length * (2.0f * s->rnd.z - 1.0f);
    return true;
}

// The image point (pixels) of world point x and its distance along its ray (the depth buffer's
// measure); false behind the eye.
inline bool project(__constant const RenderParams* P, float3 x, float2* image, float* t) {
    const float3 v = x - P->eye.xyz;
    const float z = dot(v, P->forward.xyz);
#if PERSPECTIVE
    if (!(z > 1e-6f * P->eye.w)) return false;
    const float2 q = (float2)(dot(v, P->right.xyz), dot(v, P->up.xyz)) / z;
    *t = length(v);
#else
    const float2 q = (float2)(dot(v, P->right.xyz), dot(v, P->up.xyz));
    *t = z;
#endif
    *image = (float2)((q.x / P->half_extent.x + 1.0f) * 0.5f * (float)P->width,
                      (1.0f - q.y / P->half_extent.y) * 0.5f * (float)P->height);
    return true;
}

// The image-plane direction (x right, y down) of world vector v.
inline float2 on_image(__constant const RenderParams* P, float3 v) {
    return (float2)(dot(v, P->right.xyz), -dot(v, P->up.xyz));
}

// The first layer's unit image direction at world point x with unit normal n, seen in pixel
// `pixel` (whose curvature buffer gives T1), 0 where it has none (a direction seen end-on).
inline float2 first_direction(__constant const RenderParams* P, __constant const NprParams* S,
                              float3 x, float3 n, __global const float* curvature, size_t pixel) {
#if DIRECTION == 1
    float2 a, b;
    float ta, tb;
    const float h = S->cell.w;
    if (!project(P, x, &a, &ta) || !project(P, x + h * S->world_direction.xyz, &b, &tb))
        return (float2)(0.0f);
    const float2 d = b - a;
#elif DIRECTION == 2
    const float2 d = on_image(P, vload3(0, curvature + pixel * 5 + 2));
#else
    const float2 d = on_image(P, n);
#endif
    const float len = length(d);
    if (!(len > 1e-6f)) return (float2)(0.0f);
    return turn(d / len, S->angle_cos, S->angle_sin);
}

// Whether the pixel's object is drawn.
inline bool drawn_id(__constant const NprParams* S, float id) {
    const int i = (int)id;
    return i >= 0 && i < 32 && ((S->id_mask >> (uint)i) & 1u);
}

// The paper's grain at a pixel: a fine and a coarser hash, 0 .. 1.
inline float grain_at(int x, int y) {
    return 0.5f * (random3((uint)x, (uint)y, 0x9a9e5u) +
                   random3((uint)(x >> 1), (uint)(y >> 1), 0x71b3u));
}

// Adds the stroke's ink to the sums of the pixels it covers that no nearer surface hides (depth
// below `t_hide`), and with S->clip only to those of the objects drawn.
inline void splat_stroke(__constant const RenderParams* P, __constant const NprParams* S,
                         const Stroke* st, float t_hide, __global const float* depth,
                         __global const float* id, __global uint* ink) {
    const float half_len = 0.5f * st->length;
    const float reach = half_len + st->width + fabs(st->bend) + 1.0f;
    const float2 across = (float2)(-st->axis.y, st->axis.x);
    const int x0 = max((int)floor(st->centre.x - reach), 0);
    const int x1 = min((int)floor(st->centre.x + reach), P->width - 1);
    const int y0 = max((int)floor(st->centre.y - reach), 0);
    const int y1 = min((int)floor(st->centre.y + reach), P->height - 1);
    const float edge = 0.5f * (st->width + 1.0f);
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            const float2 rel = (float2)((float)x + 0.5f, (float)y + 0.5f) - st->centre;
            const float u = dot(rel, st->axis) / half_len;
            const float bent = st->bend * fmax(1.0f - u * u, 0.0f);
            const float along = fmax(fabs(u) - 1.0f, 0.0f) * half_len;
            const float side = dot(rel, across) - bent;
            const float cover = clamp(edge - sqrt(along * along + side * side), 0.0f, 1.0f);
            if (!(cover > 0.0f)) continue;
            const size_t pixel = (size_t)y * (size_t)P->width + (size_t)x;
            const float dz = depth[pixel];
            if (dz < t_hide || (S->clip && (isinf(dz) || !drawn_id(S, id[pixel])))) continue;
            const float pressure = 0.55f + 0.45f * fmax(1.0f - u * u, 0.0f);
            const float grain = 1.0f - S->grain * grain_at(x, y);
            ink_add(ink, pixel, st->darkness * cover * pressure * grain);
        }
    }
}

// The unit normal and the tone (clamped to [0, 1]) at image point `at`, bilinear over the four
// pixels around it whose depth lies within S->hide of `d` (the surface of the pixel it is in).
inline float3 surface_at(__constant const RenderParams* P, __constant const NprParams* S,
                         float2 at, float d, __global const float* depth,
                         __global const float* normal, __global const float* shade, float* tone) {
    const float2 f = at - 0.5f;
    const int x0 = (int)floor(f.x), y0 = (int)floor(f.y);
    const float fx = f.x - (float)x0, fy = f.y - (float)y0;
    float3 n = (float3)(0.0f);
    float t = 0.0f, w_sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
        const int x = clamp(x0 + (k & 1), 0, P->width - 1), y = clamp(y0 + (k >> 1), 0, P->height - 1);
        const size_t q = (size_t)y * (size_t)P->width + (size_t)x;
        const float w = ((k & 1) ? fx : 1.0f - fx) * ((k >> 1) ? fy : 1.0f - fy);
        if (!(fabs(depth[q] - d) <= S->hide) || !(w > 0.0f)) continue;
        n += w * vload3(q, normal);
        t += w * shade[q];
        w_sum += w;
    }
    *tone = clamp(t / w_sum, 0.0f, 1.0f);  // the pixel `at` lies in always counts
    const float len = length(n);
    return len > 1e-12f ? n / len : (float3)(0.0f);
}


__kernel void npr_strokes(__constant const RenderParams* P, __constant const NprParams* S,
                          __constant const float4* plane, __global const float* depth,
                          __global const float* normal, __global const float* shade,
                          __global const float* id, __global const float* curvature,
                          __global uint* ink, __global uint* stroke_count) {
    const uint c = (uint)get_global_id(0);
    if (c >= (uint)S->cells.w) return;
    const int3 cell = (int3)((int)(c % (uint)S->cells.x),
                             (int)((c / (uint)S->cells.x) % (uint)S->cells.y),
                             (int)(c / ((uint)S->cells.x * (uint)S->cells.y)));
    const float3 jitter =
        (float3)(random3(c, 1u, P->seed), random3(c, 2u, P->seed), random3(c, 3u, P->seed));
    const float3 p = (convert_float3(cell) + jitter) * S->cell.xyz - 0.5f;
    const float3 x = affine_point(P->i2w[0], P->i2w[1], P->i2w[2], p);
    float2 at;
    float t;
    if (!project(P, x, &at, &t)) return;
    if (!(at.x >= 0.0f && at.y >= 0.0f && at.x < (float)P->width && at.y < (float)P->height))
        return;
    const int px = (int)at.x, py = (int)at.y;
    const size_t pixel = (size_t)py * (size_t)P->width + (size_t)px;
    const float d = depth[pixel];
    if (isinf(d) || !drawn_id(S, id[pixel])) return;
    const float3 n = vload3(pixel, normal);
    const Ray ray = generate_ray(P, plane, (float2)((float)px + 0.5f, (float)py + 0.5f), 0u);
    const float3 hit = ray.origin + d * ray.dir;
    // On the visible surface: within half a cell of its tangent plane.
    if (!(fabs(dot(x - hit, n)) <= 0.5f * S->cell.w)) return;
    // The stroke answers to the normal and tone at its very image point, interpolated from the
    // pixels around it on the same surface: they then change smoothly as the view moves. It is
    // kept with probability |N . ray|, which evens out the foreshortening (strokes per pixel, not
    // per unit area).
    float tone;
    const float3 n_at = surface_at(P, S, at, d, depth, normal, shade, &tone);
    if (random3(c, 4u, P->seed) >= fmax(fabs(dot(n_at, ray.dir)), 0.15f)) return;
    StrokeSite site;
    site.at = at;
    const float2 along = first_direction(P, S, x, n_at, curvature, pixel);
    site.along = dot(along, along) > 0.0f
                     ? along
                     : (float2)(cos(6.2831853f * random3(c, 5u, P->seed)),
                                sin(6.2831853f * random3(c, 5u, P->seed)));
    site.slant = fmin(length(on_image(P, n_at)), 1.0f);
    site.tone = tone;
    // Strokes stop at surfaces nearer than the candidate by more than a stroke's depth.
    const float t_hide = t - S->hide;
    for (int k = 0; k < S->layers; ++k) {
        const uint stream = 16u + 4u * (uint)k;
        site.rnd = (float4)(random3(c, stream, P->seed), random3(c, stream + 1u, P->seed),
                            random3(c, stream + 2u, P->seed), random3(c, stream + 3u, P->seed));
        Stroke st;
        st.centre = at;
        if (!STROKE_STYLE(S, &site, k, &st)) continue;
        atomic_inc(stroke_count);
        splat_stroke(P, S, &st, t_hide, depth, id, ink);
    }
}

__kernel void npr_resolve(__constant const RenderParams* P, __constant const NprParams* S,
                          __constant const float4* plane, __global const uint* ink_sum,
                          __global const float* depth, __global const float* normal,
                          __global const float* shade, __global const float* id,
                          __global const float* curvature, __global float* color,
                          __global float* ink_out, __global float* tone_out,
                          __global float* stroke_out) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= P->width || py >= P->height) return;
    const size_t pixel = (size_t)py * (size_t)P->width + (size_t)px;
    const float ink = ink_of(ink_sum[pixel]);
    const float d = depth[pixel];
    const bool hit = !isinf(d);
    const bool drawn = !hit || drawn_id(S, id[pixel]);
    float2 along = (float2)(0.0f);
    if (hit && drawn) {
        const float3 n = vload3(pixel, normal);
        const Ray ray = generate_ray(P, plane, (float2)((float)px + 0.5f, (float)py + 0.5f), 0u);
        along = first_direction(P, S, ray.origin + d * ray.dir, n, curvature, pixel);
    }
    if (drawn) {
        const float3 c = mix(S->paper.xyz, S->ink.xyz, ink);
        vstore4((float4)(c, 1.0f), pixel, color);
    }
    ink_out[pixel] = drawn ? ink : 0.0f;
    tone_out[pixel] = hit && drawn ? clamp(shade[pixel], 0.0f, 1.0f) : 0.0f;
    vstore2(along, pixel, stroke_out);
}
