// CPU fast path of DVR (post- and pre-classified) and of iso-surfaces (the CT head benchmark's
// modes), a schedule of the same stages as raycast.cl for LANES rays at once (the device's width):
// each work-item marches a packet of PK_TILE_X x PK_TILE_Y neighbouring rays (4 x 4 at 16 lanes,
// 4 x 2 at 8, 2 x 2 at 4) in the lanes of vector values, with per-lane masks, and reads the volume,
// the skip map and the brick minima through gathers, the table and the gradient volume a float4
// a lane (common/packet.clh); its results go through the same write stage (result.clh). It exists
// because PoCL runs the one-ray kernel one ray at a time in scalar code (its vectoriser needs a
// straight-line work-item body, which a data-dependent march is not; docs/performance.md), at
// about 230 cycles a sample; the packets take about 70. Each lane does exactly what the one-ray
// march does for its ray (the same lattice, leaps, samples, compositing and early termination, or
// the same crossing, bisection and shading), so the images agree to rounding; Render picks it on
// CPU devices for renders with the pixel ray set and filters that have a lane form. Its arguments
// are raycast's, so one binding serves both.
#include "common/packet.clh"
#include "render/march.clh"

// random3 (common/random.clh) at a packet's pixels.
VOLART_DEFINE_HASH_U32(hash_u32_pk, pku)
inline pkf random3_pk(pku a, pku b, uint seed) {
    const pku h = hash_u32_pk(a ^ hash_u32_pk(b ^ hash_u32(seed)));
    return PK_TO_FLOAT(h >> 8) * (1.0f / 16777216.0f);
}

// The filter hooks take the parameters in __constant memory (the kernel's params_out), not the
// march's private copy.
#define PACKET_FILTERS (CUTAWAY_FILTERS || SAMPLE_FILTERS || NORMAL_FILTERS)
#define HOOK_PASS params_out, filter_block, RENDER_CONTROL_PASS
#if defined(__clang__) && __has_builtin(__builtin_elementwise_ceil)
#define PK_CEIL(v) __builtin_elementwise_ceil(v)
#else
#define PK_CEIL(v) ceil(v)
#endif

VOLART_INLINE Pk3 pk_along(Pk3 o, pkf t, Pk3 d) {
    return pk3(o.x + t * d.x, o.y + t * d.y, o.z + t * d.z);
}

VOLART_INLINE pkf pk_dot(Pk3 a, Pk3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

VOLART_INLINE Pk3 pk_scale(Pk3 a, pkf s) { return pk3(a.x * s, a.y * s, a.z * s); }

VOLART_INLINE Pk3 pk_normalize(Pk3 a) { return pk_scale(a, rsqrt(pk_dot(a, a))); }

VOLART_INLINE Pk3 pk_affine(float4 r0, float4 r1, float4 r2, Pk3 x, float w) {
    return pk3(r0.x * x.x + r0.y * x.y + r0.z * x.z + r0.w * w,
               r1.x * x.x + r1.y * x.y + r1.z * x.z + r1.w * w,
               r2.x * x.x + r2.y * x.y + r2.z * x.z + r2.w * w);
}

VOLART_INLINE Pk3 pk_select(Pk3 a, Pk3 b, pki m) {
    return pk3(select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m));
}

// x^w for the specular power, 0 below `cut` (where x^w < 2^-100; see the kernel's spec_cut):
// without the cut the squarings and the products after them reach denormal floats, whose
// arithmetic takes microcode assists on x86 (a sixth of the frame). By squarings where w is a
// whole number up to 64 (the default 32 is five), within about 4e-6 relative; else pk_pow.
VOLART_INLINE pkf pk_power(pkf x, float w, float cut) {
    const pki zero = x < cut;
    pkf r = 1.0f;
    if (w == VOLART_FLOOR1(w) && w <= 64.0f) {
        pkf b = select(x, (pkf)1.0f, zero);
        for (int e = (int)w; e; e >>= 1) {
            if (e & 1) r *= b;
            if (e > 1) b *= b;
        }
    } else {
        r = pk_pow(select(x, (pkf)1.0f, zero), w);
    }
    return select(r, (pkf)0.0f, zero);
}

// The gradient volume's xyz, interpolated like sample_trilinear4.
VOLART_INLINE Pk3 pk_gradient(__global const float4* gradients, const PkCell* c) {
    pkf x[8], y[8], z[8];
    for (int k = 0; k < 8; ++k) {
        pkf unused;
        pk_gather4(gradients, c->corner[k], &x[k], &y[k], &z[k], &unused);
    }
    return pk3(pk_lerp8(x, c), pk_lerp8(y, c), pk_lerp8(z, c));
}

// tf_entry for a packet of values; the returned fraction is 0 and `transparent` set where a value
// is NaN.
VOLART_INLINE pki pk_entry(const RenderParams* P, pkf value, pkf* f, pki* transparent) {
    *transparent = isnan(value);
    const pkf v = select(value, (pkf)P->lut_lo, *transparent);
    const pkf t =
        fmin(fmax((v - P->lut_lo) * P->lut_inv_range, 0.0f), 1.0f) * (float)(P->lut_size - 1);
    const pki i = min(PK_TO_INT(t), P->lut_size - 2);
    *f = t - PK_TO_FLOAT(i);
    return i;
}

// The table's colour and opacity at entries i (fraction f towards i + 1), as tf_lookup
// interpolates them: each entry's float4 one load a lane.
VOLART_INLINE void pk_table4(__global const float4* lut, pki i, pkf f, pkf* r, pkf* g, pkf* b,
                             pkf* a) {
    pkf r0, g0, b0, a0, r1, g1, b1, a1;
    pk_gather4(lut, i, &r0, &g0, &b0, &a0);
    pk_gather4(lut, i + 1, &r1, &g1, &b1, &a1);
    *r = r0 + (r1 - r0) * f;
    *g = g0 + (g1 - g0) * f;
    *b = b0 + (b1 - b0) * f;
    *a = a0 + (a1 - a0) * f;
}

// step_opacity (render/march.clh) for a packet: the opacity of one step from the opacity per
// voxel, by vpow where the one-ray march takes native exp2 and log2.
VOLART_INLINE pkf pk_step_opacity(const RenderParams* P, pkf opacity) {
    const pkf a = fmin(opacity, 1.0f);
    return select((pkf)0.0f, 1.0f - vpow(fmax(1.0f - a, 1e-30f), P->opacity_exponent), a > 0.0f);
}

// beyond_grid for a packet of points.
VOLART_INLINE pki pk_beyond(const RenderParams* P, Pk3 p) {
    return (p.x < -0.5f) | (p.y < -0.5f) | (p.z < -0.5f) | (p.x > (float)P->size.x - 0.5f) |
           (p.y > (float)P->size.y - 0.5f) | (p.z > (float)P->size.z - 0.5f);
}

// brick_of and brick_index for a packet of points.
VOLART_INLINE pki pk_brick(const RenderParams* P, Pk3 p, pki* bx, pki* by, pki* bz) {
    const int4 n = P->size, nb = P->bricks;
    *bx = min(__builtin_convertvector(fmin(fmax(p.x, 0.0f), (float)(n.x - 1)), pki) / BRICK,
              nb.x - 1);
    *by = min(__builtin_convertvector(fmin(fmax(p.y, 0.0f), (float)(n.y - 1)), pki) / BRICK,
              nb.y - 1);
    *bz = min(__builtin_convertvector(fmin(fmax(p.z, 0.0f), (float)(n.z - 1)), pki) / BRICK,
              nb.z - 1);
    return *bx + nb.x * (*by + nb.y * *bz);
}

// One axis of cube_exit: where the ray leaves the slab of bricks b - (k - 1) .. b + k - 1.
VOLART_INLINE pkf pk_slab_exit(pkf o, pkf d, pki b, pki k, int bricks) {
    const pki lo_b = b - (k - 1), hi_b = b + k;
    const pkf lo = select(PK_TO_FLOAT(lo_b * BRICK), (pkf)(-INFINITY), lo_b <= 0);
    const pkf hi = select(PK_TO_FLOAT(hi_b * BRICK), (pkf)(INFINITY), hi_b >= bricks);
    const pkf safe_d = select(d, (pkf)(1e-30f), fabs(d) < 1e-30f);
    // cube_exit's larger of the two faces' parameters, with one division: the face ahead
    return (select(lo, hi, safe_d > 0.0f) - o) / safe_d;
}

// cube_exit for a packet of rays o + t d in bricks (bx, by, bz), with cubes of k >= 1.
VOLART_INLINE pkf pk_cube_exit(const RenderParams* P, Pk3 o, Pk3 d, pki bx, pki by, pki bz, pki k) {
    return fmin(fmin(pk_slab_exit(o.x, d.x, bx, k, P->bricks.x),
                     pk_slab_exit(o.y, d.y, by, k, P->bricks.y)),
                pk_slab_exit(o.z, d.z, bz, k, P->bricks.z));
}

// leap for a packet, from the cube's exit.
VOLART_INLINE pkf pk_leap(pkf t, pkf t_start, float dt, pkf exit) {
    return fmax(t, t_start + (PK_CEIL((exit - t_start) / dt) - 1.0f) * dt);
}

// The rays of a work-item's packet, clipped to the grid's box as the scalar kernel clips them.
typedef struct {
    pki valid;  // the lane's pixel is in the image
    Pk3 origin, dir, view, o_i, d_i;
    pkf t_near, t_far, t_start;  // the marched box (grown with GROWN_BOX)
    pkf grid_near, grid_far;     // the grid's own box
} PkRays;

// The row of the work-item's tile: the host launches the rows of work-groups as bands (the second
// index) of get_global_size(2) rows each (the third), so that runs of consecutive work-groups
// span the image (host/render/raycast.cpp says why).
VOLART_INLINE int pk_tile_row(void) {
    return ((int)get_group_id(1) * (int)get_global_size(2) + (int)get_global_id(2)) *
               (int)get_local_size(1) +
           (int)get_local_id(1);
}

VOLART_INLINE PkRays pk_rays(const RenderParams* P, __constant const RenderParams* P_constant,
                             __constant const float4* plane) {
    PkRays R;
    const pki px = (int)get_global_id(0) * PK_TILE_X + PK_LANE_INDEX % PK_TILE_X;
    const pki py = pk_tile_row() * PK_TILE_Y + PK_LANE_INDEX / PK_TILE_X;
    // Each lane's ray from the one-ray stages (render/ray.clh): the ray set and the image plane,
    // flat or curved; a lane whose pixel fires no ray is not valid.
    float o[3][LANES], d[3][LANES], oi[3][LANES], di[3][LANES];
    int valid[LANES];
    for (int l = 0; l < LANES; ++l) {
        const int x = (int)get_global_id(0) * PK_TILE_X + l % PK_TILE_X;
        const int y = pk_tile_row() * PK_TILE_Y + l / PK_TILE_X;
        float2 image;
        const uint id = (uint)y * (uint)P->width + (uint)x;
        Ray ray;
        ray.valid = x < P->width && y < P->height && ray_image_point(P_constant, id, &image);
        if (ray.valid) ray = generate_ray(P_constant, plane, image, id);
        valid[l] = ray.valid ? -1 : 0;
        o[0][l] = ray.valid ? ray.origin.x : 0.0f;
        o[1][l] = ray.valid ? ray.origin.y : 0.0f;
        o[2][l] = ray.valid ? ray.origin.z : 0.0f;
        d[0][l] = ray.valid ? ray.dir.x : P->forward.x;
        d[1][l] = ray.valid ? ray.dir.y : P->forward.y;
        d[2][l] = ray.valid ? ray.dir.z : P->forward.z;
        if (!ray.valid) {
            ray.o_i = affine_point(P->w2i[0], P->w2i[1], P->w2i[2], (float3)(0.0f));
            ray.d_i = affine_vector(P->w2i[0], P->w2i[1], P->w2i[2], P->forward.xyz);
        }
        oi[0][l] = ray.o_i.x;
        oi[1][l] = ray.o_i.y;
        oi[2][l] = ray.o_i.z;
        di[0][l] = ray.d_i.x;
        di[1][l] = ray.d_i.y;
        di[2][l] = ray.d_i.z;
    }
    R.valid = PK_VLOAD(0, valid);
    R.origin = pk3(PK_VLOAD(0, o[0]), PK_VLOAD(0, o[1]), PK_VLOAD(0, o[2]));
    R.dir = pk3(PK_VLOAD(0, d[0]), PK_VLOAD(0, d[1]), PK_VLOAD(0, d[2]));
    R.view = pk3(-R.dir.x, -R.dir.y, -R.dir.z);
    // the one-ray kernel's index-space rays, bit for bit
    R.o_i = pk3(PK_VLOAD(0, oi[0]), PK_VLOAD(0, oi[1]), PK_VLOAD(0, oi[2]));
    R.d_i = pk3(PK_VLOAD(0, di[0]), PK_VLOAD(0, di[1]), PK_VLOAD(0, di[2]));
    // intersect_box with the marched box (the grid's, grown by P->grow_lo and grow_hi)
    const Pk3 o_i = R.o_i, d_i = R.d_i;
    const Pk3 safe_d = pk3(select(d_i.x, (pkf)1e-30f, fabs(d_i.x) < 1e-30f),
                           select(d_i.y, (pkf)1e-30f, fabs(d_i.y) < 1e-30f),
                           select(d_i.z, (pkf)1e-30f, fabs(d_i.z) < 1e-30f));
    const Pk3 inv = pk3(1.0f / safe_d.x, 1.0f / safe_d.y, 1.0f / safe_d.z);
    const float4 lo = (float4)(-0.5f) - P->grow_lo, hi = convert_float4(P->size) - 0.5f + P->grow_hi;
    const pkf tax = (lo.x - o_i.x) * inv.x, tbx = (hi.x - o_i.x) * inv.x;
    const pkf tay = (lo.y - o_i.y) * inv.y, tby = (hi.y - o_i.y) * inv.y;
    const pkf taz = (lo.z - o_i.z) * inv.z, tbz = (hi.z - o_i.z) * inv.z;
    R.t_near = fmax(fmax(fmax(fmin(tax, tbx), fmin(tay, tby)), fmin(taz, tbz)), 0.0f);
    R.t_far = fmin(fmin(fmax(tax, tbx), fmax(tay, tby)), fmax(taz, tbz));
#if GROWN_BOX
    const float4 glo = (float4)(-0.5f), ghi = convert_float4(P->size) - 0.5f;
    const pkf gax = (glo.x - o_i.x) * inv.x, gbx = (ghi.x - o_i.x) * inv.x;
    const pkf gay = (glo.y - o_i.y) * inv.y, gby = (ghi.y - o_i.y) * inv.y;
    const pkf gaz = (glo.z - o_i.z) * inv.z, gbz = (ghi.z - o_i.z) * inv.z;
    R.grid_near = fmax(fmax(fmin(gax, gbx), fmin(gay, gby)), fmin(gaz, gbz));
    R.grid_far = fmin(fmin(fmax(gax, gbx), fmax(gay, gby)), fmax(gaz, gbz));
#else
    R.grid_near = R.t_near;
    R.grid_far = R.t_far;
#endif
    R.t_start =
        R.t_near +
        (P->jitter ? random3_pk(PK_AS_UINT(px), PK_AS_UINT(py), P->seed) * P->step : (pkf)0.0f);
    return R;
}

// ray_half_vectors for the packet, and the specular cut of pk_power.
typedef struct {
    Pk3 half_vec[VOLART_MAX_LIGHTS];
    float spec_cut;
} PkLights;

VOLART_INLINE void pk_lights(const RenderParams* P, const PkRays* R, PkLights* L) {
#if SHADING
    L->spec_cut = exp2(-100.0f / P->material.w);
    for (int l = 0; l < P->light_count; ++l) {
        const float4 lv = P->light_vec[l];
        L->half_vec[l] = pk_normalize(pk3(lv.x + R->view.x, lv.y + R->view.y, lv.z + R->view.z));
    }
#endif
}

// The world-space gradient from the gradient volume at the samples `cell`.
VOLART_INLINE Pk3 pk_world_gradient(const RenderParams* P, __global const float4* gradients,
                                    const PkCell* cell) {
    return pk_affine(P->grad_to_world[0], P->grad_to_world[1], P->grad_to_world[2],
                     pk_gradient(gradients, cell), 0.0f);
}

// The unit normal along world-space gradients gw facing the viewer, 0 where flat.
VOLART_INLINE Pk3 pk_facing(Pk3 gw, const PkRays* R) {
    const pkf len = sqrt(pk_dot(gw, gw));
    Pk3 nn = pk_scale(gw, 1.0f / len);
    nn = pk_select(nn, pk3(-nn.x, -nn.y, -nn.z), pk_dot(nn, R->dir) > 0.0f);
    return pk_select(nn, pk3(0.0f, 0.0f, 0.0f), ~(len > 1e-20f));
}

// With SHADING, shade_blinn_phong of the colour r, g, b and its intensity in the lanes `need`
// where the normal n is not zero.
VOLART_INLINE void pk_light(const RenderParams* P, Pk3 n, pki need, const PkRays* R,
                            const PkLights* L, pkf ts, pkf* r, pkf* g, pkf* bl, pkf* intensity) {
    const pki flat = ~need | ~(pk_dot(n, n) > 0.0f);
#if SHADING
    const Pk3 view = R->view;
    const float4 m = P->material;
    const float4 amb = P->ambient;
    pkf dr = amb.x * m.x, dg = amb.y * m.x, db = amb.z * m.x;
    pkf sr = 0.0f, sg = 0.0f, sb = 0.0f;
    pkf lit = m.x * (amb.x + amb.y + amb.z) * (1.0f / 3.0f);
    const Pk3 x = pk_along(R->origin, ts, R->dir);
    for (int l = 0; l < P->light_count; ++l) {
        const float4 lv = P->light_vec[l];
        const float3 c = P->light_color[l].xyz;
        const bool point = lv.w > 0.5f;
        const Pk3 lw = point ? pk_normalize(pk3(lv.x - x.x, lv.y - x.y, lv.z - x.z))
                             : pk3((pkf)lv.x, (pkf)lv.y, (pkf)lv.z);
        const pkf ndotl = fmax(pk_dot(n, lw), 0.0f);
        dr += c.x * (m.y * ndotl);
        dg += c.y * (m.y * ndotl);
        db += c.z * (m.y * ndotl);
        lit += m.y * ndotl * (c.x + c.y + c.z) * (1.0f / 3.0f);
        if (m.z > 0.0f) {
            const Pk3 h = point ? pk_normalize(pk3(lw.x + view.x, lw.y + view.y, lw.z + view.z))
                                : L->half_vec[l];
            const pkf ndoth = pk_dot(n, h);
            const pki on = (ndotl > 0.0f) & (ndoth > 0.0f);
            if (pk_any(on)) {
                const pkf s = select((pkf)0.0f, m.z * pk_power(ndoth, m.w, L->spec_cut), on);
                sr += c.x * s;
                sg += c.y * s;
                sb += c.z * s;
            }
        }
    }
    const pki shaded = ~flat;
    *r = select(*r, *r * dr + sr, shaded);
    *g = select(*g, *g * dg + sg, shaded);
    *bl = select(*bl, *bl * db + sb, shaded);
    *intensity = select(*intensity, lit, shaded);
#endif
}

// The normal from the gradient volume at the samples `cell` in the lanes `need` (0 elsewhere),
// lit by pk_light.
VOLART_INLINE Pk3 pk_shade(const RenderParams* P, __global const float4* gradients,
                           const PkCell* cell, pki need, const PkRays* R, const PkLights* L, pkf ts,
                           pkf* r, pkf* g, pkf* bl, pkf* intensity) {
    const Pk3 n = pk_select(pk_facing(pk_world_gradient(P, gradients, cell), R),
                            pk3(0.0f, 0.0f, 0.0f), ~need);
    pk_light(P, n, need, R, L, ts, r, g, bl, intensity);
    return n;
}

// The lanes' results into the image buffers through the write stage, lane by lane.
VOLART_INLINE void pk_store(__constant const RenderParams* P, pkf acc_r, pkf acc_g, pkf acc_b,
                            pkf acc_a, pkf depth, Pk3 normal, pkf shade, pki samples, pkf hit_id,
                            OUTPUT_PARAMS) {
    float out[11][LANES];
    PK_VSTORE(acc_r, 0, out[0]);
    PK_VSTORE(acc_g, 0, out[1]);
    PK_VSTORE(acc_b, 0, out[2]);
    PK_VSTORE(acc_a, 0, out[3]);
    PK_VSTORE(depth, 0, out[4]);
    PK_VSTORE(normal.x, 0, out[5]);
    PK_VSTORE(normal.y, 0, out[6]);
    PK_VSTORE(normal.z, 0, out[7]);
    PK_VSTORE(shade, 0, out[8]);
    PK_VSTORE(PK_TO_FLOAT(samples), 0, out[9]);
    PK_VSTORE(hit_id, 0, out[10]);
    const int x0 = (int)get_global_id(0) * PK_TILE_X, y0 = pk_tile_row() * PK_TILE_Y;
    for (int l = 0; l < LANES; ++l) {
        const int x = x0 + l % PK_TILE_X, y = y0 + l / PK_TILE_X;
        if (x >= P->width || y >= P->height) continue;
        RayResult r = empty_result();
        r.color = (float4)(out[0][l], out[1][l], out[2][l], out[3][l]);
        r.depth = out[4][l];
        r.normal = (float3)(out[5][l], out[6][l], out[7][l]);
        r.shade = out[8][l];
        r.samples = out[9][l];
        r.id = out[10][l];
        write_result(P, &r, (size_t)y * (size_t)P->width + (size_t)x, OUTPUT_PASS);
    }
}

__kernel void raycast_packets(MARCH_PARAMS, OUTPUT_PARAMS, __global float* records) {
    // A private copy of the parameters: read through the __constant pointer, their loads stayed in
    // the march's loops (the compiler cannot tell that the gathers do not change them), which made
    // the packets 2.5 times slower.
    const RenderParams params = *P;
    __constant const RenderParams* const params_out = P;
    {
    const RenderParams* P = &params;
    // Lanes without a ray (outside the image, or not fired) are written empty like the others.
    const PkRays R = pk_rays(P, params_out, plane);
    const Pk3 o_i = R.o_i, d_i = R.d_i;
    const pkf t_near = R.t_near, t_far = R.t_far, t_start = R.t_start;
    const float dt = P->step;
    PkLights L;
    pk_lights(P, &R, &L);

    pkf acc_r = 0.0f, acc_g = 0.0f, acc_b = 0.0f, acc_a = 0.0f;
    pkf depth = INFINITY, shade = 0.0f;
    Pk3 normal = pk3(0.0f, 0.0f, 0.0f);
    pki samples = 0;

    pki live = R.valid & (t_near < t_far);
#if MARCH_DVR
    pkf t = select((pkf)0.0f, t_start, live);  // finite in every lane
    pkf t_end = 0.0f;
    pki in_brick = 0;  // the lane's next sample lies in its occupied brick (t <= t_end)
#if GROWN_BOX && !NO_SKIP
    pkf filters_only = -INFINITY;  // up to where only the filters contribute (march_dvr.clh)
#endif
    while (pk_any(live)) {
        // Lanes at a brick boundary: leave the box, leap over an empty cube, or enter a brick
        // (whose first sample is taken, like the scalar march's do-while).
        pki look = live & ~in_brick;
        pki enter = 0;
        if (pk_any(look)) {
            const pki past = look & ~(t <= t_far);
            live &= ~past;
            look &= ~past;
            const pkf tl = select((pkf)0.0f, t, look);
            pki bx, by, bz;
            const pki b = pk_brick(P, pk_along(o_i, tl, d_i), &bx, &by, &bz);
            pki k = select((pki)0, PK_GATHER_BYTE(skip, select((pki)0, b, look)), look);
#if GROWN_BOX
            // The skip maps cover the grid only: beyond it the filters decide (below).
            const pki beyond = ~((tl >= R.grid_near) & (tl <= R.grid_far));
            k = select(k, (pki)0, beyond);
#endif
            const pki kk = max(k, 1);
            const pkf exit = pk_cube_exit(P, o_i, d_i, bx, by, bz, kk);
            const pki leaping = look & (k != 0);
            t = select(t, pk_leap(t, t_start, dt, exit) + dt, leaping);
            enter = look & (k == 0);
            t_end = select(t_end, fmin(exit, t_far), enter);
#if GROWN_BOX && !NO_SKIP
            // march_dvr.clh's filters_only: beyond the grid, or in a cube the volume's own skip
            // map marks empty, only the filters contribute.
            const pki kv = select((pki)0, PK_GATHER_BYTE(volume_skip, select((pki)0, b, look)),
                                  enter & ~beyond);
            const pkf volume_exit = pk_cube_exit(P, o_i, d_i, bx, by, bz, max(kv, 1));
            const pkf to_grid =
                select((pkf)INFINITY, R.grid_near, (R.grid_near < R.grid_far) & (t < R.grid_near));
            filters_only = select(
                filters_only, select(select((pkf)-INFINITY, volume_exit, kv != 0), to_grid, beyond),
                enter);
#endif
        }
        const pki sample = live & (in_brick | enter);
        if (!pk_any(sample)) continue;
        samples -= sample;
        const pkf ts = select((pkf)0.0f, t, sample);
        const Pk3 p = pk_along(o_i, ts, d_i);
        const PkCell cell = pk_cell(P->size, p);
#if defined(__clang__) && (SHADING || WRITES_NORMAL)
        // Prefetch the gradient volume's rows for 4 samples ahead in the packet's diagonal lanes:
        // its first gathers wait on cache misses otherwise (a quarter of the time); 3-4 % less.
        {
            const PkCell ahead = pk_cell(P->size, pk_along(o_i, ts + 4.0f * dt, d_i));
            int rows[4][LANES];
            for (int k = 0; k < 4; ++k) PK_VSTORE(ahead.corner[2 * k], 0, rows[k]);
            for (int k = 0; k < 4; ++k) {
                for (int l = 0; l < LANES; l += PK_TILE_X + 1)
                    __builtin_prefetch(gradients + rows[k][l]);
            }
        }
#endif
        pki transparent;
#if PRE_CLASSIFIED
        // classify_sample's classified channels: the opacity, then the colour where a lane may
        // contribute (NaN opacity counts, as step_opacity makes it 1); geo's value for the
        // filters alone, as take_sample reads it.
        const pkf value = PACKET_FILTERS ? pk_value(geo, &cell) : (pkf)0.0f;
        transparent = 0;
        pkf r = 0.0f, g = 0.0f, bl = 0.0f, cw = pk_value(opacity, &cell);
        if (pk_any(MAKES_OPACITY ? sample : sample & ~(cw <= 0.0f))) {
            r = pk_value(red, &cell);
            g = pk_value(green, &cell);
            bl = pk_value(blue, &cell);
        }
#else
        pkf f;
        const pkf value = pk_value(geo, &cell);
        const pki e = pk_entry(P, value, &f, &transparent);
        pkf r, g, bl, cw;
        pk_table4(lut, e, f, &r, &g, &bl, &cw);
#endif
#if GROWN_BOX
        transparent |= pk_beyond(P, p);  // no data beyond the grid: NaN reads as nothing
#endif
        cw = select(cw, (pkf)0.0f, transparent);
#if PACKET_FILTERS
        // The samples through the cutaways and sample filters (render/sample.clh), as take_sample
        // passes one, then corrected for the step. The filters scale or remove opacity only (those
        // that make it where the table has none have no lane form), so packets whose samples
        // are all transparent skip them, and their gradients.
        Sample S;
        if (pk_any(MAKES_OPACITY ? sample : sample & ~(cw <= 0.0f))) {
            S.t = ts;
            S.x = pk_along(R.origin, ts, R.dir);
            S.p = p;
            S.uvw = pk3((p.x + 0.5f) / (float)P->size.x, (p.y + 0.5f) / (float)P->size.y,
                        (p.z + 0.5f) / (float)P->size.z);
            S.value = select(value, (pkf)NAN, transparent);
            S.gradient = SAMPLE_GRADIENT && pk_any(sample & (cw > 0.0f))
                             ? pk_world_gradient(P, gradients, &cell)
                             : pk3(0.0f, 0.0f, 0.0f);
            S.r = select(r, (pkf)0.0f, transparent);
            S.g = select(g, (pkf)0.0f, transparent);
            S.b = select(bl, (pkf)0.0f, transparent);
            S.a = cw;
            S.normal_override = pk3(0.0f, 0.0f, 0.0f);
            S.cut = 0;
            S.id = 1.0f;
            S.clear = INFINITY;
            clear_attributes(&S);
#if CUTAWAY_FILTERS
            cutaway_filters(&S, R.dir, HOOK_PASS);
#endif
#if SAMPLE_FILTERS
            sample_filters(&S, R.dir, HOOK_PASS);
#endif
#if TABLE_CORRECTED
            cw = S.a;
#else
            cw = pk_step_opacity(P, S.a);
#endif
        }
#elif !TABLE_CORRECTED
        cw = pk_step_opacity(P, cw);  // the classified opacity, per voxel
#endif
        const pki contributes = sample & (cw > 0.0f);
        pki opaque = 0;
        if (pk_any(contributes)) {
            const pkf a = select((pkf)0.0f, 1.0f - (1.0f - cw), contributes);
            const pki crossing =
                contributes & isinf(depth) & (acc_a + (1.0f - acc_a) * a >= P->depth_threshold);
#if PACKET_FILTERS
            r = S.r;
            g = S.g;
            bl = S.b;
#else
            r = select(r, (pkf)0.0f, transparent);
            g = select(g, (pkf)0.0f, transparent);
            bl = select(bl, (pkf)0.0f, transparent);
#endif
            Pk3 n = pk3(0.0f, 0.0f, 0.0f);
            pkf intensity = 1.0f;
#if SHADING
            const pki need_normal = contributes;
#elif WRITES_NORMAL
            const pki need_normal = crossing;
#else
            const pki need_normal = 0;
#endif
#if SHADING || WRITES_NORMAL
            if (pk_any(need_normal)) {
#if PACKET_FILTERS
                // sample_normal's order: the filters' normal (a cut face's, a hypertexture's), else
                // the gradient's; then the normal filters.
#if SAMPLE_GRADIENT
                n = pk_facing(S.gradient, &R);  // the filters' gradient, read once
#else
                n = pk_facing(pk_world_gradient(P, gradients, &cell), &R);
#endif
#if CUTAWAY_FILTERS || SAMPLE_FILTERS
                n = pk_select(n, pk_facing(S.normal_override, &R),
                              pk_dot(S.normal_override, S.normal_override) > 0.0f);
#endif
#if NORMAL_FILTERS
                n = pk_select(n, pk_facing(normal_filters(&S, R.dir, n, HOOK_PASS), &R),
                              pk_dot(n, n) > 0.0f);
#endif
                n = pk_select(n, pk3(0.0f, 0.0f, 0.0f), ~need_normal);
                pk_light(P, n, need_normal, &R, &L, ts, &r, &g, &bl, &intensity);
#else
                n = pk_shade(P, gradients, &cell, need_normal, &R, &L, ts, &r, &g, &bl, &intensity);
#endif
            }
#endif
            depth = select(depth, t, crossing);
            normal = pk_select(normal, n, crossing);
            shade = select(shade, intensity, crossing);
            const pkf w = (1.0f - acc_a) * a;
            acc_r += w * r;
            acc_g += w * g;
            acc_b += w * bl;
            acc_a += w;
            opaque = contributes & (acc_a >= P->early_termination);
            live &= ~opaque;
        }
#if GROWN_BOX && !NO_SKIP
        // Lanes whose sample made nothing where only the filters contribute leap past what they
        // say is clear, but not beyond that stretch (march_dvr.clh).
        const pki idle = sample & ~contributes & (t < filters_only);
        if (pk_any(idle)) {
            const pkf target = fmin(t + S.clear, filters_only);
            t = select(t, fmax(t, t_start + (PK_CEIL((target - t_start) / dt) - 1.0f) * dt), idle);
        }
#endif
        t = select(t, t + dt, sample);
        in_brick = sample & ~opaque & (t <= t_end);
    }
#elif MARCH_ISO
    // The scalar iso march per lane: the side of the iso-value at each lattice point (from
    // the brick's minimum where the skip map says the brick misses it), leaping over empty cubes,
    // until the side changes; then all lanes that crossed bisect together.
    __global const float* minmax = (__global const float*)brick_minmax;
    const float iso = P->iso;
    pkf t_prev = t_near;
    const PkCell first = pk_cell(P->size, pk_along(o_i, select((pkf)0.0f, t_near, live), d_i));
    pkf f_prev = pk_value(geo, &first) - iso;
    // a grid that starts inside: capped
    pkf t_hit = select((pkf)INFINITY, t_near, live & (f_prev >= 0.0f));
    live &= ~(f_prev >= 0.0f);
    pkf t = select((pkf)0.0f, t_start, live);  // finite in every lane
    pkf lo = 0.0f, hi = 0.0f, f_lo = 0.0f;     // the crossing's step, for bisection
    pki crossed = 0;
    while (pk_any(live)) {
        const pkf tc = select((pkf)0.0f, fmin(t, t_far), live);
        const Pk3 p = pk_along(o_i, tc, d_i);
        pki bx, by, bz;
        const pki b = select((pki)0, pk_brick(P, p, &bx, &by, &bz), live);
        const pki k = select((pki)0, PK_GATHER_BYTE(skip, b), live);
        // In a brick whose range misses the iso-value only the side matters, and all bricks of
        // an empty cube share it (neighbours share a voxel layer).
        pkf f = select((pkf)-1.0f, (pkf)1.0f, PK_GATHER(minmax, 2 * b) > iso);
        const pki sample = live & (k == 0);
        if (pk_any(sample)) {
            const PkCell cell = pk_cell(P->size, p);
            f = select(f, pk_value(geo, &cell) - iso, sample);
            samples -= sample;
        }
        // After a leap the skipped part shares f_prev's side: the crossing lies within the last
        // step. Bisection needs only the sides of its ends.
        const pki cross = live & ((f >= 0.0f) ^ (f_prev >= 0.0f));
        lo = select(lo, fmax(t_prev, tc - dt), cross);
        hi = select(hi, tc, cross);
        f_lo = select(f_lo, f_prev, cross);
        crossed |= cross;
        live &= ~cross;
        t_prev = select(t_prev, tc, live);
        f_prev = select(f_prev, f, live);
        live &= ~(tc >= t_far);
        const pkf exit = pk_cube_exit(P, o_i, d_i, bx, by, bz, max(k, 1));
        t = select(t, select(t, pk_leap(t, t_start, dt, exit), k != 0) + dt, live);
    }
    if (pk_any(crossed)) {
        // The scalar kernel's 8 halvings to 1/256 of a step.
        for (int i = 0; i < 8; ++i) {
            const pkf m = 0.5f * (lo + hi);
            const PkCell cell = pk_cell(P->size, pk_along(o_i, m, d_i));
            const pkf fm = pk_value(geo, &cell) - iso;
            const pki same = (fm >= 0.0f) == (f_lo >= 0.0f);
            lo = select(lo, m, same);
            f_lo = select(f_lo, fm, same);
            hi = select(m, hi, same);
        }
        t_hit = select(t_hit, 0.5f * (lo + hi), crossed);
    }
    const pki hit = isfinite(t_hit);
    if (pk_any(hit)) {
        const pkf th = select((pkf)0.0f, t_hit, hit);
        const PkCell cell = pk_cell(P->size, pk_along(o_i, th, d_i));
#if HAS_LUT
        pkf f;
        pki transparent;
        const pki e = pk_entry(P, pk_value(geo, &cell), &f, &transparent);
        pkf r, g, bl, unused;
        pk_table4(lut, e, f, &r, &g, &bl, &unused);
        r = select(r, (pkf)0.0f, transparent);
        g = select(g, (pkf)0.0f, transparent);
        bl = select(bl, (pkf)0.0f, transparent);
#else
        pkf r = P->surface_color.x, g = P->surface_color.y, bl = P->surface_color.z;
#endif
        pkf intensity = 1.0f;
#if SHADING || WRITES_NORMAL
        normal = pk_shade(P, gradients, &cell, hit, &R, &L, th, &r, &g, &bl, &intensity);
#endif
        acc_r = select(acc_r, r, hit);
        acc_g = select(acc_g, g, hit);
        acc_b = select(acc_b, bl, hit);
        acc_a = select(acc_a, (pkf)1.0f, hit);
        depth = t_hit;
        shade = select(shade, intensity, hit);
    }
#else
#error "ray packets march DVR and iso-surfaces only"
#endif
    pk_store(params_out, acc_r, acc_g, acc_b, acc_a, depth, normal, shade, samples,
             select((pkf)0.0f, (pkf)1.0f, isfinite(depth)), OUTPUT_PASS);
}
}
