// Ray-casting benchmark on the CT head: shaded DVR (step 0.5 voxel) and the bone iso-surface at
// 512x512 by default. Prints one parsable line per configuration:
//   bench=render mode=... size=WxH median_ms=... min_ms=... msamples_per_s=... device="..."
// Usage: bench_render [--volume FILE] [--width N] [--height N] [--iters N] [--warmup N]
//                     [--configs dvr_shaded,iso_shaded,dvr_unshaded,dvr_pre_shaded,mip,
//                                dvr_illustration,dvr_curved_plane,
//                                hypertexture_shell,hypertexture_melt,npr]
//                     [--png PREFIX] [--device SELECTOR] [--packets 0|1] [--orbit N]
//                     [--ray_lanes N[,N...]]
// --png writes each configuration's last frame to PREFIX<config>.png (examples/compare_vtk.py
// uses it). --packets 0 renders DVR with the one-ray-per-work-item kernel on CPU devices too
// (RenderSettings::ray_packets). --ray_lanes renders each configuration at each of these ray
// lanes (Context::set_ray_lanes), frame after frame in turn, so that the machine's changing load
// hits every width alike: one line each, with its `ray_lanes`. The camera, lights and transfer
// function are printed in the header lines.
// `npr` renders the pencil and hatching of examples/scenes/fig7{a,b}_*.json (the bone iso-surface)
// interleaved with shaded DVR and with the same iso-surface without strokes, printing each one's
// time over DVR's, the strokes drawn and the stroke pass's time (the render with strokes less the
// one without); then their coherence over a slow orbit (--orbit frames, a quarter of a degree
// each): the mean change between consecutive frames beside the mean change between two seeds of
// one view (issue 11 asks at most half).
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>

#include "examples/bench_common.hpp"
#include "examples/bench_ct_head.hpp"
#include "volart/distance.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"

using namespace volart;

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const std::string volume_path = flags.Get("volume", VOLART_DEFAULT_CT);
    const int width = flags.Int("width", 512), height = flags.Int("height", 512);
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    const std::string configs = "," + flags.Get("configs", "dvr_shaded,iso_shaded") + ",";
    const std::string png_prefix = flags.Get("png", "");
    const bool packets = flags.Int("packets", 1) != 0;
    const int orbit = flags.Int("orbit", 8);
    const std::string lanes_list = flags.Get("ray_lanes", "");
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    std::vector<int> ray_lanes;
    for (std::size_t at = 0; at < lanes_list.size();) {
        const std::size_t end = std::min(lanes_list.find(',', at), lanes_list.size());
        ray_lanes.push_back(std::stoi(lanes_list.substr(at, end - at)));
        ctx.set_ray_lanes(ray_lanes.back());  // InvalidArgument for a width the kernels lack
        at = end + 1;
    }
    if (ray_lanes.empty()) ray_lanes.push_back(ctx.ray_lanes());
    ctx.set_ray_lanes(ray_lanes.front());
    bench::PrintHeader(ctx);

    bench::CtHead ct = bench::LoadCtHead(ctx, volume_path);
    Volume& head = ct.volume;
    const DeviceTransferFunction& tf = ct.tf;
    const Camera& camera = ct.camera;
    const std::vector<Light>& lights = ct.lights;

    struct Config {
        const char* name;
        RenderMode mode;
        bool shading;
        Classification classification;
        std::vector<RenderFilter> filters = {};
        ImagePlane plane = {};
    };
    // The filters of examples/scenes/render_depth_cue.json and render_illustration.json, and the
    // curved image plane of render_warp.json.
    const std::vector<RenderFilter> illustration = {
        DepthCue{0, 0, 0.75f, 0.8f, 1.2f}, BoundaryEnhance{0.3f, 3.0f, 0.6f, 0.0f},
        SilhouetteEnhance{0.4f, 2.0f, 2.0f}, OrientedFade{std::nullopt, 0.5f, 2.0f},
        DistanceColor{{0.15f, 0.25f, 0.6f}, 0, 0, 0.6f, 1.0f},
        ToneShading{{0.5f, 0.45f, 0.1f}, {0.05f, 0.1f, 0.45f}, 0.3f, 0.6f}};
    // The hypertextures of examples/scenes/ct_head_hypertexture_*.json, over the same transfer
    // function (skin and bone).
    Hypertexture shell;
    shell.reach = 16;
    shell.frequency = 0.03f;
    shell.octaves = 3;
    shell.amplitude = 0.8f;
    shell.bias = 0.4f;
    shell.density = 0.1f;
    Hypertexture melt;
    melt.kind = Hypertexture::Kind::kMelt;
    melt.reach = 3;
    melt.frequency = 0.08f;
    melt.amplitude = 0.3f;
    melt.density = 0.9f;
    melt.displacement = 40;
    const ImagePlane warp{ImagePlane::Shape::kPatch, ImagePlane::Rays::kFromEye, false, 3,
                          {{-0.28f, 0.28f, 1.15f}, {0, 0.3f, 0.95f}, {0.28f, 0.28f, 1.15f},
                           {-0.3f, 0, 0.95f}, {0, 0, 0.75f}, {0.3f, 0, 0.95f},
                           {-0.28f, -0.28f, 1.15f}, {0, -0.3f, 0.95f}, {0.28f, -0.28f, 1.15f}}};
    const Config all[] = {
        {"dvr_shaded", RenderMode::kDvr, true, Classification::kPost},
        {"iso_shaded", RenderMode::kIso, true, Classification::kPost},
        {"dvr_unshaded", RenderMode::kDvr, false, Classification::kPost},
        {"dvr_pre_shaded", RenderMode::kDvr, true, Classification::kPre},
        {"mip", RenderMode::kMip, false, Classification::kPost},
        {"hypertexture_shell", RenderMode::kDvr, true, Classification::kPost, {shell}},
        {"hypertexture_melt", RenderMode::kDvr, true, Classification::kPost, {melt}},
        {"dvr_illustration", RenderMode::kDvr, true, Classification::kPost, illustration},
        {"dvr_curved_plane", RenderMode::kDvr, true, Classification::kPost, {}, warp}};
    for (const Config& c : all) {
        if (configs.find("," + std::string(c.name) + ",") == std::string::npos) continue;
        if (c.classification == Classification::kPre && !head.HasChannel("opacity"))
            Classify(head, tf);
        const bool hyper = !c.filters.empty() && std::holds_alternative<Hypertexture>(c.filters[0]);
        if (hyper && !head.HasChannel("distance"))
            DistanceVolume(head, DistanceOptions{1400.0f, DistanceMode::kSurface, true});
        RenderSettings s;
        s.width = width;
        s.height = height;
        s.mode = c.mode;
        s.shading = c.shading;
        s.classification = c.classification;
        s.iso = 1500.0f;
        s.step = 0.5f;
        s.ray_packets = packets;
        s.filters = c.filters;
        s.image_plane = c.plane;
        s.lights = lights;
        // One untimed render counts the samples every ray takes.
        RenderSettings counting = s;
        counting.buffers = {BufferKind::kSamples};
        const auto per_pixel = Render(head, &tf, camera, counting).Download(BufferKind::kSamples);
        const double samples = std::accumulate(per_pixel.begin(), per_pixel.end(), 0.0);
        s.buffers = {BufferKind::kDepth};
        std::optional<ImageBuffers> last;
        std::vector<std::function<void()>> works;
        for (const int lanes : ray_lanes) {
            works.push_back([&, lanes] {
                ctx.set_ray_lanes(lanes);
                last.emplace(Render(head, &tf, camera, s));
                ctx.Finish();
            });
        }
        const std::vector<bench::Timing> times = bench::MeasureInterleaved(warmup, iters, works);
        ctx.set_ray_lanes(ray_lanes.front());
        if (!png_prefix.empty()) WritePng(png_prefix + c.name + ".png", *last);
        for (std::size_t k = 0; k < times.size(); ++k) {
            const bench::Timing& t = times[k];
            std::printf(
                "bench=render mode=%s size=%dx%d step=0.5 median_ms=%.2f min_ms=%.2f "
                "cpu_ms=%.1f samples=%.0f msamples_per_s=%.1f iters=%d ray_lanes=%d "
                "device=\"%s\"\n",
                c.name, width, height, t.median_ms, t.min_ms, t.cpu_median_ms, samples,
                samples / (t.median_ms * 1e3), iters, ray_lanes[k], ctx.device().name.c_str());
        }
    }
    if (configs.find(",npr,") != std::string::npos) {
        RenderSettings dvr = bench::ShadedDvr(ct, width, height);
        dvr.ray_packets = packets;
        const RenderSettings iso = bench::BoneIso(ct, width, height);
        // The strokes of fig7a_pencil.json and fig7b_hatching.json.
        NprShading pencil;
        pencil.spacing = 3;
        pencil.length = 16;
        pencil.darkness = 0.6f;
        pencil.light = 0.6f;
        NprShading hatching;
        hatching.style = NprShading::Style::kHatching;
        hatching.spacing = 4;
        hatching.length = 18;
        hatching.width = 1.0f;
        hatching.darkness = 0.7f;
        hatching.wobble = 0.02f;
        hatching.density = 0.9f;
        const std::pair<const char*, NprShading> styles[] = {{"npr_pencil", pencil},
                                                             {"npr_hatching", hatching}};
        for (const auto& [name, npr] : styles) {
            RenderSettings s = iso;
            s.npr = npr;
            std::optional<ImageBuffers> last;
            const auto t = bench::MeasureInterleaved(
                warmup, iters,
                {[&] { Render(head, &tf, camera, dvr); ctx.Finish(); },
                 [&] { Render(head, &tf, camera, iso); ctx.Finish(); },
                 [&] { last.emplace(Render(head, &tf, camera, s)); ctx.Finish(); }});
            if (!png_prefix.empty()) WritePng(png_prefix + name + ".png", *last);
            std::printf(
                "bench=render mode=%s size=%dx%d median_ms=%.2f min_ms=%.2f cpu_ms=%.1f "
                "dvr_shaded_ms=%.2f over_dvr=%.2f iso_ms=%.2f stroke_pass_ms=%.2f strokes=%u "
                "iters=%d device=\"%s\"\n",
                name, width, height, t[2].median_ms, t[2].min_ms, t[2].cpu_median_ms,
                t[0].median_ms, t[2].median_ms / t[0].median_ms, t[1].median_ms,
                t[2].median_ms - t[1].median_ms, last->StrokeCount(), iters,
                ctx.device().name.c_str());
        }
        // Coherence: strokes anchored on the object move with it.
        const auto change = [](const std::vector<float>& a, const std::vector<float>& b) {
            double sum = 0;
            for (std::size_t i = 0; i < a.size(); i += 4)
                for (int k = 0; k < 3; ++k) sum += std::abs(a[i + k] - b[i + k]);
            return 255.0 * sum / (3.0 * double(a.size() / 4));
        };
        for (const auto& [name, npr] : styles) {
            RenderSettings s = iso;
            s.npr = npr;
            s.buffers = {};
            const auto frame = [&](float azimuth, std::uint32_t seed) {
                s.seed = seed;
                const Camera c = Camera::Framing(head.WorldBounds(), azimuth, 10.0f, 30.0f, 0.95f);
                return Render(head, &tf, c, s).Download(BufferKind::kColor);
            };
            std::vector<float> previous = frame(210.0f, 1);
            double frames = 0;
            for (int k = 1; k <= orbit; ++k) {
                std::vector<float> next = frame(210.0f + 0.25f * float(k), 1);
                frames += change(previous, next);
                previous = std::move(next);
            }
            const double seeds = change(frame(210.0f, 1), frame(210.0f, 2));
            std::printf(
                "bench=npr_coherence mode=%s size=%dx%d orbit_frames=%d degrees_per_frame=0.25 "
                "frame_change=%.2f seed_change=%.2f ratio=%.2f (of 255, mean per channel)\n",
                name, width, height, orbit, frames / orbit, seeds, frames / orbit / seeds);
        }
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
}
