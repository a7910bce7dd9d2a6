// Noise benchmark: Generate with the improved-noise procedure (and fBm of 4 octaves) over a size^3
// grid, so it times the real pass (on CPU devices its kernel evaluates 16 voxels of a row per
// work-item, kernels/model/procedural.cl) including the store of every voxel. Each configuration is
// first checked against the C++ reference at sampled voxels. Prints one parsable line each:
//   bench=noise kind=improved|fbm octaves=N size=S^3 evals=... median_ms=... min_ms=... cpu_ms=...
//         mevals_per_s=... mvox_per_s=... iters=... device="..."
// where evals counts improved-noise evaluations (voxels times octaves).
// Usage: bench_noise [--size N] [--iters N] [--warmup N] [--configs improved,fbm] [--device SEL]
#include <cmath>
#include <cstdio>
#include <random>

#include "examples/bench_common.hpp"
#include "tests/reference/noise_ref.hpp"
#include "volart/model.hpp"

using namespace volart;

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const int size = flags.Int("size", 256);
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    const std::string configs = "," + flags.Get("configs", "improved,fbm") + ",";
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    if (size < 1) throw std::invalid_argument("--size must be at least 1");
    bench::PrintHeader(ctx);

    // 1/8 unit per voxel (32 lattice cells across the default grid), centred on the origin: the
    // voxel centres are exact floats, so the check below sees the device's own points.
    VolumeGeometry g;
    g.size = glm::ivec3(size);
    g.spacing = glm::vec3(0.125f);
    g.origin = -0.0625f * glm::vec3(size - 1);
    std::printf(
        "# grid: %d^3 voxels, spacing 0.125, origin %.6g (the voxel centres are the points)\n",
        size, g.origin.x);
    Volume volume(ctx, g);

    struct Config {
        const char* name;
        Procedure::Kind kind;
        int octaves;
    };
    const Config all[] = {{"improved", Procedure::Kind::kNoise, 1},
                          {"fbm", Procedure::Kind::kFbm, 4}};
    for (const Config& c : all) {
        if (configs.find("," + std::string(c.name) + ",") == std::string::npos) continue;
        Procedure p;
        p.kind = c.kind;
        p.octaves = c.octaves;

        // Check one launch against the reference at sampled voxels (float tolerance: 2e-6 per
        // octave, as tests/model/test_noise.cpp states).
        Generate(volume, p, "noise");
        const std::vector<float> got = volume.Download("noise");
        std::mt19937 rng(7);
        const double tol = 2e-6 * c.octaves + 1e-6;
        double max_error = 0;
        for (int s = 0; s < 200; ++s) {
            const std::size_t i = rng() % got.size();
            const int x = int(i % size), y = int(i / size % size), z = int(i / size / size);
            const glm::vec3 q = g.origin + glm::vec3(x, y, z) * g.spacing;
            const double want = c.kind == Procedure::Kind::kNoise
                                    ? ref::Noise(q.x, q.y, q.z)
                                    : ref::Fbm(q.x, q.y, q.z, p.octaves, p.lacunarity, p.gain);
            max_error = std::max(max_error, std::abs(got[i] - want));
        }
        if (!(max_error <= tol)) {
            std::fprintf(stderr, "bench_noise: %s differs from the reference by %.3g (> %.3g)\n",
                         c.name, max_error, tol);
            return 1;
        }

        const bench::Timing t = bench::Measure(warmup, iters, [&] {
            Generate(volume, p, "noise");
            ctx.Finish();
        });
        const double voxels = double(g.VoxelCount()), evals = voxels * c.octaves;
        std::printf(
            "bench=noise kind=%s octaves=%d size=%d^3 evals=%.0f median_ms=%.2f "
            "min_ms=%.2f cpu_ms=%.1f mevals_per_s=%.1f mvox_per_s=%.1f max_error=%.2g "
            "iters=%d device=\"%s\"\n",
            c.name, c.octaves, size, evals, t.median_ms, t.min_ms, t.cpu_median_ms,
            evals / (t.median_ms * 1e3), voxels / (t.median_ms * 1e3), max_error, iters,
            ctx.device().name.c_str());
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_noise: %s\n", e.what());
    return 1;
}
