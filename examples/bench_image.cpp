// Image-pass benchmark on one device: each pass of include/volart/image_passes.hpp over a
// size x size image (1024 by default) against a plain copy of the colour buffer (one float4 read
// and written per pixel, the bandwidth reference), alternated so that the ratios compare the same
// stretches of time, each timed run from the same colour. Prints one parsable line per pass:
//   bench=image pass=... size=WxH median_ms=... min_ms=... cpu_ms=... gb_per_s=... of_copy=...
//        of_copy_cpu=... iters=... device="..."
// gb_per_s counts the bytes the pass must move (its buffers read and written once); of_copy is its
// bandwidth over the copy's (1: as fast as a copy per byte).
// Then f_repaint on the CT head (--volume, at --render_size, 512 by default; 0 skips it): the
// buffers of examples/scenes/fig10_pen_and_ink.json rendered once, then interleaved, the shaded
// DVR render of bench_render, that bone iso-surface render, and fig10's image stage (depth
// curvature, pen-and-ink repaint, outline) and its repaint pass alone, as
//   bench=image pass=repaint_pen_and_ink size=... median_ms=... dvr_shaded_ms=... over_dvr=...
//        iso_render_ms=... stage_ms=... fig10_over_dvr=... device="..."
// over_dvr is the repaint pass's time over DVR's (issue 12 asks under 2); fig10_over_dvr the whole
// figure's, its iso render and image stage. The stipple style of ct_head_stipple.json likewise.
// Usage: bench_image [--size N] [--iters N] [--warmup N] [--device SELECTOR] [--volume FILE]
//                    [--render_size N]
#include <cstdio>
#include <random>

#include "examples/bench_common.hpp"
#include "examples/bench_ct_head.hpp"
#include "host/core/cl.hpp"
#include "volart/image_passes.hpp"

using namespace volart;

namespace {

const char* const kCopyKernel = R"CL(
__kernel void copy(__global const float4* in, __global float4* out, int n) {
    const int i = get_global_id(0);
    if (i < n) out[i] = in[i];
}
)CL";

}  // namespace

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const int size = flags.Int("size", 1024);
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    const std::string volume_path = flags.Get("volume", VOLART_DEFAULT_CT);
    const int render_size = flags.Int("render_size", 512);
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    if (size < 2) throw std::invalid_argument("--size must be at least 2");
    bench::PrintHeader(ctx);

    // An image like a render's: random colour and shade; depth in layers 97 pixels wide, with
    // normals turning slowly across the image and one id per layer, so that the outline finds
    // lines only at the layers' edges (with random normals every pixel is a crease, and its
    // search stops at the first neighbour: a flattering case).
    ImageBuffers img(ctx, size, size);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const std::size_t pixels = std::size_t(size) * size;
    for (BufferKind k : {BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                         BufferKind::kShade, BufferKind::kId}) {
        const int channels = BufferChannels(k);
        std::vector<float> v(pixels * std::size_t(channels));
        for (std::size_t p = 0; p < pixels; ++p) {
            const float x = float(p % std::size_t(size)) / float(size);
            const float y = float(p / std::size_t(size)) / float(size);
            const float layer = float((p % std::size_t(size)) / 97 % 3);
            for (int c = 0; c < channels; ++c) {
                float& out = v[p * std::size_t(channels) + std::size_t(c)];
                if (k == BufferKind::kDepth)
                    out = 10.0f + layer;
                else if (k == BufferKind::kId)
                    out = 1.0f + layer;
                else if (k == BufferKind::kNormal)
                    out = c == 0 ? 0.3f * (x - 0.5f) : c == 1 ? 0.3f * (y - 0.5f) : 0.95f;
                else
                    out = u(rng);
            }
        }
        ctx.Write(img.Add(k), v.data(), v.size() * sizeof(float));
    }
    Buffer copy_out = ctx.Allocate(img.Get(BufferKind::kColor).bytes());

    auto& impl = ctx.impl();
    // Every timed run starts from this colour. The passes below change only the colour, in place:
    // run after run each would start from the earlier runs' results, which drift (composites
    // multiply the colours towards zero, adjust's contrast grows without bound), and sobel at 31
    // runs a pass took twice its time at 21 on what the passes before it had left.
    // (By the copy kernel: after clEnqueueCopyBuffer PoCL ran the next kernels on one thread.)
    const Buffer pristine_color = ctx.Allocate(img.Get(BufferKind::kColor).bytes());
    cl::Program program(impl.context, kCopyKernel);
    program.build({impl.device}, "-cl-std=CL1.2");
    const auto copy_kernel = [&](const Buffer& from, const Buffer& to) {
        cl::Kernel copy(program, "copy");
        copy.setArg(0, from.impl()->buffer);
        copy.setArg(1, to.impl()->buffer);
        copy.setArg(2, cl_int(pixels));
        return [&impl, &ctx, copy, pixels]() mutable {
            impl.queue.enqueueNDRangeKernel(copy, cl::NullRange,
                                            cl::NDRange((pixels + 63) / 64 * 64), cl::NDRange(64));
            ctx.Finish();
        };
    };
    copy_kernel(img.Get(BufferKind::kColor), pristine_color)();
    const auto run_copy = copy_kernel(img.Get(BufferKind::kColor), copy_out);
    const auto restore = copy_kernel(pristine_color, img.Get(BufferKind::kColor));

    struct Pass {
        const char* name;
        double bytes_per_pixel;  // what the pass must read and write
        std::function<void()> run;
    };
    Outline outline;
    outline.ids = true;
    const std::vector<Pass> passes = {
        {"outline", 4.0 * (1 + 3 + 1 + 4 + 4), [&] { ApplyOutline(img, outline); }},
        {"outline_width3", 4.0 * (1 + 3 + 1 + 4 + 4),
         [&] {
             Outline wide = outline;
             wide.width = 3;
             ApplyOutline(img, wide);
         }},
        {"blur_sigma2", 4.0 * 4 * 2 * 2,
         [&] {
             ApplyBlur(img, Blur{BufferKind::kColor, 2.0f});
         }},
        {"posterize", 4.0 * 4 * 2,
         [&] {
             ApplyPosterize(img, Posterize{BufferKind::kColor, 4});
         }},
        {"composite", 4.0 * (4 * 2 + 1), [&] { ApplyComposite(img, Composite{}); }},
        {"composite_over", 4.0 * (4 * 2 + 1),
         [&] { ApplyComposite(img, Composite{Composite::Mode::kOver}); }},
        {"sobel_color", 4.0 * (4 + 1), [&] { ApplySobel(img, Sobel{BufferKind::kColor}); }},
        {"adjust", 4.0 * 4 * 2,
         [&] {
             ApplyAdjust(img, Adjust{BufferKind::kColor, 0.1f, 1.2f, 0.8f, 1.1f});
         }},
        {"adjust_gamma1", 4.0 * 4 * 2,
         [&] {
             ApplyAdjust(img, Adjust{BufferKind::kColor, 0.1f, 1.2f, 0.8f, 1.0f});
         }},
        {"unsharp_sigma1.5", 4.0 * 4 * (2 * 2 + 3), [&] { ApplyUnsharp(img, Unsharp{}); }},
    };
    for (const Pass& p : passes) {
        const auto t = bench::MeasureInterleaved(warmup, iters,
                                                 {run_copy,
                                                  [&] {
                                                      p.run();
                                                      ctx.Finish();
                                                  }},
                                                 restore);
        const double copy_bytes = 32.0 * double(pixels), bytes = p.bytes_per_pixel * double(pixels);
        std::printf(
            "bench=image pass=%s size=%dx%d median_ms=%.3f min_ms=%.3f cpu_ms=%.2f "
            "gb_per_s=%.2f of_copy=%.2f of_copy_cpu=%.2f copy_ms=%.3f iters=%d device=\"%s\"\n",
            p.name, size, size, t[1].median_ms, t[1].min_ms, t[1].cpu_median_ms,
            bytes / (t[1].median_ms * 1e6),
            (bytes / t[1].median_ms) / (copy_bytes / t[0].median_ms),
            (bytes / t[1].cpu_median_ms) / (copy_bytes / t[0].cpu_median_ms), t[0].median_ms, iters,
            ctx.device().name.c_str());
    }
    if (render_size > 0) {
        bench::CtHead ct = bench::LoadCtHead(ctx, volume_path);
        const RenderSettings dvr = bench::ShadedDvr(ct, render_size, render_size);
        // fig10_pen_and_ink.json's render and image stage.
        RenderSettings iso = bench::BoneIso(ct, render_size, render_size);
        iso.buffers = {BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                       BufferKind::kShade, BufferKind::kMask,  BufferKind::kId};
        Repaint pen;
        pen.spacing = 3;
        pen.length = 24;
        pen.width = 0.9f;
        pen.darkness = 0.7f;
        pen.gamma = 1.3f;
        pen.max_jump = 0.02f;
        pen.seed = 10;
        Repaint stipple;
        stipple.style = Repaint::Style::kStipple;
        stipple.spacing = 2.2f;
        stipple.width = 1.6f;
        stipple.darkness = 0.9f;
        stipple.density = 2.2f;
        stipple.gamma = 1.6f;
        stipple.seed = 10;
        Outline outline;
        outline.depth_jump = 0.02f;
        outline.crease_angle = 180.0f;
        outline.ids = false;
        outline.color = {0.08f, 0.08f, 0.1f};
        ImageBuffers buffers = Render(ct.volume, nullptr, ct.camera, iso);
        for (const auto& [name, repaint] :
             {std::pair{"repaint_pen_and_ink", pen}, std::pair{"repaint_stipple", stipple}}) {
            const auto stage = [&, &repaint = repaint] {
                ApplyDepthCurvature(buffers, DepthCurvature{0.02f, 3});
                ApplyRepaint(buffers, repaint);
                ApplyOutline(buffers, outline);
            };
            const auto t =
                bench::MeasureInterleaved(warmup, iters,
                                          {[&] {
                                               Render(ct.volume, &ct.tf, ct.camera, dvr);
                                               ctx.Finish();
                                           },
                                           [&] {
                                               Render(ct.volume, nullptr, ct.camera, iso);
                                               ctx.Finish();
                                           },
                                           [&] {
                                               stage();
                                               ctx.Finish();
                                           },
                                           [&, &repaint = repaint] {
                                               ApplyRepaint(buffers, repaint);
                                               ctx.Finish();
                                           }});
            std::printf(
                "bench=image pass=%s size=%dx%d median_ms=%.2f min_ms=%.2f cpu_ms=%.1f "
                "dvr_shaded_ms=%.2f over_dvr=%.2f iso_render_ms=%.2f stage_ms=%.2f "
                "fig10_over_dvr=%.2f iters=%d device=\"%s\"\n",
                name, render_size, render_size, t[3].median_ms, t[3].min_ms, t[3].cpu_median_ms,
                t[0].median_ms, t[3].median_ms / t[0].median_ms, t[1].median_ms, t[2].median_ms,
                (t[1].median_ms + t[2].median_ms) / t[0].median_ms, iters,
                ctx.device().name.c_str());
        }
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_image: %s\n", e.what());
    return 1;
}
