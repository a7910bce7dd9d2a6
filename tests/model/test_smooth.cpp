// f_smooth (include/volart/filters.hpp) against a brute-force 3D Gaussian (every voxel of the
// neighbourhood weighed by the product of the axes' weights, in double), on random volumes of odd
// sizes and anisotropic spacing; and its errors.
#include <cmath>
#include <random>

#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/filters.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

std::vector<float> SmoothRef(const std::vector<float>& v, glm::ivec3 n, glm::vec3 spacing,
                             float sigma) {
    std::vector<double> w[3];
    int radius[3];
    for (int a = 0; a < 3; ++a) {
        const double s = double(sigma) / spacing[a];
        radius[a] = int(std::ceil(3.0 * s - 1e-9));
        double total = 0;
        for (int k = -radius[a]; k <= radius[a]; ++k) total += std::exp(-0.5 * k * k / (s * s));
        for (int k = -radius[a]; k <= radius[a]; ++k)
            w[a].push_back(std::exp(-0.5 * k * k / (s * s)) / total);
    }
    auto at = [&](int x, int y, int z) {
        x = std::clamp(x, 0, n.x - 1);
        y = std::clamp(y, 0, n.y - 1);
        z = std::clamp(z, 0, n.z - 1);
        return double(v[std::size_t(x) + std::size_t(n.x) * (y + std::size_t(n.y) * z)]);
    };
    std::vector<float> out(v.size());
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) {
                double sum = 0;
                for (int c = -radius[2]; c <= radius[2]; ++c)
                    for (int b = -radius[1]; b <= radius[1]; ++b)
                        for (int a = -radius[0]; a <= radius[0]; ++a)
                            sum += w[0][a + radius[0]] * w[1][b + radius[1]] * w[2][c + radius[2]] *
                                   at(x + a, y + b, z + c);
                out[std::size_t(x) + std::size_t(n.x) * (y + std::size_t(n.y) * z)] = float(sum);
            }
    return out;
}

}  // namespace

TEST_CASE("f_smooth is the 3D Gaussian of the channel", "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (glm::ivec3 n : {glm::ivec3(13, 7, 9), glm::ivec3(1, 1, 1), glm::ivec3(17, 1, 5)}) {
        VolumeGeometry g;
        g.size = n;
        g.spacing = {0.5f + u(rng), 0.5f + u(rng), 0.5f + 2.0f * u(rng)};
        std::vector<float> values(std::size_t(n.x) * n.y * n.z);
        for (float& x : values) x = 100.0f * u(rng) - 50.0f;
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
        const float sigma = 0.3f + 2.0f * u(rng);
        INFO(n.x << "x" << n.y << "x" << n.z << ", sigma " << sigma);
        Smooth(v, "geo", sigma, "smooth");
        VOLART_CHECK_CLOSE(v.Download("smooth"), SmoothRef(values, n, g.spacing, sigma),
                           (test::Tolerance{1e-4, 1e-5}));
        CHECK(v.Download("geo") == values);  // the source stays
        Smooth(v, "geo", sigma);  // in place
        VOLART_CHECK_CLOSE(v.Download("geo"), v.Download("smooth"), (test::Tolerance{0.0}));
    }
}

TEST_CASE("f_smooth rejects impossible widths and missing channels", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {4, 4, 4};
    g.spacing = {1, 1, 0.01f};
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    CHECK_THROWS_WITH(Smooth(v, "geo", 0.0f), Contains("sigma must be positive"));
    CHECK_THROWS_WITH(Smooth(v, "geo", NAN), Contains("sigma must be positive"));
    CHECK_THROWS_WITH(Smooth(v, "geo", 1.0f), Contains("voxels along an axis, more than 64"));
    CHECK_THROWS_WITH(Smooth(v, "nope", 0.1f), Contains("nope"));
}
