// Brute-force reference for voxel-mode distance volumes: for every voxel, the minimum over voxel
// centres of the other class, in double precision. It shares nothing with the separable kernels.
//
// One pruning keeps 32^3 cheap: the nearest inside voxel q of an outside voxel p always has a
// 6-neighbour outside. (Were all of q's neighbours inside, the neighbour one step from q towards p
// along an axis where they differ would be inside and nearer.) So only such border voxels are
// candidates; likewise for the signed half.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

namespace volart::ref {

// "Inside" is x >= iso (false for NaN), as in include/volart/distance.hpp.
inline std::vector<double> VoxelDistance(const std::vector<float>& x, glm::ivec3 n, glm::dvec3 h,
                                         float iso, bool signed_distance) {
    const auto at = [&](int i, int j, int k) {
        return std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * k);
    };
    std::vector<char> inside(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) inside[i] = x[i] >= iso;
    // Border voxels of each class: those with a 6-neighbour of the other class.
    std::vector<glm::dvec3> border[2];
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const char c = inside[at(i, j, k)];
                const bool b = (i > 0 && inside[at(i - 1, j, k)] != c) ||
                               (i + 1 < n.x && inside[at(i + 1, j, k)] != c) ||
                               (j > 0 && inside[at(i, j - 1, k)] != c) ||
                               (j + 1 < n.y && inside[at(i, j + 1, k)] != c) ||
                               (k > 0 && inside[at(i, j, k - 1)] != c) ||
                               (k + 1 < n.z && inside[at(i, j, k + 1)] != c);
                if (b) border[int(c)].push_back(glm::dvec3(i, j, k) * h);
            }
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> out(x.size());
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const std::size_t idx = at(i, j, k);
                const bool in = inside[idx];
                if (in && !signed_distance) {
                    out[idx] = 0.0;
                    continue;
                }
                // Outside: nearest inside border voxel; inside (signed): nearest outside one.
                const glm::dvec3 p = glm::dvec3(i, j, k) * h;
                double best = inf;
                for (const glm::dvec3& q : border[in ? 0 : 1]) {
                    const glm::dvec3 d = p - q;
                    best = std::min(best, glm::dot(d, d));
                }
                out[idx] = in ? -std::sqrt(best) : std::sqrt(best);
            }
    return out;
}

}  // namespace volart::ref
