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
                      __global float* color) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t p = (size_t)y * (size_t)width + (size_t)x;
    const float z = depth[p];
    if (!isfinite(z)) return;  // lines lie on objects
    const float3 n = vload3(p, normal);
    const float own_id = use_ids ? id[p] : 0.0f;
    bool on_line = false;
    for (int dy = -radius; dy <= radius && !on_line; ++dy) {
        for (int dx = -radius; dx <= radius && !on_line; ++dx) {
            if ((dx == 0 && dy == 0) || dx * dx + dy * dy > radius * radius) continue;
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
    vstore4((float4)(c.xyz + (line.xyz - c.xyz) * line.w, c.w + (1.0f - c.w) * line.w), p, color);
}
