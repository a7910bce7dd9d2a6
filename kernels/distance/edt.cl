// Exact Euclidean distance transforms (f_distvol, include/volart/distance.hpp), separable along
// y, then x, then z, with the lower envelope of parabolas of Felzenszwalb and Huttenlocher 2012,
// "Distance Transforms of Sampled Functions". Squared distances are in world units; positions
// along a line are voxel indices, so each pass needs only the spacing of its own axis.
//
// Voxel mode: edt_scan (binary 1-D transform along y) and edt_envelope (along x, then z).
// Surface mode: edt_seed_surface marks the voxels next to a crossing of the iso-value (seeds) with
// their local iso-surface plane; edt_feature_envelope then finds, one axis after the other, the
// seed whose foot point (the foot of its plane) is nearest; edt_surface_finish measures the
// distance to the surfaces of the seeds found around each voxel.
//
// Lines: work-item (gx, gy) owns TILE lines side by side; element i of line t is at
// base + i * line_stride + t * tile_stride, base = gx * TILE * tile_stride + gy * other_stride.
// On CPUs TILE = 16: along y and z the lines are adjacent x columns (tile_stride 1), so every
// strided read fills one whole cache line and the scan vectorises; along x they are 16 rows. On
// GPUs TILE = 1 and neighbouring work-items take neighbouring lines, which coalesces along y and z.
// Build options: TILE, LINE_CAP >= the line length (private scratch), FINAL for the last
// voxel-mode pass: 0 (squared distance), 1 (distance) or 2 (sqrt(other) - distance: the signed
// voxel mode).
#include "common/lanes.clh"  // the seeding's lanes (LANES 1 unless the host sets it)

// Surface-mode features (the nearest seed of a voxel) are packed voxel coordinates, x in the low
// bits.x bits, then y in bits.y bits, then z: decoding needs no division. EDT_NONE is no seed.
#define EDT_NONE 0xffffffffu

inline uint edt_pack(int x, int y, int z, int2 bits) {
    return (uint)x | ((uint)y << bits.x) | ((uint)z << (bits.x + bits.y));
}

inline int3 edt_unpack(uint s, int2 bits) {
    return (int3)((int)(s & ((1u << bits.x) - 1u)), (int)((s >> bits.x) & ((1u << bits.y) - 1u)),
                  (int)(s >> (bits.x + bits.y)));
}

// "Inside" is X >= iso; NaN compares false, so NaN voxels are outside.
inline bool edt_inside(float x, float iso) { return x >= iso; }

// dX/dx along one axis (world units) by central, else one-sided, differences of finite values;
// 0 when there are none.
VOLART_INLINE float edt_slope(float xp, float xm, float xn, bool has_m, bool has_n, float h) {
    const bool ok_m = has_m && isfinite(xm), ok_n = has_n && isfinite(xn);
    if (ok_m && ok_n) return (xn - xm) / (2.0f * h);
    if (ok_n && isfinite(xp)) return (xn - xp) / h;
    if (ok_m && isfinite(xp)) return (xp - xm) / h;
    return 0.0f;
}

// The signed intercept along one axis with the iso-surface, as its reciprocal (0: none that
// way): the nearer linear crossing on the two edges of this axis if there is one; else the
// extrapolated slope, limited to intercepts of at least one voxel towards a neighbour (no edge
// crossed there). `crossed` is set when an edge of this axis crosses; `on_surface` when a
// crossing sits at the voxel itself.
VOLART_INLINE float edt_axis_reciprocal(float xp, float xm, float xn, bool has_m, bool has_n,
                                        float iso, float h, bool* crossed, bool* on_surface) {
    // Without branches, so that PoCL vectorises the seeding across work-items. The edge towards
    // m wins a tie. A linear crossing along an edge; one with a NaN or infinite end crosses
    // halfway.
    const bool in_p = edt_inside(xp, iso);
    const bool cross_m = has_m && edt_inside(xm, iso) != in_p;
    const bool cross_n = has_n && edt_inside(xn, iso) != in_p;
    const float tm =
        cross_m ? clamp(isfinite(xp) && isfinite(xm) ? (iso - xp) / (xm - xp) : 0.5f, 0.0f, 1.0f)
                : 2.0f;
    const float tn =
        cross_n ? clamp(isfinite(xp) && isfinite(xn) ? (iso - xp) / (xn - xp) : 0.5f, 0.0f, 1.0f)
                : 2.0f;
    const bool n_wins = tn < tm;
    const float best_t = n_wins ? tn : tm;
    const float best_dir = cross_m || cross_n ? (n_wins ? 1.0f : -1.0f) : 0.0f;
    if (best_dir != 0.0f) {
        *crossed = true;
        *on_surface |= best_t == 0.0f;
        return best_t == 0.0f ? 0.0f : best_dir / (best_t * h);
    }
    const float r = isfinite(xp) ? edt_slope(xp, xm, xn, has_m, has_n, h) / (iso - xp) : 0.0f;
    if (!isfinite(r)) return 0.0f;
    return ((r > 0.0f && has_n) || (r < 0.0f && has_m)) ? clamp(r, -1.0f / h, 1.0f / h) : r;
}

// Surface mode, seeding of voxel (x, y, z): a voxel with a 6-neighbour on the other side of the
// iso-value is a seed (feature = its own coordinates) and gets its local iso-surface: the plane
// through its axis intercepts, stored as the unit normal n towards the plane and the distance d0
// to it (r_a = 1 / intercept_a: n = r / |r|, d0 = 1 / |r|). A seed on the surface itself (X = iso)
// takes the gradient's direction. Other voxels get EDT_NONE.
VOLART_INLINE void edt_seed_voxel(__global const float* geo, __global uint* feature,
                                  __global half* plane, int4 size, int2 bits, float iso,
                                  float4 spacing, int x, int y, int z) {
    const size_t i = voxel_index(size, x, y, z);
    const size_t sy = (size_t)size.x, sz = (size_t)size.x * (size_t)size.y;
    const float xp = geo[i];
    const bool hxm = x > 0, hxn = x + 1 < size.x;
    const bool hym = y > 0, hyn = y + 1 < size.y;
    const bool hzm = z > 0, hzn = z + 1 < size.z;
    const float xxm = hxm ? geo[i - 1] : 0.0f, xxn = hxn ? geo[i + 1] : 0.0f;
    const float xym = hym ? geo[i - sy] : 0.0f, xyn = hyn ? geo[i + sy] : 0.0f;
    const float xzm = hzm ? geo[i - sz] : 0.0f, xzn = hzn ? geo[i + sz] : 0.0f;
    bool crossed = false, on_surface = false;
    float3 r;
    r.x = edt_axis_reciprocal(xp, xxm, xxn, hxm, hxn, iso, spacing.x, &crossed, &on_surface);
    r.y = edt_axis_reciprocal(xp, xym, xyn, hym, hyn, iso, spacing.y, &crossed, &on_surface);
    r.z = edt_axis_reciprocal(xp, xzm, xzn, hzm, hzn, iso, spacing.z, &crossed, &on_surface);
    if (!crossed) {
        feature[i] = EDT_NONE;
        return;
    }
    feature[i] = edt_pack(x, y, z, bits);
    float4 n_d0;
    if (on_surface) {
        const float3 g = (float3)(edt_slope(xp, xxm, xxn, hxm, hxn, spacing.x),
                                  edt_slope(xp, xym, xyn, hym, hyn, spacing.y),
                                  edt_slope(xp, xzm, xzn, hzm, hzn, spacing.z));
        const float len = length(g);
        n_d0 = (float4)(len > 0.0f ? g / len : (float3)(0.0f), 0.0f);
    } else {
        const float len = length(r);
        n_d0 = (float4)(r / len, 1.0f / len);
    }
    vstore_half4(n_d0, i, plane);
}

// Surface mode, seeding: LANES voxels of a row a work-item (common/lanes.clh, launched by
// Kernel::LaunchRows). In lanes, a packet first tests in vectors whether any of its voxels has
// a 6-neighbour across the iso-value; most packets have none (a seed lies next to the surface)
// and only store EDT_NONE, so the intercepts' divisions are paid near the surface alone (one
// voxel a work-item, PoCL's vectoriser computed them for every voxel: 150 of 1060 ms at 256^3).
__kernel void edt_seed_surface(__global const float* geo, __global uint* feature,
                               __global half* plane, int4 size, int2 bits, float iso,
                               float4 spacing) {
    const int x0 = (int)get_global_id(0) * LANES, y = get_global_id(1), z = get_global_id(2);
    if (x0 >= size.x || y >= size.y || z >= size.z) return;
#if LANES > 1
    const int count = min(LANES, size.x - x0);
    const size_t at = voxel_index(size, x0, y, z);
    const size_t sy = (size_t)size.x, sz = (size_t)size.x * (size_t)size.y;
    // Lanes beyond the row's end repeat its last voxel (row_load), so they cross nothing.
    const vint in = row_load(geo, at, count) >= iso;
    vint across = in != (vint)in[0];  // a crossing between two voxels of the packet
    if (y > 0) across |= (row_load(geo, at - sy, count) >= iso) != in;
    if (y + 1 < size.y) across |= (row_load(geo, at + sy, count) >= iso) != in;
    if (z > 0) across |= (row_load(geo, at - sz, count) >= iso) != in;
    if (z + 1 < size.z) across |= (row_load(geo, at + sz, count) >= iso) != in;
    const bool before = x0 > 0 && edt_inside(geo[at - 1], iso) != (in[0] != 0);
    const bool after =
        x0 + count < size.x && edt_inside(geo[at + (size_t)count], iso) != (in[count - 1] != 0);
    if (!VANY(across) && !before && !after) {
        for (int k = 0; k < count; ++k) feature[at + (size_t)k] = EDT_NONE;
        return;
    }
    for (int k = 0; k < count; ++k)
        edt_seed_voxel(geo, feature, plane, size, bits, iso, spacing, x0 + k, y, z);
#else
    edt_seed_voxel(geo, feature, plane, size, bits, iso, spacing, x0, y, z);
#endif
}

#ifdef TILE

// The lines of work-item (gx, gy): false when it has none. `width` of its TILE lines exist.
inline bool edt_lines(int tile_extent, int n_other, ulong tile_stride, ulong other_stride,
                      size_t* base, int* width) {
    const int gx = get_global_id(0), gy = get_global_id(1);
    const int first = gx * TILE;
    if (first >= tile_extent || gy >= n_other) return false;
    *width = min(TILE, tile_extent - first);
    *base = (size_t)first * tile_stride + (size_t)gy * other_stride;
    return true;
}

// One past the last voxel (index units, of a line of n) of parabola j of an envelope whose
// parabolas' left boundaries are zb.
inline int edt_range_end(const float* zb, int j, int n) {
    return zb[j + 1] < (float)n ? (int)ceil(zb[j + 1]) : n;
}

// Gathers the work-item's `width` lines of `src` into the private `tile` (element i of line t
// at [i * TILE + t]): one cache line per element across the tile when the lines sit side by
// side (tile_stride 1), else line by line (contiguous lines along x). Sets `any` when PRESENT
// (an expression of `value`, of `type`) holds for one element. A macro, as the voxel passes
// gather floats and the surface passes seeds; it reads the kernel's n, base, width,
// line_stride and tile_stride.
#define EDT_GATHER(type, src, tile, any, PRESENT)                            \
    do {                                                                     \
        if (tile_stride == 1) {                                              \
            for (int i = 0; i < n; ++i) {                                    \
                const size_t row = base + (size_t)i * line_stride;           \
                for (int t = 0; t < width; ++t) {                            \
                    const type value = src[row + t];                         \
                    tile[i * TILE + t] = value;                              \
                    any |= PRESENT;                                          \
                }                                                            \
            }                                                                \
        } else {                                                             \
            for (int t = 0; t < width; ++t) {                                \
                const size_t start = base + (size_t)t * tile_stride;         \
                for (int i = 0; i < n; ++i) {                                \
                    const type value = src[start + (size_t)i * line_stride]; \
                    tile[i * TILE + t] = value;                              \
                    any |= PRESENT;                                          \
                }                                                            \
            }                                                                \
        }                                                                    \
    } while (0)

// Voxel mode, first pass (lines side by side: tile_stride 1): along each line, the squared
// distance (h * index distance)^2 to the nearest voxel of the mask X >= iso (of its complement
// when `invert`, the second half of the signed mode), INFINITY when the line has none. The
// forward sweep stores the index distance to the last mask voxel, so the backward sweep knows
// the mask voxels by their 0 and reads the input once.
__kernel void edt_scan(__global const float* geo, __global float* f, float iso, int invert, int n,
                       int tile_extent, int n_other, ulong line_stride, ulong tile_stride,
                       ulong other_stride, float h) {
    size_t base;
    int width;
    if (!edt_lines(tile_extent, n_other, tile_stride, other_stride, &base, &width)) return;
    const bool want = invert == 0;
    if (width == TILE) {
        int last[TILE];
        for (int t = 0; t < TILE; ++t) last[t] = -1;
        for (int i = 0; i < n; ++i) {
            const size_t row = base + (size_t)i * line_stride;
            for (int t = 0; t < TILE; ++t) {
                last[t] = edt_inside(geo[row + t], iso) == want ? i : last[t];
                f[row + t] = last[t] < 0 ? INFINITY : (float)(i - last[t]);
            }
        }
        int next[TILE];
        for (int t = 0; t < TILE; ++t) next[t] = -1;
        for (int i = n - 1; i >= 0; --i) {
            const size_t row = base + (size_t)i * line_stride;
            for (int t = 0; t < TILE; ++t) {
                const float d = f[row + t];
                next[t] = d == 0.0f ? i : next[t];
                const float e = fmin(d, next[t] < 0 ? INFINITY : (float)(next[t] - i)) * h;
                f[row + t] = e * e;
            }
        }
        return;
    }
    // A partial tile at the end of the axis: the same, one line at a time.
    for (int t = 0; t < width; ++t) {
        int last = -1;
        for (int i = 0; i < n; ++i) {
            const size_t e = base + (size_t)i * line_stride + t;
            if (edt_inside(geo[e], iso) == want) last = i;
            f[e] = last < 0 ? INFINITY : (float)(i - last);
        }
        int next = -1;
        for (int i = n - 1; i >= 0; --i) {
            const size_t e = base + (size_t)i * line_stride + t;
            const float d = f[e];
            if (d == 0.0f) next = i;
            const float g = fmin(d, next < 0 ? INFINITY : (float)(next - i)) * h;
            f[e] = g * g;
        }
    }
}

// Voxel mode, one lower-envelope pass, in place: f(p) <- min_q (h (p - q))^2 + f(q) along each
// line. Sites with f = INFINITY hold no parabola; a line without any stays INFINITY.
__kernel void edt_envelope(__global float* f,
#if FINAL == 2
                           __global const float* other,
#endif
                           int n, int tile_extent, int n_other, ulong line_stride,
                           ulong tile_stride, ulong other_stride, float h) {
    size_t base;
    int width;
    if (!edt_lines(tile_extent, n_other, tile_stride, other_stride, &base, &width)) return;

    float tile[LINE_CAP * TILE];  // element i of line t at [i * TILE + t]
    int v[LINE_CAP];              // sites of the envelope's parabolas
    float fv[LINE_CAP];           // f at those sites
    float zb[LINE_CAP + 1];       // left boundary of each parabola (index units)
    float inverse[LINE_CAP];      // 1 / d, so that the inner loop does not divide

    bool any = false;
    for (int t = width; t < TILE; ++t) {
        for (int i = 0; i < n; ++i) tile[i * TILE + t] = INFINITY;
    }
    EDT_GATHER(float, f, tile, any, value < INFINITY);
#if FINAL != 2
    // Nothing to propagate: INFINITY stays INFINITY (and sqrt(INFINITY) = INFINITY).
    if (!any) return;
#endif
    for (int d = 1; d < n; ++d) inverse[d] = 1.0f / (float)d;

    const float inv_h2 = 1.0f / (h * h);
    for (int t = 0; t < width; ++t) {
        // Lower envelope of the parabolas (h (p - q))^2 + f(q), left to right, as a stack whose
        // top (site vt, value ft, left boundary zt) stays in registers. The bottom's boundary is
        // -INFINITY, so the stack never empties once it has a parabola.
        int k = -1, vt = 0;
        float ft = 0.0f, zt = -INFINITY;
        for (int q = 0; q < n; ++q) {
            const float fq = tile[q * TILE + t];
            if (!(fq < INFINITY)) continue;
            float s = -INFINITY;
            while (k >= 0) {
                // Where parabola q overtakes the top one, in index units. Written with the
                // difference of f and q + v, not q^2 - v^2, to keep float precision far out.
                s = 0.5f * ((fq - ft) * inv_h2 * inverse[q - vt] + (float)(q + vt));
                if (s > zt) break;
                if (--k >= 0) {
                    vt = v[k];
                    ft = fv[k];
                    zt = zb[k];
                }
            }
            if (k >= 0) {
                v[k] = vt;
                fv[k] = ft;
                zb[k] = zt;
            }
            ++k;
            vt = q;
            ft = fq;
            zt = s;
        }
        if (k < 0) continue;
        v[k] = vt;
        fv[k] = ft;
        zb[k] = zt;
        // Sample the envelope, one parabola's range of voxels after the other.
        zb[k + 1] = INFINITY;
        int p = 0;
        for (int j = 0; j <= k && p < n; ++j) {
            const int end = edt_range_end(zb, j, n);
            const int vj = v[j];
            const float fj = fv[j];
            for (; p < end; ++p) {
                const float d = (float)(p - vj) * h;
                tile[p * TILE + t] = d * d + fj;
            }
        }
    }

    for (int i = 0; i < n; ++i) {
        for (int t = 0; t < width; ++t) {
            const size_t e = base + (size_t)i * line_stride + (size_t)t * tile_stride;
            const float d2 = tile[i * TILE + t];
#if FINAL == 0
            f[e] = d2;
#elif FINAL == 1
            f[e] = sqrt(d2);
#else
            f[e] = sqrt(other[e]) - sqrt(d2);
#endif
        }
    }
}

// The foot point (world units) of seed s: its centre moved by d0 along its plane's normal.
inline float3 edt_foot(uint s, int4 size, int2 bits, float4 spacing,
                       __global const half* plane) {
    const int3 q = edt_unpack(s, bits);
    const float4 n_d0 = vload_half4(voxel_index(size, q.x, q.y, q.z), plane);
    return convert_float3(q) * spacing.xyz + n_d0.w * n_d0.xyz;
}

// Surface mode, one pass along `axis`, in place on `feature`: each voxel gets, among the seeds
// that the voxels of its line hold, the one whose foot point is nearest. A seed with foot c
// seen from the line is the parabola (p h - c_axis)^2 + |c - line|^2_across, with its apex at
// c_axis, not at a voxel: feet lie within about a voxel of their seed, so the apexes come nearly
// sorted, and an insertion sort puts them in the order the lower envelope needs. The first pass
// (features = the seeds themselves) is exact along its lines; the later passes carry the winners
// of the earlier ones, which are right to well under a voxel (see docs/distance.md).
__kernel void edt_feature_envelope(__global uint* feature, __global const half* plane, int4 size,
                                   int2 bits, float4 spacing, int axis, int n, int tile_extent,
                                   int n_other, ulong line_stride, ulong tile_stride,
                                   ulong other_stride) {
    size_t base;
    int width;
    if (!edt_lines(tile_extent, n_other, tile_stride, other_stride, &base, &width)) return;

    uint tile[LINE_CAP * TILE];
    float apex[LINE_CAP];  // sites: apex along the line (index units), offset, seed
    float offset[LINE_CAP];
    uint seed[LINE_CAP];
    float zb[LINE_CAP + 1];  // left boundary of each parabola of the envelope (index units)

    bool any = false;
    EDT_GATHER(uint, feature, tile, any, value != EDT_NONE);
    if (!any) return;

    const float h = axis == 0 ? spacing.x : axis == 1 ? spacing.y : spacing.z;
    const float inv_h = 1.0f / h, inv_h2 = inv_h * inv_h;
    const uint sxy = (uint)size.x * (uint)size.y;
    for (int t = 0; t < width; ++t) {
        // The line's position across `axis` (world), from its first voxel.
        const uint first = (uint)(base + (size_t)t * tile_stride);
        const float3 line = (float3)((float)(first % (uint)size.x),
                                     (float)((first % sxy) / (uint)size.x), (float)(first / sxy)) *
                            spacing.xyz;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const uint s = tile[i * TILE + t];
            if (s == EDT_NONE || (m > 0 && seed[m - 1] == s)) continue;
            const float3 c = edt_foot(s, size, bits, spacing, plane);
            float3 across = c - line;
            const float a = (axis == 0 ? c.x : axis == 1 ? c.y : c.z) * inv_h;
            if (axis == 0) across.x = 0.0f;
            if (axis == 1) across.y = 0.0f;
            if (axis == 2) across.z = 0.0f;
            const float g = dot(across, across);
            // Insertion by apex.
            int j = m;
            while (j > 0 && apex[j - 1] > a) {
                apex[j] = apex[j - 1];
                offset[j] = offset[j - 1];
                seed[j] = seed[j - 1];
                --j;
            }
            apex[j] = a;
            offset[j] = g;
            seed[j] = s;
            ++m;
        }
        if (m == 0) continue;
        // Lower envelope, in place over the sorted sites: entries 0..k are the envelope, its top
        // (apex at, offset gt, seed st, left boundary zt) in registers, as in edt_envelope.
        int k = 0;
        float at = apex[0], gt = offset[0], zt = -INFINITY;
        uint st = seed[0];
        for (int q = 1; q < m; ++q) {
            const float aq = apex[q], gq = offset[q];
            float s = -INFINITY;
            bool keep = true;
            while (k >= 0) {
                const float dv = aq - at;
                if (dv <= 0.0f) {
                    // Same apex (the sites are sorted, so only the top's can be): only the lower
                    // parabola can be part of the envelope.
                    if (gq >= gt) {
                        keep = false;
                        break;
                    }
                } else {
                    s = 0.5f * ((gq - gt) * inv_h2 / dv + (aq + at));
                    if (s > zt) break;
                }
                if (--k >= 0) {
                    at = apex[k];
                    gt = offset[k];
                    st = seed[k];
                    zt = zb[k];
                }
            }
            if (!keep) continue;
            if (k >= 0) {
                apex[k] = at;
                offset[k] = gt;
                seed[k] = st;
                zb[k] = zt;
            }
            ++k;
            at = aq;
            gt = gq;
            st = seed[q];
            zt = k == 0 ? -INFINITY : s;
        }
        seed[k] = st;
        zb[k] = zt;
        zb[k + 1] = INFINITY;
        // Each voxel of the line gets the seed of its parabola of the envelope.
        for (int j = 0, p = 0; j <= k && p < n; ++j) {
            const uint sj = seed[j];
            for (const int end = edt_range_end(zb, j, n); p < end; ++p) tile[p * TILE + t] = sj;
        }
    }

    for (int i = 0; i < n; ++i) {
        for (int t = 0; t < width; ++t) {
            feature[base + (size_t)i * line_stride + (size_t)t * tile_stride] = tile[i * TILE + t];
        }
    }
}

#endif  // TILE

// Surface mode, last pass, written once for every width (common/lanes.clh): LANES voxels of a
// row a work-item, in vector values on CPU devices (one voxel at LANES 1). Seeds are uint bit
// patterns in vint lanes; EDT_NONE is -1 there.

// A plane entry's two 32-bit words, each two half floats: (n.x, n.y) and (n.z, d0).
VOLART_INLINE void edt_plane_words(__global const half* plane, vint index, vint* nxy, vint* nzd) {
#if LANES == 1
    const uint2 w = ((__global const uint2*)plane)[index];
    *nxy = (int)w.x;
    *nzd = (int)w.y;
#else
    const pkf lo = PK_GATHER_PAIRS((__global const float*)plane, index.lo),
              hi = PK_GATHER_PAIRS((__global const float*)plane, index.hi);
    *nxy = PK_AS_INT(PK_EVEN(lo, hi));
    *nzd = PK_AS_INT(PK_ODD(lo, hi));
#endif
}

// The half float in the low 16 bits of h, exactly (vload_half's value): the seeding writes
// normal numbers, subnormals and zeros only.
VOLART_INLINE vfloat edt_half(vint h) {
    const vint magnitude = h & 0x7fff, sign = (h & 0x8000) << 16;
#if LANES == 1
    const float normal = as_float((magnitude << 13) + (112 << 23));
    const float v = magnitude < 0x400 ? (float)magnitude * 0x1p-24f : normal;
    return as_float(as_int(v) | sign);
#else
    const pkf normal = PK_AS_FLOAT((magnitude << 13) + (112 << 23));
    const pkf v = VSELECT(normal, VTOFLOAT(magnitude) * 0x1p-24f, magnitude < 0x400);
    return PK_AS_FLOAT(PK_AS_INT(v) | sign);
#endif
}

// The squared distance from voxel centres p (index units) to the surfaces of seeds s (valid
// seeds in every lane): the disc of radius disc * (voxel diagonal projected on its plane) around
// the foot of the plane.
VOLART_INLINE vfloat edt_disc_distance2(VPoint p, vint s, int4 size, int2 bits, float4 spacing,
                                        float disc, __global const half* plane) {
    const vint cx = s & ((1 << bits.x) - 1), cy = (s >> bits.x) & ((1 << bits.y) - 1),
               cz = s >> (bits.x + bits.y);
    vint nxy, nzd;
    edt_plane_words(plane, cx + size.x * (cy + size.y * cz), &nxy, &nzd);
    const vfloat nx = edt_half(nxy), ny = edt_half(nxy >> 16), nz = edt_half(nzd),
                 d0 = edt_half(nzd >> 16);
    // From the foot of the seed's plane to the voxel centre: along the normal, and across.
    const vfloat vx = (p.x - VTOFLOAT(cx)) * spacing.x - d0 * nx,
                 vy = (p.y - VTOFLOAT(cy)) * spacing.y - d0 * ny,
                 vz = (p.z - VTOFLOAT(cz)) * spacing.z - d0 * nz;
    const vfloat along = vx * nx + vy * ny + vz * nz;
    const vfloat radius = disc * sqrt(spacing.x * spacing.x * (1.0f - nx * nx) +
                                      spacing.y * spacing.y * (1.0f - ny * ny) +
                                      spacing.z * spacing.z * (1.0f - nz * nz));
    const vfloat across =
        fmax(sqrt(fmax(vx * vx + vy * vy + vz * vz - along * along, 0.0f)) - radius, 0.0f);
    return along * along + across * across;
}

// The seeds of the voxels (x0 + dx .. x0 + dx + LANES - 1, y, z), x clamped to the grid: vector
// loads where the packet and its neighbours along x lie inside the row, else lane by lane.
VOLART_INLINE vint edt_features(__global const uint* feature, int4 size, int x0, int dx, int y,
                                int z, bool inside) {
    const size_t row = voxel_index(size, 0, y, z);
#if LANES == 1
    return (int)feature[row + (size_t)clamp(x0 + dx, 0, size.x - 1)];
#else
    if (inside) return PK_AS_INT(ROW_LOAD((__global const float*)feature + row + x0 + dx));
    return PK_GATHER_INT(feature + row, clamp(x0 + dx + PK_LANE_INDEX, 0, size.x - 1));
#endif
}

// Surface mode, last pass: the distance from the voxel centre to the surfaces of the nearest seed
// of this voxel and, within sqrt(near2) of the surface, of its 26 neighbours' (there the nearest
// foot point need not lie on the nearest surface disc), signed by the side of the iso-value when
// `signed_out`. The discs of seeds about a voxel apart cover the surface without the dents of
// point samples. In lanes a packet tries the neighbours only when one of its voxels is near:
// one voxel a work-item, PoCL's vectoriser had run the 26 for every voxel (23 % of a run).
__kernel void edt_surface_finish(__global const float* geo, __global const uint* feature,
                                 __global const half* plane, __global float* out, int4 size,
                                 int2 bits, float iso, float4 spacing, float disc,
                                 int signed_out, float near2) {
    const int x0 = (int)get_global_id(0) * LANES, y = get_global_id(1), z = get_global_id(2);
    if (x0 >= size.x || y >= size.y || z >= size.z) return;
    const int count = min(LANES, size.x - x0);
    const bool inside = x0 >= 1 && x0 + LANES + 1 <= size.x;
    const vint none = (vint)(int)EDT_NONE;
    const VPoint p = VPOINT((vfloat)(float)x0 + VLANE, (vfloat)(float)y, (vfloat)(float)z);
    const vint own = edt_features(feature, size, x0, 0, y, z, x0 + LANES <= size.x);
    const vint has_own = own != none;
    // Lanes without a seed read seed 0's plane (any valid address) and discard it.
    const vint own_safe = VSELECT((vint)0, own, has_own);
    vfloat best =
        VSELECT((vfloat)INFINITY, edt_disc_distance2(p, own_safe, size, bits, spacing, disc, plane),
                has_own);
    const vint near = best < near2;
    if (VANY(near)) {
        vint previous = own;  // neighbours often share a seed
        for (int dz = -1; dz <= 1; ++dz) {
            const int k = clamp(z + dz, 0, size.z - 1);
            for (int dy = -1; dy <= 1; ++dy) {
                const int j = clamp(y + dy, 0, size.y - 1);
                for (int dx = -1; dx <= 1; ++dx) {
                    const vint s = edt_features(feature, size, x0, dx, j, k, inside);
                    const vint use = near & (s != none) & (s != previous) & (s != own);
                    if (!VANY(use)) continue;
                    const vfloat d = edt_disc_distance2(p, VSELECT(own_safe, s, use), size, bits,
                                                        spacing, disc, plane);
                    best = VSELECT(best, fmin(best, d), use);
                    previous = VSELECT(previous, s, use);
                }
            }
        }
    }
    const size_t at = voxel_index(size, x0, y, z);
    const vfloat dist = sqrt(best);
    const vint flip = signed_out ? (row_load(geo, at, count) >= iso) : (vint)0;
    row_store(VSELECT(dist, -dist, flip), out, at, count);
}
