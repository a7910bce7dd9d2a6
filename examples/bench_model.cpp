// Modelling-filter benchmark at size^3 float on one device: a plain copy kernel (the bandwidth
// reference, measured in the same run), f_scale, f_lookup and f_distort driven by stored,
// expression and procedure control volumes, MaterialiseCvg of the union of two volume objects and
// f_stroke. The expression is 0.75 + 0.25 sin(z / 7) cos(x / 11), whose z part every voxel of a
// row shares (computed once a row on axis-aligned grids), and expression_x the same in x alone.
// f_distort's offsets change along y and z (stored, expression) or along x too (stored_xyz).
// Each is first checked against a C++ reference at sampled voxels. Prints one parsable
// line per configuration (the stroke line gives voxels_per_s and the strokes accepted instead):
//   bench=model filter=NAME control=KIND size=S^3 bytes_per_voxel=B median_ms=... min_ms=...
//         cpu_ms=... gb_per_s=... of_copy=... of_copy_cpu=... vs_stored=... vs_stored_cpu=...
//         iters=... lanes=... device="..."
// bytes_per_voxel counts the float streams a voxel reads and writes once (a trilinear read of a
// grid counts as one stream); of_copy is the filter's bandwidth over the copy kernel's, vs_stored
// its time over the same filter driven by a stored control volume, from wall medians; the _cpu
// ratios use CPU-time medians, steadier when other jobs share the machine. The runs of a filter
// alternate with those of the copy kernel and of its stored-control run
// (bench::MeasureInterleaved), so each ratio compares the same stretches of time; the copy line is
// the scale group's. The copy line with control=vectors copies LANES floats a work-item (the
// filters' lanes, 4 at least): its of_copy is its bandwidth over the one-float copy's, so a
// filter's of_copy over it is the filter's bandwidth over a copy in vectors.
// The chain4 lines give a fused chain of four point-wise filters, and the same unfused, against
// its first filter alone (vs_one_filter), with the peak device memory of each.
// --lanes 1, 4, 8 or 16 overrides the filters' lanes (Context::set_filter_lanes; default: the
// device's).
// Usage: bench_model [--size N] [--iters N] [--warmup N] [--device SEL] [--lanes 1|4|8|16]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "examples/bench_common.hpp"
#include "host/core/cl.hpp"
#include "tests/reference/control_ref.hpp"
#include "tests/reference/cvg_ref.hpp"
#include "tests/reference/stroke_ref.hpp"
#include "volart/chain.hpp"
#include "volart/cvg.hpp"
#include "volart/filters.hpp"
#include "volart/stroke.hpp"

using namespace volart;

namespace {

// The bandwidth reference: one float read and one written per work-item, over the same 3D range
// and work-group shape as the filters.
const char* const kCopyKernel = R"CL(
__kernel void copy(__global const float* in, __global float* out, int4 size) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= size.x || y >= size.y || z >= size.z) return;
    const size_t i = x + (size_t)size.x * (y + (size_t)size.y * z);
    out[i] = in[i];
}
// The same LANES floats a work-item, as the filters' lanes read and write rows: the bandwidth a
// filter in lanes can reach (the one-float copy above is slower on CPU devices). The last
// work-item copies the floats after the last whole vector.
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
__kernel void copy_vectors(__global const float* in, __global float* out, int n) {
    const int i = get_global_id(0);
    if (i < n / LANES) CAT(vstore, LANES)(CAT(vload, LANES)(i, in), i, out);
    if (i == n / LANES)
        for (int k = i * LANES; k < n; ++k) out[k] = in[k];
}
)CL";

// Ratios from wall medians and, steadier on a shared machine, from CPU medians (_cpu); `stored`
// is the same filter driven by a stored control volume (zero: this is that one).
void Print(const char* filter, const char* control, int size, int bytes, const bench::Timing& t,
           const bench::Timing& copy, const bench::Timing& stored, int iters, const Context& ctx) {
    const double voxels = std::pow(double(size), 3);
    const double gbs = voxels * bytes / (t.median_ms * 1e6);
    const auto ratio = [](double a, double b) { return b > 0 ? a / b : 1.0; };
    std::printf(
        "bench=model filter=%s control=%s size=%d^3 bytes_per_voxel=%d median_ms=%.2f "
        "min_ms=%.2f cpu_ms=%.1f gb_per_s=%.2f of_copy=%.2f of_copy_cpu=%.2f vs_stored=%.2f "
        "vs_stored_cpu=%.2f iters=%d lanes=%d device=\"%s\"\n",
        filter, control, size, bytes, t.median_ms, t.min_ms, t.cpu_median_ms, gbs,
        ratio(bytes * copy.median_ms, 8 * t.median_ms),
        ratio(bytes * copy.cpu_median_ms, 8 * t.cpu_median_ms),
        ratio(t.median_ms, stored.median_ms), ratio(t.cpu_median_ms, stored.cpu_median_ms), iters,
        ctx.filter_lanes(), ctx.device().name.c_str());
}

// Largest difference between `got` and `want(at, world point, uvw)` at 300 sampled voxels.
template <class F>
double SampledError(const Volume& v, const std::vector<float>& got, F&& want) {
    std::mt19937 rng(11);
    const glm::ivec3 n = v.geometry().size;
    const glm::dmat4 i2w(v.IndexToWorld());
    double worst = 0;
    for (int s = 0; s < 300; ++s) {
        const std::size_t at = rng() % got.size();
        const glm::dvec3 idx(double(at % n.x), double(at / n.x % n.y), double(at / n.x / n.y));
        worst = std::max(
            worst, std::abs(double(got[at]) -
                            double(want(at, ref::Apply(i2w, idx), (idx + 0.5) / glm::dvec3(n)))));
    }
    return worst;
}

void Check(const char* what, double error, double tol) {
    if (!(error <= tol)) {
        throw std::runtime_error(std::string(what) + " differs from the reference by " +
                                 std::to_string(error));
    }
}

}  // namespace

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const int size = flags.Int("size", 256);
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    const int lanes = flags.Int("lanes", 0);
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    if (lanes) ctx.set_filter_lanes(lanes);
    if (size < 2) throw std::invalid_argument("--size must be at least 2");
    bench::PrintHeader(ctx);

    VolumeGeometry g;
    g.size = glm::ivec3(size);
    g.origin = -0.5f * glm::vec3(size - 1);
    Volume v(ctx, g);
    Procedure noise;
    noise.kind = Procedure::Kind::kFbm;
    noise.frequency = 4.0f / float(size);
    Generate(v, noise, "geo");  // X: smooth data in about [-1, 1]
    const std::vector<float> x = v.Download("geo");
    const ref::PlacedGrid xg{x, g.size, glm::dmat4(v.IndexToWorld())};

    // Control volumes of both arities, each as an expression and stored on the same grid.
    const std::string factor_text = "0.75 + 0.25 * sin(z / 7) * cos(x / 11)";
    const auto factor_expr = ControlVolume::Expressions(ctx, {Expression::Parse(factor_text)});
    // The same operations in x alone: no part of it is shared by a row of voxels.
    const std::string factor_x_text = "0.75 + 0.25 * sin(x / 7) * cos(x / 11)";
    const auto factor_x_expr = ControlVolume::Expressions(ctx, {Expression::Parse(factor_x_text)});
    const auto offset_list = Expression::ParseList({"3 * sin(y / 9)", "2 * cos(z / 13)", "0"});
    const auto offset_expr = ControlVolume::Expressions(ctx, offset_list);
    Materialise(v, factor_expr, {"factor"});
    Materialise(v, offset_expr, {"dx", "dy", "dz"});
    const auto factor_stored = ControlVolume::Stored(v, {"factor"});
    const auto offset_stored = ControlVolume::Stored(v, {"dx", "dy", "dz"});
    Procedure sphere;
    sphere.radius = 0.4f * float(size);
    const auto factor_procedure = ControlVolume::Procedures(ctx, {sphere});
    const DeviceTransferFunction table(
        ctx, TransferFunction({{-1, {0.1f, 0.2f, 0.9f}}, {0, {0.9f, 0.9f, 0.2f}}, {1, {1, 0, 0}}},
                              {{-1, 0}, {0.2f, 0.1f}, {1, 0.8f}}));
    v.AddChannel("out");
    ctx.Finish();

    // Copy kernel, through the context's OpenCL objects.
    auto& impl = ctx.impl();
    cl::Program copy_program(impl.context, kCopyKernel);
    const int vector_lanes = std::max(ctx.filter_lanes(), 4);  // 4 where filters take 1 (GPUs)
    copy_program.build({impl.device},
                       ("-cl-std=CL1.2 -DLANES=" + std::to_string(vector_lanes)).c_str());
    cl::Kernel copy(copy_program, "copy");
    copy.setArg(0, v.channel("geo").impl()->buffer);
    copy.setArg(1, v.channel("out").impl()->buffer);
    copy.setArg(2, detail::Int4(g.size));
    const std::size_t voxels = v.voxel_count();
    cl::Kernel copy_vectors(copy_program, "copy_vectors");
    copy_vectors.setArg(0, v.channel("geo").impl()->buffer);
    copy_vectors.setArg(1, v.channel("out").impl()->buffer);
    copy_vectors.setArg(2, cl_int(voxels));
    const auto pad = [](int n, int l) { return std::size_t((n + l - 1) / l * l); };
    const glm::ivec3 group = detail::Kernel::kRowGroup;
    const cl::NDRange global(pad(size, group.x), pad(size, group.y), pad(size, group.z)),
        local(group.x, group.y, group.z);
    const auto run_copy = [&] {
        impl.queue.enqueueNDRangeKernel(copy, cl::NullRange, global, local);
        ctx.Finish();
    };
    const std::size_t vector_items = (voxels / std::size_t(vector_lanes) + 1 + 255) / 256 * 256;
    const auto run_copy_vectors = [&] {
        impl.queue.enqueueNDRangeKernel(copy_vectors, cl::NullRange, cl::NDRange(vector_items),
                                        cl::NDRange(256));
        ctx.Finish();
    };
    ctx.Write(v.channel("out"), std::vector<float>(voxels, -1.0f).data(), voxels * sizeof(float));
    run_copy_vectors();
    Check("copy vectors", v.Download("out") == x ? 0.0 : 1.0, 0);
    run_copy();
    Check("copy",
          SampledError(v, v.Download("out"), [&](std::size_t at, auto, auto) { return x[at]; }), 0);
    const bench::Timing none{};

    // f_scale: reads X and C, writes X' (in place: X is restored by a copy before each check).
    const Expression factor_e = Expression::Parse(factor_text);
    const auto factor_ref = [&](glm::dvec3 p, glm::dvec3 uvw, bool*) {
        return glm::dvec4(factor_e.Evaluate(p, uvw), 0, 0, 0);
    };
    const Expression factor_x_e = Expression::Parse(factor_x_text);
    const auto factor_x_ref = [&](glm::dvec3 p, glm::dvec3 uvw, bool*) {
        return glm::dvec4(factor_x_e.Evaluate(p, uvw), 0, 0, 0);
    };
    const auto check_scale = [&](const ControlVolume& c, const char* name,
                                 const ref::ControlFn& want) {
        ctx.Write(v.channel("out"), x.data(), x.size() * sizeof(float));
        Scale(v, "out", c);
        Check(name,
              SampledError(v, v.Download("out"),
                           [&](std::size_t at, glm::dvec3 p, glm::dvec3 uvw) {
                               bool amb = false;
                               return x[at] * want(p, uvw, &amb).x;
                           }),
              1e-4);
    };
    check_scale(factor_stored, "scale stored", factor_ref);
    check_scale(factor_expr, "scale expression", factor_ref);
    check_scale(factor_x_expr, "scale expression_x", factor_x_ref);
    check_scale(factor_procedure, "scale procedure", [&](glm::dvec3 p, glm::dvec3, bool* a) {
        return glm::dvec4(ref::ProcedureAt(sphere, p, a), 0, 0, 0);
    });
    // In place: the copy restores X (untimed) before each run, so that every run scales the same
    // data (repeated products would drift towards denormal floats, slow on x86).
    const auto scale = [&](const ControlVolume& c) {
        return [&] {
            Scale(v, "out", c);
            ctx.Finish();
        };
    };
    const auto tsc =
        bench::MeasureInterleaved(warmup, iters,
                                  {run_copy, scale(factor_stored), scale(factor_expr),
                                   scale(factor_x_expr), scale(factor_procedure), run_copy_vectors},
                                  run_copy);
    Print("copy", "none", size, 8, tsc[0], tsc[0], none, iters, ctx);
    Print("copy", "vectors", size, 8, tsc[5], tsc[0], none, iters, ctx);
    Print("scale", "stored", size, 12, tsc[1], tsc[0], none, iters, ctx);
    Print("scale", "expression", size, 8, tsc[2], tsc[0], tsc[1], iters, ctx);
    Print("scale", "expression_x", size, 8, tsc[3], tsc[0], tsc[1], iters, ctx);
    Print("scale", "procedure", size, 8, tsc[4], tsc[0], tsc[1], iters, ctx);

    // f_lookup: reads the source, writes one channel (the table stays in cache).
    const auto lookup_source = ControlVolume::Stored(v, {"geo"});
    const auto lookup = [&](const ControlVolume& c) {
        return [&] {
            Lookup(v, c, table, {{"out", LookupComponent::kOpacity}});
            ctx.Finish();
        };
    };
    lookup(lookup_source)();
    Check("lookup",
          SampledError(
              v, v.Download("out"),
              [&](std::size_t at, auto, auto) { return table.function().Evaluate(x[at]).w; }),
          1e-4);
    const auto tl = bench::MeasureInterleaved(
        warmup, iters, {run_copy, lookup(lookup_source), lookup(factor_expr)});
    Print("lookup", "stored", size, 8, tl[1], tl[0], none, iters, ctx);
    Print("lookup", "expression", size, 4, tl[2], tl[0], tl[1], iters, ctx);

    // Chains of four point-wise filters (include/volart/chain.hpp), fused and unfused, against
    // the chains' first filter alone: "classify" looks up X (opacity) and scales it by a
    // procedure, an expression and a stored channel; "two_lookups" (Fig 4 style) is t = lookup
    // of X, t *= the procedure, t *= the expression, out = lookup of t, t temporary. Peak device
    // memory is the most the context's buffers held during a run (Context::memory_peak), every
    // channel here included.
    struct ChainCase {
        const char* name;
        const char* steps;
        std::function<void(FilterChain&)> add;
    };
    using LC = LookupComponent;
    const std::vector<ChainCase> chains = {
        {"classify", "lookup,scale(procedure),scale(expression),scale(stored)",
         [&](FilterChain& c) {
             c.Lookup(ChainControl::Own({"geo"}), table, {{"out", LC::kOpacity}})
                 .Scale("out", factor_procedure)
                 .Scale("out", factor_expr)
                 .Scale("out", factor_stored);
         }},
        {"two_lookups", "lookup,scale(procedure),scale(expression),lookup",
         [&](FilterChain& c) {
             c.Lookup(ChainControl::Own({"geo"}), table, {{"t", LC::kOpacity}})
                 .Scale("t", factor_procedure)
                 .Scale("t", factor_expr)
                 .Lookup(ChainControl::Own({"t"}), table, {{"out", LC::kOpacity}})
                 .Temporary("t");
         }},
    };
    const auto peak_of = [&](const std::function<void()>& work) {
        ctx.Finish();
        ctx.reset_memory_peak();
        work();
        return double(ctx.memory_peak()) / double(1 << 20);
    };
    for (const ChainCase& cc : chains) {
        const auto chain = [&](bool fuse) {
            return [&, fuse] {
                ctx.set_fuse_filters(fuse);
                FilterChain c(v);
                cc.add(c);
                c.Run();
                ctx.Finish();
            };
        };
        chain(false)();
        const std::vector<float> unfused = v.Download("out");
        chain(true)();
        const std::vector<float> fused = v.Download("out");
        Check(cc.name,
              SampledError(v, fused, [&](std::size_t at, auto, auto) { return unfused[at]; }),
              1e-6);
        const auto t = bench::MeasureInterleaved(
            warmup, iters, {run_copy, lookup(lookup_source), chain(true), chain(false)});
        const double peak_one = peak_of(lookup(lookup_source));
        const double peak[2] = {peak_of(chain(true)), peak_of(chain(false))};
        ctx.set_fuse_filters(true);
        for (int k = 0; k < 2; ++k) {
            const bench::Timing& c = t[2 + std::size_t(k)];
            std::printf(
                "bench=model filter=chain4 chain=%s steps=\"%s\" fused=%d size=%d^3 "
                "median_ms=%.2f min_ms=%.2f cpu_ms=%.1f one_filter_ms=%.2f vs_one_filter=%.2f "
                "vs_one_filter_cpu=%.2f peak_mb=%.0f one_filter_peak_mb=%.0f iters=%d lanes=%d "
                "device=\"%s\"\n",
                cc.name, cc.steps, k == 0, size, c.median_ms, c.min_ms, c.cpu_median_ms,
                t[1].median_ms, c.median_ms / t[1].median_ms, c.cpu_median_ms / t[1].cpu_median_ms,
                peak[k], peak_one, iters, ctx.filter_lanes(), ctx.device().name.c_str());
        }
    }

    // f_distort: reads X (trilinear) and a 3-component C, writes X'.
    const auto distort = [&](const ControlVolume& c) {
        return [&] {
            Distort(v, "geo", c, ControlVolume::Boundary::kClamp, "out");
            ctx.Finish();
        };
    };
    // The offset above changes along y and z only, so the cells a row of voxels reads follow one
    // another along x (lanes_trilinear's row loads); stored_xyz changes along x too, so that they
    // do not: each lane's cell is a gather.
    const auto offset_xyz_list =
        Expression::ParseList({"2 * sin(x / 9 + y / 13)", "2 * cos(z / 11 + x / 7)", "sin(y / 5)"});
    Materialise(v, ControlVolume::Expressions(ctx, offset_xyz_list),
                {"dx_xyz", "dy_xyz", "dz_xyz"});
    const auto offset_xyz_stored = ControlVolume::Stored(v, {"dx_xyz", "dy_xyz", "dz_xyz"});
    for (const auto& [c, list] :
         {std::pair{&offset_stored, &offset_list}, std::pair{&offset_expr, &offset_list},
          std::pair{&offset_xyz_stored, &offset_xyz_list}}) {
        distort (*c)();
        Check("distort",
              SampledError(v, v.Download("out"),
                           [&, list = list](std::size_t, glm::dvec3 p, glm::dvec3 uvw) {
                               const glm::dvec3 d((*list)[0].Evaluate(p, uvw),
                                                  (*list)[1].Evaluate(p, uvw),
                                                  (*list)[2].Evaluate(p, uvw));
                               bool amb = false;
                               return ref::SampleAt(xg, p + d, false, &amb);
                           }),
              1e-3);
    }
    const auto td = bench::MeasureInterleaved(
        warmup, iters,
        {run_copy, distort(offset_stored), distort(offset_expr), distort(offset_xyz_stored)});
    Print("distort", "stored", size, 20, td[1], td[0], none, iters, ctx);
    Print("distort", "expression", size, 8, td[2], td[0], td[1], iters, ctx);
    Print("distort", "stored_xyz", size, 20, td[3], td[0], td[1], iters, ctx);

    // CVG: the union of two volume objects with all five channels on the same grid, materialised
    // onto that grid; reads 2 x 5 channels (trilinear at voxel centres), writes 5.
    Volume a(ctx, g), b(ctx, g);
    const char* const kChannels[5] = {"geo", "opacity", "red", "green", "blue"};
    for (Volume* o : {&a, &b}) {
        for (int c = 0; c < 5; ++c) {
            Procedure field;
            field.kind = Procedure::Kind::kNoise;
            field.frequency = float(c + (o == &a ? 2 : 7)) / float(size);
            Generate(*o, field, kChannels[c]);
        }
    }
    std::vector<ref::CvgLeafData> leaves(2);
    for (int i = 0; i < 2; ++i) {
        const Volume& o = i ? b : a;
        leaves[i].size = g.size;
        leaves[i].world_to_index = glm::dmat4(o.WorldToIndex());
        leaves[i].geo = o.Download("geo");
        leaves[i].opacity = o.Download("opacity");
        leaves[i].red = o.Download("red");
        leaves[i].green = o.Download("green");
        leaves[i].blue = o.Download("blue");
    }
    const CvgTree tree =
        CvgTree::Apply(CvgOp::kUnion, CvgTree::Leaf(a, "a"), CvgTree::Leaf(b, "b"));
    {
        const Volume m = MaterialiseCvg(ctx, tree, g);
        const ref::CvgTerm want =
            ref::CvgApply(CvgOp::kUnion, ref::CvgLeaf(leaves[0]), ref::CvgLeaf(leaves[1]));
        // Ambiguous points (on a box face, near an opacity tie) compare with themselves.
        for (const char* c : {"opacity", "red"}) {
            const std::vector<float> got = m.Download(c);
            Check("cvg",
                  SampledError(m, got,
                               [&](std::size_t at, glm::dvec3 p, auto) {
                                   const ref::CvgValue w = want(p);
                                   return w.ambiguous   ? double(got[at])
                                          : c[0] == 'o' ? w.opacity
                                                        : w.rgb.x;
                               }),
                  1e-4);
        }
    }
    // Into an existing volume, as the copy kernel writes an existing buffer (a new one costs its
    // page faults first).
    Volume composite = MaterialiseCvg(ctx, tree, g);
    const auto tcvg = bench::MeasureInterleaved(warmup, iters, {run_copy, [&] {
                                                                    MaterialiseCvg(tree, composite);
                                                                    ctx.Finish();
                                                                }});
    Print("cvg", "union2", size, 15 * 4, tcvg[1], tcvg[0], none, iters, ctx);

    // f_stroke: spheres of radius 2 on a lattice of 4 voxels, half of them accepted, max blend.
    StrokeSettings strokes;
    strokes.radius = 2.0f;
    strokes.spacing = 4.0f;
    strokes.density = 0.5f;
    strokes.value = 1.5f;
    Stroke(v, "geo", strokes, "out");
    {
        const auto candidates = ref::StrokeCandidates(xg, v.WorldBounds(), strokes, nullptr);
        std::vector<bool> ambiguous;
        const std::vector<double> want = ref::StrokeScatter(xg, candidates, strokes, &ambiguous);
        const std::vector<float> got = v.Download("out");
        Check("stroke",
              SampledError(v, got,
                           [&](std::size_t at, auto, auto) {
                               return ambiguous[at] ? double(got[at]) : want[at];
                           }),
              1e-4);
    }
    const std::size_t accepted = CountStrokes(v, "geo", strokes);
    const bench::Timing ts = bench::Measure(warmup, iters, [&] {
        Stroke(v, "geo", strokes, "out");
        ctx.Finish();
    });
    std::printf(
        "bench=model filter=stroke control=none size=%d^3 strokes=%zu median_ms=%.2f min_ms=%.2f "
        "cpu_ms=%.1f voxels_per_s=%.3g iters=%d device=\"%s\"\n",
        size, accepted, ts.median_ms, ts.min_ms, ts.cpu_median_ms,
        std::pow(double(size), 3) / (ts.median_ms * 1e-3), iters, ctx.device().name.c_str());
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_model: %s\n", e.what());
    return 1;
}
