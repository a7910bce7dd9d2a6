// Ray-casting benchmark on the CT head: shaded DVR (step 0.5 voxel) and the bone iso-surface at
// 512x512 by default. Prints one parsable line per configuration:
//   bench=render mode=... size=WxH median_ms=... min_ms=... msamples_per_s=... device="..."
// Usage: bench_render [--volume FILE] [--width N] [--height N] [--iters N] [--warmup N]
//                     [--device SELECTOR]
#include <cstdio>
#include <numeric>

#include "examples/bench_common.hpp"
#include "volart/io.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"

using namespace volart;

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const std::string volume_path = flags.Get("volume", VOLART_DEFAULT_CT);
    const int width = flags.Int("width", 512), height = flags.Int("height", 512);
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    bench::PrintHeader(ctx);

    Volume head = Volume::FromHost(ctx, ReadVolumeFile(volume_path));
    head.set_transform(glm::mat4(1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1));  // upright
    // The transfer function of examples/scenes/ct_head_dvr.json: translucent skin, opaque bone.
    DeviceTransferFunction tf(
        ctx, TransferFunction({{0, {0, 0, 0}}, {700, {0.85f, 0.55f, 0.45f}}, {1100, {0.9f, 0.65f, 0.55f}},
                               {1400, {0.95f, 0.92f, 0.85f}}, {3272, {1, 1, 1}}},
                              {{0, 0}, {650, 0}, {800, 0.025f}, {1150, 0.025f}, {1300, 0},
                               {1400, 0}, {1600, 0.85f}, {3272, 0.95f}}));
    const Camera camera = Camera::Framing(head.WorldBounds(), 210.0f, 10.0f, 30.0f, 0.95f);

    struct Config {
        const char* name;
        RenderMode mode;
    };
    for (const Config& c : {Config{"dvr_shaded", RenderMode::kDvr}, Config{"iso_shaded", RenderMode::kIso}}) {
        RenderSettings s;
        s.width = width;
        s.height = height;
        s.mode = c.mode;
        s.iso = 1500.0f;
        s.step = 0.5f;
        s.lights = {Light{Light::Type::kDirectional, {0.5f, -0.8f, -0.4f}, {}, {1, 1, 1}, 0.9f},
                    Light{Light::Type::kDirectional, {-0.7f, -0.3f, 0.2f}, {}, {1, 1, 1}, 0.3f}};
        // One untimed render counts the samples every ray takes.
        RenderSettings counting = s;
        counting.buffers = {BufferKind::kSamples};
        const auto per_pixel = Render(head, &tf, camera, counting).Download(BufferKind::kSamples);
        const double samples = std::accumulate(per_pixel.begin(), per_pixel.end(), 0.0);
        s.buffers = {BufferKind::kDepth};
        const bench::Timing t = bench::Measure(warmup, iters, [&] {
            Render(head, &tf, camera, s);
            ctx.Finish();
        });
        std::printf("bench=render mode=%s size=%dx%d step=0.5 median_ms=%.2f min_ms=%.2f "
                    "samples=%.0f msamples_per_s=%.1f iters=%d device=\"%s\"\n",
                    c.name, width, height, t.median_ms, t.min_ms, samples,
                    samples / (t.median_ms * 1e3), iters, ctx.device().name.c_str());
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
}
