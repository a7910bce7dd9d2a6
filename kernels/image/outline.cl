// Outlines from distance information (paper 4.4, Fig 8), an image pass over the buffers a render
// forwards: a hit pixel lies on a line when a pixel within `radius` of it lies behind it by more
// than `depth_jump` times its own depth (or shows nothing), or, not in front of it, turns the
// normal by more than the crease angle or (with ids) belongs to another object. Only the front
// side of a depth jump draws, so a line is `radius` pixels wide. The line colour goes over the
// colour buffer in place (only depth, normal and id are read around the pixel). Include/volart/
// image_passes.hpp documents the parameters; tests/reference/image_ref.hpp is the reference.
// Which TILE x TILE tiles may hold a line (1) and which cannot (0): over the tile and the reach
// of its discs (`reach`, the widest radius), every depth finite and within `depth_jump` of the
// least (so no neighbour lies behind another by more), one id (with ids), and every normal within
// an angle of the first that, doubled, stays under the crease angle (with the normals' least
// length squared, a bound on any two normals' dot product). Margins of 1e-4 keep the test on the
// safe side of float rounding: a tile it passes is tested pixel by pixel, exactly. Most of a
// picture is smooth surface, whose tiles the outline then skips whole.
__kernel void outline_tiles(__global const float* depth, __global const float* normal,
                            __global const float* id, int use_ids, int width, int height,
                            float depth_jump, float cos_crease, int reach, int tiles_x, int tiles_y,
                            __global uchar* maybe) {
    const int tx = get_global_id(0), ty = get_global_id(1);
    if (tx >= tiles_x || ty >= tiles_y) return;
    const int x0 = max(tx * TILE - reach, 0), x1 = min(tx * TILE + TILE - 1 + reach, width - 1);
    const int y0 = max(ty * TILE - reach, 0), y1 = min(ty * TILE + TILE - 1 + reach, height - 1);
    const size_t first = (size_t)y0 * (size_t)width + (size_t)x0;
    const float3 n0 = normalize(vload3(first, normal));
    const float id0 = id[first];
    float z_lo = INFINITY, z_hi = -INFINITY, cos_lo = 1.0f, len2_lo = INFINITY;
    bool finite = true, one_id = true;
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            const size_t q = (size_t)y * (size_t)width + (size_t)x;
            const float z = depth[q];
            const float3 n = vload3(q, normal);
            const float len2 = dot(n, n);
            finite = finite && isfinite(z) && len2 > 0.0f;
            z_lo = fmin(z_lo, z);
            z_hi = fmax(z_hi, z);
            len2_lo = fmin(len2_lo, len2);
            cos_lo = fmin(cos_lo, dot(n * rsqrt(len2), n0));
            one_id = one_id && (!use_ids || id[q] == id0);
        }
    }
    const bool flat = z_hi - z_lo < depth_jump * z_lo * (1.0f - 1e-4f);
    const bool smooth =
        cos_crease < -1.0f ||
        (cos_lo > 0.0f &&
         len2_lo * (1.0f - 1e-4f) * (2.0f * cos_lo * cos_lo - 1.0f) > cos_crease + 1e-4f);
    maybe[ty * tiles_x + tx] = !(finite && flat && one_id && smooth);
}

__kernel void outline(__global const float* depth, __global const float* normal,
                      __global const float* id, int use_ids, int width, int height,
                      float depth_jump, float cos_crease, int radius, float4 line, float near,
                      float far, int radius_far, float darkness_far, __global const uchar* maybe,
                      int tiles_x, __global float* color) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    if (!maybe[(y / TILE) * tiles_x + x / TILE]) return;  // the same for the work-group
    const size_t p = (size_t)y * (size_t)width + (size_t)x;
    const float z = depth[p];
    if (!isfinite(z)) return;  // lines lie on objects
    const float3 n = vload3(p, normal);
    const float own_id = use_ids ? id[p] : 0.0f;
    // Width and darkness by distance (far > near), else the same everywhere.
    const float t = far > near ? clamp((z - near) / (far - near), 0.0f, 1.0f) : 0.0f;
    const int r = (int)round((float)radius + t * (float)(radius_far - radius));
    const float darkness = line.w + t * (darkness_far - line.w);
    bool on_line = false;
    for (int dy = -r; dy <= r && !on_line; ++dy) {
        for (int dx = -r; dx <= r && !on_line; ++dx) {
            if ((dx == 0 && dy == 0) || dx * dx + dy * dy > r * r) continue;
            const int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
            const size_t q = (size_t)qy * (size_t)width + (size_t)qx;
            const float zq = depth[q];
            if (!isfinite(zq) || zq - z > depth_jump * z) {
                on_line = true;
            } else if (zq >= z) {
                on_line = dot(n, vload3(q, normal)) < cos_crease || (use_ids && id[q] != own_id);
            }
        }
    }
    if (!on_line) return;
    const float4 c = vload4(p, color);
    vstore4((float4)(c.xyz + (line.xyz - c.xyz) * darkness, c.w + (1.0f - c.w) * darkness), p,
            color);
}
