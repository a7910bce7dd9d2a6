// The ray caster's parameter blocks, in one layout that both the C++ host (host/render/) and
// OpenCL C (kernels/render/) include, so the two cannot drift apart. The host fills them and uploads
// them into __constant buffers: nothing of this rides in the kernel's argument list, whose 1 KB
// OpenCL 1.2 guarantees is left to buffers and control volumes.
//
// Only 4-byte scalars and 16-byte vectors, vectors first within each group, so that C++ and OpenCL
// C lay the structs out alike; the host checks the sizes with static_assert.
#ifndef VOLART_RENDER_LAYOUT_H
#define VOLART_RENDER_LAYOUT_H

#ifdef __OPENCL_C_VERSION__
#define VA_FLOAT4 float4
#define VA_INT4 int4
#define VA_FLOAT float
#define VA_INT int
#define VA_UINT uint
#else
#include <CL/cl_platform.h>
#define VA_FLOAT4 cl_float4
#define VA_INT4 cl_int4
#define VA_FLOAT cl_float
#define VA_INT cl_int
#define VA_UINT cl_uint

#endif

#define VOLART_MAX_LIGHTS 8

typedef struct {
    VA_FLOAT4 light_vec[VOLART_MAX_LIGHTS];    // xyz: unit vector to a directional light (w 0)
                                               // or a point light's position (w 1)
    VA_FLOAT4 light_color[VOLART_MAX_LIGHTS];  // rgb: colour times intensity
    VA_FLOAT4 ambient;                         // rgb ambient light
    VA_FLOAT4 material;                        // ambient, diffuse, specular, shininess
    VA_FLOAT4 eye;      // perspective: the eye; orthographic: centre of the image plane
    VA_FLOAT4 forward;  // unit viewing direction
    VA_FLOAT4 right;    // unit, to the right of the image
    VA_FLOAT4 up;       // unit, up the image
    VA_FLOAT4 half_extent;  // xy: half the image plane's width and height at distance 1
                            // (perspective) or in world units (orthographic)
    VA_FLOAT4 w2i[3];            // world -> index of the marched grid, affine rows
    VA_FLOAT4 i2w[3];            // index -> world, affine rows
    VA_FLOAT4 grad_to_world[3];  // index-space gradient -> world-space gradient, rows
    VA_FLOAT4 background;
    VA_FLOAT4 surface_color;
    VA_INT4 size;    // the grid's voxels per axis
    VA_INT4 bricks;  // bricks of BRICK^3 voxels per axis
    VA_FLOAT4 world_center;  // xyz: the marched box's centre in the world; w: its radius
    VA_FLOAT4 grow_lo, grow_hi;  // xyz: how far (index units per axis) the marched box extends
                                 // beyond the grid's below and above, where sample filters make
                                 // opacity (GROWN_BOX); else 0
    VA_INT width, height, light_count, lut_size;
    VA_FLOAT step, opacity_exponent, iso, early_termination;
    VA_FLOAT depth_threshold, lut_lo, lut_inv_range;
    VA_UINT seed;
    VA_INT jitter;
    // The ray set (render/ray_set.clh): rays from every pixel, from a random fraction of them, or
    // from `ray_count` random points of the image each filling the pixels within `footprint`.
    VA_INT ray_count;
    VA_FLOAT ray_fraction, footprint;
    // The curved image plane: plane_nu x plane_nv control points (a curve when plane_nv is 1),
    // in their own __constant buffer (kept out of this struct, which the packet kernel copies).
    VA_INT plane_nu, plane_nv, pad0, pad1;
} RenderParams;

// f_npr-shade's strokes (render/npr_strokes.cl, include/volart/npr.hpp), seeded on a lattice of
// cells over the rendered grid.
typedef struct {
    VA_FLOAT4 cell;             // xyz: a lattice cell in grid index units per axis; w: in world units
    VA_FLOAT4 paper, ink;       // rgb
    VA_FLOAT4 world_direction;  // xyz: unit, the first layer's direction for DIRECTION_WORLD
    VA_INT4 cells;              // xyz: lattice cells per axis; w: all of them
    VA_FLOAT length, width, darkness, wobble;
    VA_FLOAT angle_cos, angle_sin, density, light;
    VA_FLOAT grain;
    VA_FLOAT hide;    // world: strokes stop at surfaces this much nearer than their candidate
    VA_INT layers;
    VA_UINT id_mask;  // bit i: id i is drawn (ids 0 .. 31); all ones: every id
    VA_INT clip;      // strokes stay on the drawn objects' pixels (else they may overshoot them)
    VA_INT pad0, pad1, pad2;
} NprParams;

#endif
