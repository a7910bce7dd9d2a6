// Void-and-cluster (Ulichney 1993) on a torus with a Gaussian energy (sigma 1.5): a random 10 %
// pattern relaxed by moving its tightest cluster's point into its largest void until that is the
// point itself; its points ranked by removing the tightest clusters one by one, the rest by
// filling the largest voids. (With this linear energy, filling past half is the same as filling
// voids, so Ulichney's third phase is the second's loop run on.)
#include "host/image/blue_noise.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace volart::detail {
namespace {

std::vector<float> VoidAndCluster(int m, double sigma) {
    const int n = m * m;
    std::vector<double> kernel(std::size_t(n), 0.0);
    for (int y = 0; y < m; ++y)
        for (int x = 0; x < m; ++x) {
            const int dx = std::min(x, m - x), dy = std::min(y, m - y);
            kernel[std::size_t(y * m + x)] = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
        }
    std::vector<char> on(std::size_t(n), 0);
    std::vector<double> energy(std::size_t(n), 0.0);  // of the points that are on
    auto toggle = [&](std::vector<char>& points, std::vector<double>& e, int p) {
        points[std::size_t(p)] ^= 1;
        const double sign = points[std::size_t(p)] ? 1.0 : -1.0;
        const int px = p % m, py = p / m;
        for (int y = 0; y < m; ++y) {
            const double* row = &kernel[std::size_t((y - py + m) % m * m)];
            for (int x = 0; x < m; ++x) e[std::size_t(y * m + x)] += sign * row[(x - px + m) % m];
        }
    };
    // The tightest cluster: the point on with the most energy; the largest void: the point off
    // with the least. Ties go to the lower index.
    auto extreme = [&](const std::vector<char>& points, const std::vector<double>& e,
                       bool cluster) {
        int best = -1;
        for (int i = 0; i < n; ++i) {
            if (bool(points[std::size_t(i)]) != cluster) continue;
            const double v = e[std::size_t(i)], b = best < 0 ? 0.0 : e[std::size_t(best)];
            if (best < 0 || (cluster ? v > b : v < b)) best = i;
        }
        return best;
    };
    const int initial = n / 10;
    std::minstd_rand random(1);  // its sequence is the standard's, the same everywhere
    for (int placed = 0; placed < initial;) {
        const int p = int(random() % std::uint32_t(n));
        if (!on[std::size_t(p)]) toggle(on, energy, p), ++placed;
    }
    // Relaxation converges in a few hundred moves (158 for 64 x 64); the cap only guards against
    // a cycle.
    for (int move = 0; move < n; ++move) {
        const int cluster = extreme(on, energy, true);
        toggle(on, energy, cluster);
        const int hole = extreme(on, energy, false);
        toggle(on, energy, hole);
        if (hole == cluster) break;
    }
    std::vector<float> rank(std::size_t(n), 0.0f);
    std::vector<char> thinning = on;
    std::vector<double> thinning_energy = energy;
    for (int r = initial - 1; r >= 0; --r) {
        const int cluster = extreme(thinning, thinning_energy, true);
        toggle(thinning, thinning_energy, cluster);
        rank[std::size_t(cluster)] = float(r) / float(n);
    }
    for (int r = initial; r < n; ++r) {
        const int hole = extreme(on, energy, false);
        toggle(on, energy, hole);
        rank[std::size_t(hole)] = float(r) / float(n);
    }
    return rank;
}

}  // namespace

const std::vector<float>& BlueNoiseRanks() {
    static const std::vector<float> ranks = VoidAndCluster(kBlueNoiseSize, 1.5);
    return ranks;
}

glm::ivec2 BlueNoiseOffset(std::uint32_t seed) {
    std::minstd_rand random(seed ^ 0x9e3779b9U);
    const std::uint32_t x = std::uint32_t(random()), y = std::uint32_t(random());
    return {int(x % kBlueNoiseSize), int(y % kBlueNoiseSize)};
}

}  // namespace volart::detail
