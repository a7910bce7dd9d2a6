// Distance-volume benchmark: DistanceVolume on an N^3 input, the input already on the device and
// the device finished inside the timed region. The input is --input FILE.nrrd, or a deterministic
// synthetic one: the metaball density of 24 random blobs, inside where it is >= 0.5. Before
// timing, a 20^3 synthetic case is checked against the brute-force reference. Prints
//   bench=edt mode=voxel signed=0 size=256^3 median_ms=... min_ms=... cpu_ms=... mvox_per_s=...
//   device="..."
// Usage: bench_distance [--size N] [--input FILE.nrrd] [--iso A] [--mode voxel|surface]
//                       [--signed 0|1] [--spacing X,Y,Z] [--iters N] [--warmup N]
//                       [--device SELECTOR] [--output FILE.nrrd] [--write-input FILE.nrrd]
// --write-input saves the synthetic input and --output the result (float NRRD), which is how
// examples/compare_scipy.py runs scipy on the same data and compares.
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "examples/bench_common.hpp"
#include "tests/reference/edt_ref.hpp"
#include "volart/distance.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"
#include "volart/model.hpp"

using namespace volart;

namespace {

glm::vec3 ParseSpacing(const std::string& text) {
    glm::vec3 h;
    char c1 = 0, c2 = 0;
    std::istringstream in(text);
    if (!(in >> h.x >> c1 >> h.y >> c2 >> h.z) || c1 != ',' || c2 != ',') {
        throw std::invalid_argument("--spacing wants X,Y,Z, got '" + text + "'");
    }
    return h;
}

// 24 blobs of radius 4% to 12% of the size, from a fixed seed: the same input on every run.
Volume SyntheticInput(Context& ctx, int n, glm::vec3 spacing) {
    VolumeGeometry g;
    g.size = glm::ivec3(n);
    g.spacing = spacing;
    Volume v(ctx, g);
    std::mt19937 rng(20240611u);
    std::uniform_real_distribution<float> u(0.1f, 0.9f), r(0.04f, 0.12f);
    Procedure p;
    p.kind = Procedure::Kind::kBlobs;
    const glm::vec3 extent = glm::vec3(float(n - 1)) * spacing;
    for (int i = 0; i < 24; ++i) {
        p.blobs.push_back({u(rng) * extent.x, u(rng) * extent.y, u(rng) * extent.z,
                           r(rng) * float(n) * spacing.x});
    }
    Generate(v, p, "geo");
    return v;
}

// The small case every run checks before it measures.
double CheckAgainstReference(Context& ctx, DistanceOptions options) {
    const glm::vec3 spacing(1.0f, 1.3f, 2.0f);
    Volume v = SyntheticInput(ctx, 20, spacing);
    options.mode = DistanceMode::kVoxel;
    DistanceVolume(v, options);
    const std::vector<float> got = v.Download("distance");
    const std::vector<double> want = ref::VoxelDistance(v.Download("geo"), v.geometry().size,
                                                        glm::dvec3(spacing), options.iso,
                                                        options.signed_distance);
    double worst = 0.0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        const double e = std::isinf(want[i]) ? (got[i] == want[i] ? 0.0 : HUGE_VAL)
                                             : std::abs(got[i] - want[i]);
        worst = std::max(worst, e);
    }
    return worst;
}

}  // namespace

int main(int argc, char** argv) try {
    bench::Flags flags(argc, argv);
    const int size = flags.Int("size", 256);
    const std::string input = flags.Get("input", "");
    DistanceOptions options;
    options.iso = std::stof(flags.Get("iso", "0.5"));
    options.mode = ParseDistanceMode(flags.Get("mode", "voxel"));
    options.signed_distance = flags.Int("signed", 0) != 0;
    const glm::vec3 spacing = ParseSpacing(flags.Get("spacing", "1,1,1"));
    const int iters = flags.Int("iters", 9), warmup = flags.Int("warmup", 2);
    const std::string output = flags.Get("output", ""), write_input = flags.Get("write-input", "");
    Context ctx(flags.Get("device", ""));
    flags.CheckAllUsed();
    if (size < 1) throw std::invalid_argument("--size must be at least 1");
    bench::PrintHeader(ctx);

    const double check = CheckAgainstReference(ctx, options);
    std::printf("# check: voxel mode at 20^3 against the brute-force reference: max_abs=%.3g\n",
                check);
    if (!(check <= 1e-4)) throw Error("the distance volume disagrees with the reference");

    Volume volume = input.empty() ? SyntheticInput(ctx, size, spacing)
                                  : Volume::FromHost(ctx, ReadVolumeFile(input));
    if (!write_input.empty()) WriteNrrd(write_input, volume.DownloadHost("geo"));
    const bench::Timing t = bench::Measure(warmup, iters, [&] {
        DistanceVolume(volume, options);
        ctx.Finish();
    });
    const glm::ivec3 n = volume.geometry().size;
    const std::string shape = n.x == n.y && n.y == n.z
                                  ? std::to_string(n.x) + "^3"
                                  : std::to_string(n.x) + "x" + std::to_string(n.y) + "x" +
                                        std::to_string(n.z);
    std::printf("bench=edt mode=%s signed=%d size=%s median_ms=%.2f min_ms=%.2f cpu_ms=%.1f "
                "mvox_per_s=%.1f iters=%d device=\"%s\"\n",
                DistanceModeName(options.mode), options.signed_distance ? 1 : 0, shape.c_str(),
                t.median_ms, t.min_ms, t.cpu_median_ms,
                double(volume.voxel_count()) / (t.median_ms * 1e3), iters,
                ctx.device().name.c_str());
    if (!output.empty()) WriteNrrd(output, volume.DownloadHost("distance"));
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_distance: %s\n", e.what());
    return 1;
}
