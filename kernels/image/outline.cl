// Outlines from distance information (paper 4.4, Fig 8), an image pass over the buffers a render
// forwards: a hit pixel lies on a line when a pixel within `radius` of it lies behind it by more
// than `depth_jump` times its own depth (or shows nothing), or, not in front of it, turns the
// normal by more than the crease angle or (with ids) belongs to another object. Only the front
// side of a depth jump draws, so a line is `radius` pixels wide. The line colour goes over the
// colour buffer in place (only depth, normal and id are read around the pixel). Include/volart/
// image_passes.hpp documents the parameters; tests/reference/image_ref.hpp is the reference.
__kernel void outline(__global const float* depth, __global const float* normal,
                      __global const float* id, int use_ids, int width, int height,
                      float depth_jump, float cos_crease, int radius, float4 line,
                      float near, float far, int radius_far, float darkness_far,
                      __global float* color) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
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
    vstore4((float4)(c.xyz + (line.xyz - c.xyz) * darkness, c.w + (1.0f - c.w) * darkness), p, color);
}
