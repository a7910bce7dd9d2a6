// The noise family of kernels/common/noise.clh against the plain C++ reference of
// tests/reference/noise_ref.hpp: the reference itself against Perlin's published value, the device
// table word by word, the device functions (scalar, and the vector functions at 4, 8 and 16 lanes
// with the target's hardware gathers and the portable path) at random points and along rows of
// lattice cells, Generate's noise
// procedures at voxel centres, bias and gain properties, scene files, and the parameter errors.
#include <cmath>
#include <limits>

#include "host/core/cl.hpp"
#include "tests/reference/noise_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"
#include "volart/scene.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// Device noise against the double reference at the same float points: the kernel works in float
// (fade and three levels of lerps of corner values |grad| <= 2, each step rounding by about 1e-7),
// so 2e-6 absolute, about 16 ulp of the corner values. Measured maximum errors are near 1e-7.
constexpr test::Tolerance kNoiseTol{2e-6, 0.0};

// A test program: the embedded text of model/procedural (which includes common/noise.clh) and
// kernels that call the noise functions directly, as any kernel including the header would.
constexpr const char* kTestKernels = R"CL(
__kernel void copy_noise_table(__global uint* out) {
    const int i = get_global_id(0);
    if (i < 512) out[i] = volart_noise_table[i];
}
// Per point p: noise, fbm and turbulence with the octave parameters of point i (x octaves,
// y lacunarity, z gain).
__kernel void scalar_noise(__global const float4* points, __global const float4* params,
                           __global float* out, int n) {
    const int i = get_global_id(0);
    if (i >= n) return;
    const float3 p = points[i].xyz;
    const float4 q = params[i];
    out[3 * i] = improved_noise(p);
    out[3 * i + 1] = fbm_noise(p, (int)q.x, q.y, q.z);
    out[3 * i + 2] = turbulence_noise(p, (int)q.x, q.y, q.z);
}
// The same with the vector functions, LANES points per work-item sharing the parameters of the
// first.
__kernel void vector_noise(__global const float* xs, __global const float* ys,
                           __global const float* zs, __global const float4* params,
                           __global float* out, int groups) {
    const int g = get_global_id(0);
    if (g >= groups) return;
    const pkf x = PK_VLOAD(g, xs), y = PK_VLOAD(g, ys), z = PK_VLOAD(g, zs);
    const float4 q = params[LANES * g];
    PK_VSTORE(improved_noise_pk(x, y, z), 3 * g, out);
    PK_VSTORE(fbm_noise_pk(x, y, z, (int)q.x, q.y, q.z), 3 * g + 1, out);
    PK_VSTORE(turbulence_noise_pk(x, y, z, (int)q.x, q.y, q.z), 3 * g + 2, out);
}
__kernel void bias_gain(__global const float2* bt, __global float* out, int n) {
    const int i = get_global_id(0);
    if (i >= n) return;
    out[2 * i] = perlin_bias(bt[i].x, bt[i].y);
    out[2 * i + 1] = perlin_gain(bt[i].x, bt[i].y);
}
)CL";

// Builds the test program at `lanes` (4, 8 or 16; PoCL caches the binary); `portable` forces the
// portable vector path (common/packet.clh's lane-by-lane gathers).
class NoiseProgram {
  public:
    explicit NoiseProgram(int lanes = 16, bool portable = false) : ctx_(test::TestContext()) {
        const auto source = detail::EmbeddedKernelSource("model/procedural");
        REQUIRE_FALSE(source.empty());
        auto& impl = ctx_.impl();
        program_ = cl::Program(impl.context, std::string(source) + kTestKernels);
        // -w as Context's builds: PoCL on AVX2 warns of every float16 argument (-Wpsabi), and
        // printed "119 warnings generated." into the test's output.
        const std::string options =
            "-cl-std=CL1.2 -w -DPROCEDURE=procedure_noise -DLANES=" + std::to_string(lanes) +
            (portable ? " -DVOLART_PORTABLE_PACKETS" : "");
        try {
            program_.build({impl.device}, options.c_str());
        } catch (const cl::Error&) {
            FAIL(program_.getBuildInfo<CL_PROGRAM_BUILD_LOG>(impl.device));
        }
    }

    // Runs kernel `name` over `global` work-items with buffer and plain arguments.
    template <class... A>
    void Run(const char* name, std::size_t global, const A&... args) {
        cl::Kernel k(program_, name);
        cl_uint i = 0;
        (Set(k, i++, args), ...);
        ctx_.impl().queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global));
    }

    Context& ctx() { return ctx_; }

  private:
    static void Set(cl::Kernel& k, cl_uint i, const Buffer& b) { k.setArg(i, b.impl()->buffer); }
    static void Set(cl::Kernel& k, cl_uint i, int v) { k.setArg(i, cl_int(v)); }

    Context& ctx_;
    cl::Program program_;
};

template <class T>
Buffer Up(Context& ctx, const std::vector<T>& v) {
    return ctx.Upload(v.data(), v.size() * sizeof(T));
}

std::vector<float> Down(Context& ctx, const Buffer& b, std::size_t n) {
    std::vector<float> out(n);
    ctx.Download(b, out.data(), n * sizeof(float));
    return out;
}

struct Octaves {
    int octaves = 1;
    float lacunarity = 2.0f;
    float gain = 0.5f;
};

// Random points: ordinary ones, some near lattice planes, negative and large coordinates.
std::vector<glm::vec3> RandomPoints(std::mt19937& rng, std::size_t n) {
    std::uniform_real_distribution<float> wide(-300.0f, 300.0f), near(-1e-3f, 1e-3f),
        large(-1e5f, 1e5f);
    std::vector<glm::vec3> pts;
    for (std::size_t i = 0; i < n; ++i) {
        glm::vec3 p{wide(rng), wide(rng), wide(rng)};
        if (i % 5 == 1) p = glm::round(p) + glm::vec3(near(rng), near(rng), near(rng));
        if (i % 5 == 2) p = {large(rng), large(rng), large(rng)};
        pts.push_back(p);
    }
    return pts;
}

// Groups of 16 points along x as a row of a grid gives them (improved_noise_pk's scalar path for
// runs of cells): y and z in one lattice cell (their fractions differ), x increasing by a step
// that spans 1 to 5 cells a group, across the cells 255 and 0, and every fourth group with one
// point in the next y or z cell (the gathers again).
std::vector<glm::vec3> RowPoints(std::mt19937& rng, std::size_t groups) {
    std::uniform_real_distribution<float> frac(0.0f, 0.999f), step(0.01f, 0.3f), start(-3.0f, 3.0f);
    std::vector<glm::vec3> pts;
    for (std::size_t g = 0; g < groups; ++g) {
        const float y0 = float(int(rng() % 600) - 300), z0 = float(int(rng() % 600) - 300);
        const float x0 = (g % 3 == 0 ? 256.0f : g % 3 == 1 ? 0.0f : 100.0f) + start(rng);
        const float dx = step(rng);
        for (int k = 0; k < 16; ++k) {
            glm::vec3 p{x0 + float(k) * dx, y0 + frac(rng), z0 + frac(rng)};
            if (g % 4 == 3 && k == int(g % 16)) p[1 + int(g % 2)] += 1.0f;
            pts.push_back(p);
        }
    }
    return pts;
}

// A fixed table: lattice points (noise 0), negative coordinates, halves, 1000.5 and beyond, integer
// coordinates past 2^24 and 2^31 next to fractional ones (the cell index still counts there; Java's
// (int) saturates), and non-finite points (NaN).
const float kInf = std::numeric_limits<float>::infinity();
const float kNan = std::numeric_limits<float>::quiet_NaN();
const std::vector<glm::vec3> kTablePoints = {
    {3.14f, 42.0f, 7.0f},
    {-4.2f, 10.0f, 6.0f},
    {0, 0, 0},
    {1, 2, 3},
    {-5, 7, -9},
    {255, 256, 1000},
    {0.5f, 0.5f, 0.5f},
    {-0.5f, -0.5f, -0.5f},
    {-3.75f, 2.125f, -0.0625f},
    {1000.5f, -1000.5f, 7.25f},
    {1000.5f, 1000.5f, 1000.5f},
    {-12345.678f, 0.001f, 99.99f},
    {65536.25f, -65536.75f, 3.5f},
    {0.999999f, 1.000001f, -0.999999f},
    {1e-20f, -1e-20f, 0.0f},
    {3.0e7f, 0.5f, 0.25f},
    {0.75f, -3.1e7f, 0.5f},
    {5.0e9f, 0.5f, 0.5f},
    {0.25f, 0.5f, -5.0e9f},
    {kInf, 0.5f, 0.5f},
    {0.5f, kNan, 0.5f},
};

}  // namespace

TEST_CASE("the reference is Perlin's ImprovedNoise", "[kernel]") {
    // The value Perlin's Java reference prints at (3.14, 42, 7), and a second one quoted by
    // independent ports (-4.2, 10, 6).
    CHECK(std::abs(ref::Noise(3.14, 42, 7) - 0.13691995878400012) <= 1e-15);
    CHECK(std::abs(ref::Noise(-4.2, 10, 6) - 0.14208000000000043) <= 1e-15);
    // Zero at every lattice point; period 256 on every axis (dyadic points: exact arithmetic).
    for (glm::dvec3 p : {glm::dvec3(0, 0, 0), glm::dvec3(1, 2, 3), glm::dvec3(-5, 7, -9),
                         glm::dvec3(255, 256, 1000), glm::dvec3(-1000, 0, 77)})
        CHECK(ref::Noise(p.x, p.y, p.z) == 0.0);
    for (glm::dvec3 p : {glm::dvec3(0.5, 0.25, 0.75), glm::dvec3(-3.375, 2.125, 9.5),
                         glm::dvec3(1000.5, -7.25, 3.0625)}) {
        const double v = ref::Noise(p.x, p.y, p.z);
        CHECK(ref::Noise(p.x + 256, p.y, p.z) == v);
        CHECK(ref::Noise(p.x, p.y - 512, p.z) == v);
        CHECK(ref::Noise(p.x, p.y, p.z + 768) == v);
    }
    // The permutation is one.
    std::vector<int> seen(256, 0);
    for (int v : ref::ImprovedNoise::kPermutation) ++seen.at(std::size_t(v));
    CHECK(std::count(seen.begin(), seen.end(), 1) == 256);
    // Its values stay within the known bound of 3D improved noise, about 1.0364.
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> u(-500, 500);
    for (int i = 0; i < 10000; ++i) CHECK(std::abs(ref::Noise(u(rng), u(rng), u(rng))) <= 1.0364);
}

TEST_CASE("the device noise table packs Perlin's permutation and gradients", "[kernel]") {
    NoiseProgram prog;
    Buffer out = prog.ctx().Allocate(512 * sizeof(cl_uint));
    prog.Run("copy_noise_table", 512, out);
    std::vector<cl_uint> w(512);
    prog.ctx().Download(out, w.data(), w.size() * sizeof(cl_uint));
    const auto p = [](int i) { return ref::ImprovedNoise::kPermutation[i & 255]; };
    const auto field = [](cl_uint word, int top) { return int(cl_int(word << (31 - top)) >> 30); };
    for (int i = 0; i < 512; ++i) {
        INFO("word " << i);
        CHECK(int(w[i] & 255u) == p(i));
        CHECK(int((w[i] >> 8) & 255u) == p(i + 1));
        CHECK(((w[i] >> 16) & 15u) == 0u);
        for (int c = 0; c < 2; ++c) {
            const int h = p(i + c), top = c == 0 ? 31 : 25;  // fields x, y, z from bit `top` down
            CHECK(field(w[i], top) == int(ref::ImprovedNoise::Grad(h, 1, 0, 0)));
            CHECK(field(w[i], top - 2) == int(ref::ImprovedNoise::Grad(h, 0, 1, 0)));
            CHECK(field(w[i], top - 4) == int(ref::ImprovedNoise::Grad(h, 0, 0, 1)));
        }
    }
}

TEST_CASE("device noise functions match the reference at random points", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::vector<glm::vec3> pts = kTablePoints;
    for (const auto& p : RandomPoints(rng, 16 * 64 - kTablePoints.size())) pts.push_back(p);
    for (const auto& p : RowPoints(rng, 48)) pts.push_back(p);
    const std::size_t n = pts.size();
    REQUIRE(n % 16 == 0);
    // Octave parameters: random per group of 16 points (the vector kernel's work-items share
    // them).
    std::vector<Octaves> oct(n);
    std::uniform_real_distribution<float> lac(1.5f, 3.0f), gain(0.2f, 0.9f);
    for (std::size_t g = 0; g < n / 16; ++g) {
        const Octaves o{1 + int(rng() % 10), lac(rng), gain(rng)};
        for (std::size_t k = 0; k < 16; ++k) oct[16 * g + k] = o;
    }
    std::vector<double> noise, fbm, turb;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 p = pts[i];
        noise.push_back(ref::Noise(p.x, p.y, p.z));
        fbm.push_back(ref::Fbm(p.x, p.y, p.z, oct[i].octaves, oct[i].lacunarity, oct[i].gain));
        turb.push_back(
            ref::Turbulence(p.x, p.y, p.z, oct[i].octaves, oct[i].lacunarity, oct[i].gain));
    }
    // The sums: up to 10 octaves of noise each within 2e-6, amplitudes below 1.
    const test::Tolerance sum_tol{1e-5, 0.0};

    std::vector<glm::vec4> points4, params4;
    std::vector<float> xs, ys, zs;
    for (std::size_t i = 0; i < n; ++i) {
        points4.push_back(glm::vec4(pts[i], 0));
        params4.push_back({float(oct[i].octaves), oct[i].lacunarity, oct[i].gain, 0});
        xs.push_back(pts[i].x);
        ys.push_back(pts[i].y);
        zs.push_back(pts[i].z);
    }
    std::vector<float> scalar_noise;
    for (const auto& [lanes, portable] :
         {std::pair{16, false}, {16, true}, {8, false}, {8, true}, {4, false}}) {
        NoiseProgram prog(lanes, portable);
        Context& ctx = prog.ctx();
        Buffer bp = Up(ctx, points4), bq = Up(ctx, params4);
        Buffer bx = Up(ctx, xs), by = Up(ctx, ys), bz = Up(ctx, zs);
        Buffer out = ctx.Allocate(3 * n * sizeof(float));
        const std::size_t w = std::size_t(lanes);
        const auto split = [n, w](const std::vector<float>& v, int which, bool interleaved) {
            std::vector<float> r;
            for (std::size_t i = 0; i < n; ++i)
                r.push_back(interleaved ? v[3 * i + which] : v[(3 * (i / w) + which) * w + i % w]);
            return r;
        };
        if (scalar_noise.empty()) {
            prog.Run("scalar_noise", n, bp, bq, out, int(n));
            const auto v = Down(ctx, out, 3 * n);
            INFO("scalar functions");
            scalar_noise = split(v, 0, true);
            VOLART_CHECK_CLOSE(scalar_noise, noise, kNoiseTol);
            VOLART_CHECK_CLOSE(split(v, 1, true), fbm, sum_tol);
            VOLART_CHECK_CLOSE(split(v, 2, true), turb, sum_tol);
        }
        prog.Run("vector_noise", n / w, bx, by, bz, bq, out, int(n / w));
        const auto v = Down(ctx, out, 3 * n);
        INFO("vector functions at " << lanes << " lanes" << (portable ? ", portable path" : ""));
        VOLART_CHECK_CLOSE(split(v, 0, false), noise, kNoiseTol);
        VOLART_CHECK_CLOSE(split(v, 1, false), fbm, sum_tol);
        VOLART_CHECK_CLOSE(split(v, 2, false), turb, sum_tol);
        // The same float operations in the same order: identical to the scalar function.
        VOLART_CHECK_CLOSE(split(v, 0, false), scalar_noise, test::Tolerance{});
    }
}

TEST_CASE("octave sums of one octave are the noise and of no octaves 0", "[kernel]") {
    NoiseProgram prog;
    Context& ctx = prog.ctx();
    VOLART_SEEDED_RNG(rng);
    const auto pts = RandomPoints(rng, 64);
    std::vector<glm::vec4> points4, params4;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        points4.push_back(glm::vec4(pts[i], 0));
        // 1 octave, then the documented results for 0 and -3 octaves: the empty sum.
        params4.push_back({i % 3 == 0 ? 1.0f : i % 3 == 1 ? 0.0f : -3.0f, 2.0f, 0.5f, 0});
    }
    Buffer bp = Up(ctx, points4), bq = Up(ctx, params4);
    Buffer out = ctx.Allocate(3 * pts.size() * sizeof(float));
    prog.Run("scalar_noise", pts.size(), bp, bq, out, int(pts.size()));
    const auto v = Down(ctx, out, 3 * pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        INFO("point " << i);
        if (i % 3 == 0) {
            CHECK(v[3 * i + 1] == v[3 * i]);
            CHECK(v[3 * i + 2] == std::abs(v[3 * i]));
        } else {
            CHECK(v[3 * i + 1] == 0.0f);
            CHECK(v[3 * i + 2] == 0.0f);
        }
    }
}

TEST_CASE("bias and gain match the reference and keep their defining properties", "[kernel]") {
    NoiseProgram prog;
    Context& ctx = prog.ctx();
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), param(0.02f, 0.98f);
    std::vector<glm::vec2> bt;
    for (int i = 0; i < 2000; ++i) bt.push_back({param(rng), unit(rng)});
    // Properties: t = 0.5, then one monotone sweep of t for a few parameters.
    const std::vector<float> params = {0.05f, 0.3f, 0.5f, 0.7f, 0.95f};
    const std::size_t half_at = bt.size();
    for (float b : params) bt.push_back({b, 0.5f});
    const std::size_t sweep_at = bt.size();
    constexpr int kSweep = 1001;
    for (float b : params)
        for (int k = 0; k < kSweep; ++k) bt.push_back({b, float(k) / (kSweep - 1)});
    // Edges: t outside [0, 1] is clamped, b = 0 and b = 1 are the limits, b outside [0, 1] is NaN.
    const std::size_t edges_at = bt.size();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<glm::vec2> edges = {{0.3f, 0.0f},  {0.3f, 1.0f}, {0.3f, -2.0f}, {0.3f, 5.0f},
                                          {0.0f, 0.5f},  {1.0f, 0.5f}, {0.0f, 1.0f},  {1.0f, 0.0f},
                                          {-0.1f, 0.5f}, {1.5f, 0.5f}, {nan, 0.5f},   {0.3f, nan}};
    for (auto e : edges) bt.push_back(e);

    Buffer in = Up(ctx, bt);
    Buffer out = ctx.Allocate(2 * bt.size() * sizeof(float));
    prog.Run("bias_gain", bt.size(), in, out, int(bt.size()));
    const auto v = Down(ctx, out, 2 * bt.size());
    std::vector<float> bias, gain;
    std::vector<double> bias_ref, gain_ref;
    for (std::size_t i = 0; i < bt.size(); ++i) {
        bias.push_back(v[2 * i]);
        gain.push_back(v[2 * i + 1]);
        bias_ref.push_back(ref::Bias(bt[i].x, bt[i].y));
        gain_ref.push_back(ref::Gain(bt[i].x, bt[i].y));
    }
    // OpenCL's pow is good to 16 ulp and log2 to 3 ulp, which the exponent multiplies: 2e-5
    // relative.
    const test::Tolerance tol{1e-6, 2e-5};
    VOLART_CHECK_CLOSE(bias, bias_ref, tol);
    VOLART_CHECK_CLOSE(gain, gain_ref, tol);
    for (std::size_t i = 0; i < params.size(); ++i) {
        INFO("parameter " << params[i]);
        CHECK(std::abs(bias[half_at + i] - params[i]) <= 2e-6f);  // bias(b, 0.5) = b
        CHECK(gain[half_at + i] == 0.5f);                         // gain(g, 0.5) = 0.5
        for (int k = 1; k < kSweep; ++k) {
            const std::size_t j = sweep_at + i * kSweep + k;
            CHECK(bias[j] >= bias[j - 1]);
            CHECK(gain[j] >= gain[j - 1]);
        }
        CHECK(bias[sweep_at + i * kSweep] == 0.0f);
        CHECK(bias[sweep_at + i * kSweep + kSweep - 1] == 1.0f);
    }
    const float* e = bias.data() + edges_at;
    CHECK(e[0] == 0.0f);
    CHECK(e[1] == 1.0f);
    CHECK(e[2] == 0.0f);
    CHECK(e[3] == 1.0f);
    CHECK(e[4] == 0.0f);  // b = 0: t^inf
    CHECK(e[5] == 1.0f);  // b = 1: t^0
    CHECK(e[6] == 1.0f);
    CHECK(e[7] == 0.0f);
    for (int k = 8; k < 12; ++k) CHECK(std::isnan(e[k]));
    CHECK(std::isnan(gain[edges_at + 8]));
    CHECK(std::isnan(gain[edges_at + 9]));
}

namespace {

// Voxel centres at exactly representable points: origin a multiple of 1/64, spacing k/64.
VolumeGeometry DyadicGeometry(std::mt19937& rng, glm::ivec3 size, int range, int max_k = 96) {
    VolumeGeometry g;
    g.size = size;
    for (int a = 0; a < 3; ++a) {
        g.origin[a] = float(int(rng() % (128 * range)) - 64 * range) / 64.0f;
        g.spacing[a] = float(1 + rng() % unsigned(max_k)) / 64.0f;
    }
    return g;
}

std::vector<glm::vec3> Centres(const VolumeGeometry& g, float frequency, glm::vec3 offset) {
    std::vector<glm::vec3> c;
    for (int z = 0; z < g.size.z; ++z)
        for (int y = 0; y < g.size.y; ++y)
            for (int x = 0; x < g.size.x; ++x)
                c.push_back((g.origin + glm::vec3(x, y, z) * g.spacing) * frequency + offset);
    return c;
}

}  // namespace

TEST_CASE("Generate's noise procedures match the reference at the voxel centres", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> lac(1.5f, 2.5f), gain(0.3f, 0.8f);
    // The last grid has voxels of at most 1/8 unit at frequencies up to 1: rows of 16 voxels
    // within one to three lattice cells (improved_noise_pk's runs of cells), and beyond for fBm.
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(19, 7, 11), glm::ivec3(40, 33, 20),
                            glm::ivec3(16, 2, 3), glm::ivec3(67, 5, 4)}) {
        const bool fine = size.x == 67;
        const VolumeGeometry g = DyadicGeometry(rng, size, 200, fine ? 8 : 96);
        Procedure noise;
        noise.kind = Procedure::Kind::kNoise;
        // Powers of two and offsets in 1/8: the scaled points stay exact.
        noise.frequency = std::ldexp(1.0f, fine ? -int(rng() % 3) : int(rng() % 5) - 2);
        noise.offset = glm::vec3(int(rng() % 64), -int(rng() % 64), int(rng() % 8)) / 8.0f;
        Procedure fbm = noise, turb = noise;
        fbm.kind = Procedure::Kind::kFbm;
        turb.kind = Procedure::Kind::kTurbulence;
        for (Procedure* p : {&fbm, &turb}) {
            p->octaves = 1 + int(rng() % Procedure::kMaxOctaves);
            p->lacunarity = lac(rng);
            p->gain = gain(rng);
        }
        const auto q = Centres(g, noise.frequency, noise.offset);
        for (const Procedure* p : {&noise, &fbm, &turb}) {
            Volume v(test::TestContext(), g);
            Generate(v, *p, "field");
            std::vector<double> want;
            for (const auto& c : q) {
                want.push_back(
                    p == &noise ? ref::Noise(c.x, c.y, c.z)
                    : p == &fbm
                        ? ref::Fbm(c.x, c.y, c.z, p->octaves, p->lacunarity, p->gain)
                        : ref::Turbulence(c.x, c.y, c.z, p->octaves, p->lacunarity, p->gain));
            }
            INFO("procedure " << int(p->kind) << ", size " << size.x << "x" << size.y << "x"
                              << size.z << ", octaves " << p->octaves);
            // Up to 16 octaves each within 2e-6, amplitudes below 1 and summing to at most 5.
            const test::Tolerance tol = p == &noise ? kNoiseTol : test::Tolerance{1e-5, 0.0};
            VOLART_CHECK_CLOSE(v.Download("field"), want, tol);
        }
    }
}

TEST_CASE("Generate noise: the pattern has period 256 and offset shifts it", "[kernel]") {
    VolumeGeometry g;
    g.size = {37, 5, 4};
    g.spacing = {0.125f, 0.25f, 0.5f};
    g.origin = {-2.0f, 3.0f, 1.5f};
    Procedure p;
    p.kind = Procedure::Kind::kNoise;
    Volume a(test::TestContext(), g), b(test::TestContext(), g), c(test::TestContext(), g);
    Generate(a, p);
    p.offset = {256.0f, -512.0f, 768.0f};
    Generate(b, p);
    VOLART_CHECK_CLOSE(b.Download("geo"), a.Download("geo"), test::Tolerance{});
    // An offset of (1, 0, 0) equals moving the grid by one unit.
    p.offset = {1.0f, 0.0f, 0.0f};
    Generate(c, p);
    VolumeGeometry moved = g;
    moved.origin.x += 1.0f;
    Volume d(test::TestContext(), moved);
    p.offset = {0.0f, 0.0f, 0.0f};
    Generate(d, p);
    VOLART_CHECK_CLOSE(c.Download("geo"), d.Download("geo"), test::Tolerance{});
}

TEST_CASE("noise procedures reject bad octaves and scales", "[error]") {
    Volume v(test::TestContext(), VolumeGeometry{});
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (auto kind : {Procedure::Kind::kFbm, Procedure::Kind::kTurbulence}) {
        Procedure p;
        p.kind = kind;
        for (int octaves : {0, -1, 17, 1000}) {
            p.octaves = octaves;
            CHECK_THROWS_WITH(Generate(v, p), Contains("octaves must be 1 to 16") &&
                                                  Contains("got " + std::to_string(octaves)));
        }
        p.octaves = 16;
        CHECK_NOTHROW(Generate(v, p));
        for (float bad : {0.0f, -1.0f, nan, inf}) {
            Procedure q = p;
            q.gain = bad;
            CHECK_THROWS_AS(Generate(v, q), InvalidArgument);
            CHECK_THROWS_WITH(Generate(v, q), Contains("gain must be finite and > 0"));
            q = p;
            q.lacunarity = bad;
            CHECK_THROWS_WITH(Generate(v, q), Contains("lacunarity must be finite and > 0"));
            q = p;
            q.frequency = bad;
            CHECK_THROWS_WITH(Generate(v, q), Contains("frequency must be finite and > 0"));
        }
        p.offset = {0.0f, nan, 0.0f};
        CHECK_THROWS_WITH(Generate(v, p), Contains("offset must be finite"));
    }
    Procedure noise;
    noise.kind = Procedure::Kind::kNoise;
    noise.frequency = 0.0f;
    CHECK_THROWS_WITH(Generate(v, noise), Contains("noise procedure: frequency"));
    // Plain noise has no octaves: they are not looked at.
    noise.frequency = 1.0f;
    noise.octaves = 0;
    CHECK_NOTHROW(Generate(v, noise));
}

namespace {

std::string NoiseScene(const std::string& volume) {
    return R"({ "volumes": { "cloud": )" + volume + R"( },
  "objects": { "o": { "volume": "cloud" } },
  "render": { "object": "o", "mode": "iso", "iso": 0, "width": 8, "height": 8 } })";
}

}  // namespace

TEST_CASE("scene files describe the noise procedures", "[kernel]") {
    const Scene s = ParseScene(
        NoiseScene(R"({ "procedure": "fbm", "size": [8, 8, 8], "frequency": 3, "offset": [1, 2, 3],
                        "octaves": 6, "lacunarity": 2.5, "gain": 0.4 })"),
        "/scenes", "n.json");
    const Procedure& p = *s.volumes.at("cloud").procedure;
    CHECK(p.kind == Procedure::Kind::kFbm);
    CHECK(p.frequency == 3.0f);
    CHECK(p.offset == glm::vec3(1, 2, 3));
    CHECK(p.octaves == 6);
    CHECK(p.lacunarity == 2.5f);
    CHECK(p.gain == 0.4f);
    const Scene t = ParseScene(NoiseScene(R"({ "procedure": "turbulence", "size": [4, 4, 4] })"),
                               "/scenes", "n.json");
    const Procedure& d = *t.volumes.at("cloud").procedure;
    CHECK(d.kind == Procedure::Kind::kTurbulence);
    CHECK(d.octaves == 4);
    CHECK(d.lacunarity == 2.0f);
    CHECK(d.gain == 0.5f);
    CHECK(d.frequency == 1.0f);
    const Scene n = ParseScene(NoiseScene(R"({ "procedure": "noise", "size": [4, 4, 4] })"),
                               "/scenes", "n.json");
    CHECK(n.volumes.at("cloud").procedure->kind == Procedure::Kind::kNoise);
}

TEST_CASE("bad noise procedures in scene files name the key path", "[error]") {
    const auto error = [](const std::string& volume, const std::string& message) {
        INFO(volume);
        CHECK_THROWS_WITH(ParseScene(NoiseScene(volume), "/scenes", "n.json"),
                          Contains("n.json: ") && Contains(message));
    };
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "octaves": 0 })",
          "volumes.cloud.octaves: expected an integer in [1, 16]");
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "octaves": -1 })",
          "volumes.cloud.octaves: expected an integer in [1, 16]");
    error(R"({ "procedure": "turbulence", "size": [4, 4, 4], "octaves": 17 })",
          "volumes.cloud.octaves: expected an integer in [1, 16]");
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "octaves": 2.5 })",
          "volumes.cloud.octaves: expected an integer");
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "gain": 0 })",
          "volumes.cloud.gain: expected a number in");
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "lacunarity": -2 })",
          "volumes.cloud.lacunarity: expected a number in");
    error(R"({ "procedure": "noise", "size": [4, 4, 4], "frequency": 0 })",
          "volumes.cloud.frequency: expected a number in");
    error(R"({ "procedure": "noise", "size": [4, 4, 4], "offset": [1, 2] })",
          "volumes.cloud.offset: expected 3 numbers");
    error(R"({ "procedure": "noise", "size": [4, 4, 4], "octaves": 3 })",
          "volumes.cloud.octaves: unknown key");
    error(R"({ "procedure": "fbm", "size": [4, 4, 4], "center": [0, 0, 0] })",
          "volumes.cloud.center: unknown key");
    error(R"({ "procedure": "perlin", "size": [4, 4, 4] })", "noise, fbm, turbulence");
}
