// Outlines from distance information (paper 4.4, Fig 8), an image pass over the buffers a render
// forwards: a hit pixel lies on a line when a pixel within `radius` of it lies behind it by more
// than `depth_jump` times its own depth (or shows nothing), or, not in front of it, turns the
// normal by more than the crease angle or (with ids) belongs to another object. Only the front
// side of a depth jump draws, so a line is `radius` pixels wide. The line colour goes over the
// colour buffer in place (only depth, normal and id are read around the pixel). Include/volart/
// image_passes.hpp documents the parameters; tests/reference/image_ref.hpp is the reference.
//
// LANES pixels of a row a work-item (image/pixels.clh), every neighbour of the widest disc tested
// for all of them without branches. The normals are first taken apart into planes (outline_planes)
// so that a neighbour's are three vector loads: taken apart at each neighbour, as the first packet
// version did, a 7-pixel disc ran 1.3 times slower than one work-item a pixel. Most packets hold no
// line and never touch the colour. (A first pass that proved 8 x 8 tiles free of lines cost as
// much as this whole pass: one work-item a tile read its neighbours through gathers.)
#include "image/pixels.clh"

// The normals' x, y and z as three planes of `pixels` floats.
__kernel void outline_planes(__global const float* normal, int width, int height,
                             __global float* planes) {
    const int x = (int)get_global_id(0) * LANES, y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t row = (size_t)y * (size_t)width, pixels = (size_t)width * (size_t)height;
    const VFloat4 n = pixels_channels(pixels_load(normal, 3 * row, x, 3, width), 3);
    pixels_store_channel(n.x, planes, row, x, width);
    pixels_store_channel(n.y, planes + pixels, row, x, width);
    pixels_store_channel(n.z, planes + 2 * pixels, row, x, width);
}

// Whether neighbour (dx, dy) puts each lane's pixel on a line, for a disc of radius squared r2
// (per lane). `inside`: the neighbours lie on the row, read without clamps (a constant where
// this inlines).
VOLART_INLINE vint outline_neighbour(__global const float* depth, __global const float* planes,
                                     __global const float* id, int use_ids, int width,
                                     size_t pixels, float depth_jump, float cos_crease, int x,
                                     size_t qrow, int dx, int dy, vfloat z, vfloat n_x, vfloat n_y,
                                     vfloat n_z, vfloat own_id, vfloat r2, const bool inside) {
    const int qx = x + dx;
#define OUTLINE_AT(p) \
    (inside ? pixels_load_inside(p, qrow, qx, 1, 0) : pixels_load_channel(p, qrow, qx, width))
    const vfloat zq = OUTLINE_AT(depth);
    vint crease = (vint)0;
    if (cos_crease >= -1.0f) {  // -2: no creases
        const vfloat d = n_x * OUTLINE_AT(planes) + n_y * OUTLINE_AT(planes + pixels) +
                         n_z * OUTLINE_AT(planes + 2 * pixels);
        crease = d < cos_crease;
    }
    if (use_ids) crease = crease | (OUTLINE_AT(id) != own_id);
#undef OUTLINE_AT
    vint in_disc = (float)(dx * dx + dy * dy) <= r2;
    if (!inside) {
        const vfloat qcolumn = VLANE + (float)qx;
        in_disc = in_disc & qcolumn >= 0.0f & qcolumn < (float)width;
    }
    const vint behind = !(fabs(zq) < INFINITY) | zq - z > depth_jump * z;
    return in_disc & (behind | (zq >= z & crease));
}

__kernel void outline(__global const float* depth, __global const float* planes,
                      __global const float* id, int use_ids, int width, int height,
                      float depth_jump, float cos_crease, int radius, float4 line, float near,
                      float far, int radius_far, float darkness_far, __global float* color) {
    const int x = (int)get_global_id(0) * LANES, y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t row = (size_t)y * (size_t)width, pixels = (size_t)width * (size_t)height;
    const vfloat z = pixels_load_channel(depth, row, x, width);
    const vfloat n_x = pixels_load_channel(planes, row, x, width);
    const vfloat n_y = pixels_load_channel(planes + pixels, row, x, width);
    const vfloat n_z = pixels_load_channel(planes + 2 * pixels, row, x, width);
    const vfloat own_id = use_ids ? pixels_load_channel(id, row, x, width) : 0.0f;
    // Width and darkness by distance (far > near), else the same everywhere; the disc's radius
    // squared per pixel.
    const vfloat t = far > near ? clamp((z - near) / (far - near), 0.0f, 1.0f) : 0.0f;
    const vfloat r = round((float)radius + t * (float)(radius_far - radius));
    const vfloat r2 = r * r;
    // Every neighbour of the widest disc (REACH, a build option), the pixel itself aside. Where
    // they all lie on the row, the loops unroll into loads at constant offsets; the packets at
    // the rows' ends clamp lane by lane, in plain loops (unrolled too, width 8 took PoCL 27 s to
    // build, not 12).
    vint on_line = (vint)0;
    if (x >= REACH && x + LANES + REACH <= width) {
#pragma unroll
        for (int dy = -REACH; dy <= REACH; ++dy) {
            const int qy = y + dy;
            if (qy < 0 || qy >= height) continue;
#pragma unroll
            for (int dx = -REACH; dx <= REACH; ++dx) {
                if ((dx == 0 && dy == 0) || dx * dx + dy * dy > REACH * REACH) continue;
                on_line = on_line | outline_neighbour(depth, planes, id, use_ids, width, pixels,
                                                      depth_jump, cos_crease, x,
                                                      (size_t)qy * (size_t)width, dx, dy, z, n_x,
                                                      n_y, n_z, own_id, r2, true);
            }
        }
    } else {
#pragma unroll 1
        for (int dy = max(-REACH, -y); dy <= min(REACH, height - 1 - y); ++dy) {
#pragma unroll 1
            for (int dx = -REACH; dx <= REACH; ++dx) {
                if ((dx == 0 && dy == 0) || dx * dx + dy * dy > REACH * REACH) continue;
                on_line = on_line | outline_neighbour(depth, planes, id, use_ids, width, pixels,
                                                      depth_jump, cos_crease, x,
                                                      (size_t)(y + dy) * (size_t)width, dx, dy, z,
                                                      n_x, n_y, n_z, own_id, r2, false);
            }
        }
    }
    on_line = on_line & fabs(z) < INFINITY;  // lines lie on objects
    if (!VANY(on_line)) return;
    const vfloat darkness = line.w + t * (darkness_far - line.w);
    VFloat4 c = pixels_channels(pixels_load(color, 4 * row, x, 4, width), 4);
    c.x = VSELECT(c.x, c.x + (line.x - c.x) * darkness, on_line);
    c.y = VSELECT(c.y, c.y + (line.y - c.y) * darkness, on_line);
    c.z = VSELECT(c.z, c.z + (line.z - c.z) * darkness, on_line);
    c.w = VSELECT(c.w, c.w + (1.0f - c.w) * darkness, on_line);
    pixels_store(pixels_floats(c, 4), color, 4 * row, x, 4, width);
}
