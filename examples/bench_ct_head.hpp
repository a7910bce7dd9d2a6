// The CT head as the render benchmarks see it (bench_render, bench_image): upright, with the
// transfer function of examples/scenes/ct_head_dvr.json (translucent skin, opaque bone), the
// camera of the scenes (azimuth 210, elevation 10, fov 30, fill 0.95) and their two lights; the
// camera goes into the output's header lines.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "volart/io.hpp"
#include "volart/render.hpp"

namespace volart::bench {

struct CtHead {
    Volume volume;
    DeviceTransferFunction tf;
    Camera camera;
    std::vector<Light> lights;
};

inline CtHead LoadCtHead(Context& ctx, const std::string& path) {
    Volume head = Volume::FromHost(ctx, ReadVolumeFile(path));
    head.set_transform(glm::mat4(1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1));  // upright
    DeviceTransferFunction tf(ctx, TransferFunction({{0, {0, 0, 0}},
                                                     {700, {0.85f, 0.55f, 0.45f}},
                                                     {1100, {0.9f, 0.65f, 0.55f}},
                                                     {1400, {0.95f, 0.92f, 0.85f}},
                                                     {3272, {1, 1, 1}}},
                                                    {{0, 0},
                                                     {650, 0},
                                                     {800, 0.025f},
                                                     {1150, 0.025f},
                                                     {1300, 0},
                                                     {1400, 0},
                                                     {1600, 0.85f},
                                                     {3272, 0.95f}}));
    const Camera camera = Camera::Framing(head.WorldBounds(), 210.0f, 10.0f, 30.0f, 0.95f);
    std::printf("# camera: eye=%.6g,%.6g,%.6g target=%.6g,%.6g,%.6g up=%.6g,%.6g,%.6g fov=%.6g\n",
                camera.eye.x, camera.eye.y, camera.eye.z, camera.target.x, camera.target.y,
                camera.target.z, camera.up.x, camera.up.y, camera.up.z, camera.fov_y);
    std::vector<Light> lights = {
        Light{Light::Type::kDirectional, {0.5f, -0.8f, -0.4f}, {}, {1, 1, 1}, 0.9f},
        Light{Light::Type::kDirectional, {-0.7f, -0.3f, 0.2f}, {}, {1, 1, 1}, 0.3f}};
    return {std::move(head), std::move(tf), camera, std::move(lights)};
}

// The shaded DVR render of bench_render (step 0.5, both lights), and the bone iso-surface of
// examples/scenes/fig7*.json and fig10_pen_and_ink.json (iso 1500, the key light, matte), at
// width x height; both return only the depth buffer unless told otherwise.
inline RenderSettings ShadedDvr(const CtHead& ct, int width, int height) {
    RenderSettings dvr;
    dvr.width = width;
    dvr.height = height;
    dvr.step = 0.5f;
    dvr.lights = ct.lights;
    dvr.buffers = {BufferKind::kDepth};
    return dvr;
}
inline RenderSettings BoneIso(const CtHead& ct, int width, int height) {
    RenderSettings iso = ShadedDvr(ct, width, height);
    iso.mode = RenderMode::kIso;
    iso.iso = 1500.0f;
    iso.material = Material{0.15f, 0.85f, 0.0f, 32.0f};
    iso.lights = {ct.lights[0]};
    return iso;
}

}  // namespace volart::bench
