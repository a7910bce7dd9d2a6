// The ray caster, one ray per work-item, in stages (render/*.clh): ray set and generation
// (ray.clh) -> march (march_dvr / march_iso / march_mip), whose samples pass the filter hooks
// (sample.clh) -> write (result.clh). The march is chosen at build time by MARCH_DVR, MARCH_ISO or
// MARCH_MIP; the other options are listed where they are read. Rays of the default set are the
// image's pixels, written in place; rays from random image points (RAYS_POINTS) store their
// results as records that render/splat.cl spreads over the pixels around them. CPU devices march
// filter-free DVR and iso in packets of 16 rays instead (raycast_packets.cl).
#include "render/march.clh"
#if MARCH_DVR
#include "render/march_dvr.clh"
#define MARCH march_dvr
#elif MARCH_ISO
#include "render/march_iso.clh"
#define MARCH march_iso
#else
#include "render/march_mip.clh"
#define MARCH march_mip
#endif

__kernel void raycast(MARCH_PARAMS, OUTPUT_PARAMS, __global float* records
#if DEFERRED_CVG
                      , CVG_MORE_LEAF_PARAMS
#endif
) {
#if RAYS_POINTS
    const uint id = (uint)get_global_id(0);
    if (id >= (uint)P->ray_count) return;
#else
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= P->width || py >= P->height) return;
    const uint id = (uint)py * (uint)P->width + (uint)px;
#endif
    float2 image;
    RayResult r = empty_result();
    if (ray_image_point(P, id, &image)) {
        const Ray ray = generate_ray(P, plane, image, id);
        if (ray.valid) r = MARCH(&ray, MARCH_PASS MARCH_CVG_PASS);
    }
#if RAYS_POINTS
    store_record(records, id, &r);
#else
    write_result(P, &r, id, OUTPUT_PASS);
#endif
}
