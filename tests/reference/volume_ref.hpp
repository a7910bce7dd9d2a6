// Plain C++ references for reading grids: trilinear interpolation as a weighted sum over the eight
// surrounding voxels (in double), and central-difference gradients of that field.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <vector>

namespace volart::ref {

struct Grid {
    glm::ivec3 size;
    const std::vector<float>* values;

    double At(int x, int y, int z) const {
        x = std::clamp(x, 0, size.x - 1);
        y = std::clamp(y, 0, size.y - 1);
        z = std::clamp(z, 0, size.z - 1);
        return (*values)[std::size_t(x) + std::size_t(size.x) * (y + std::size_t(size.y) * z)];
    }
};

// Trilinear value at index-space point p, clamped to the edge voxels.
inline double Trilinear(const Grid& g, glm::dvec3 p) {
    for (int a = 0; a < 3; ++a) p[a] = std::clamp(p[a], 0.0, double(g.size[a] - 1));
    const glm::ivec3 base(int(std::floor(p.x)), int(std::floor(p.y)), int(std::floor(p.z)));
    double sum = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        double w = 1.0;
        glm::ivec3 idx = base;
        for (int a = 0; a < 3; ++a) {
            const double f = p[a] - base[a];
            const bool upper = (corner >> a) & 1;
            w *= upper ? f : 1.0 - f;
            idx[a] += upper ? 1 : 0;
        }
        if (w != 0.0) sum += w * g.At(idx.x, idx.y, idx.z);
    }
    return sum;
}

// Gradient per index unit at p clamped to the grid: central differences of the trilinear field
// one voxel apart.
inline glm::dvec3 Gradient(const Grid& g, glm::dvec3 p) {
    for (int a = 0; a < 3; ++a) p[a] = std::clamp(p[a], 0.0, double(g.size[a] - 1));
    glm::dvec3 out;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 e(0.0);
        e[a] = 1.0;
        out[a] = 0.5 * (Trilinear(g, p + e) - Trilinear(g, p - e));
    }
    return out;
}

// Piecewise-linear interpolation through (x_i, y_i) sorted by x, ends held: a linear scan.
inline double PiecewiseLinear(const std::vector<std::pair<double, double>>& pts, double x) {
    if (x <= pts.front().first) return pts.front().second;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        if (x <= pts[i].first) {
            const double x0 = pts[i - 1].first, x1 = pts[i].first;
            const double f = x1 > x0 ? (x - x0) / (x1 - x0) : 1.0;
            return pts[i - 1].second + f * (pts[i].second - pts[i - 1].second);
        }
    }
    return pts.back().second;
}

// NaN voxels filled (host/render/nan_fill.hpp): each NaN takes the mean of the non-NaN voxels
// among the 26 around it inside the grid, with none the smallest non-NaN value (0 if none).
inline std::vector<float> NanFilled(glm::ivec3 n, const std::vector<float>& v) {
    double lowest = INFINITY;
    for (float x : v)
        if (!std::isnan(x)) lowest = std::min(lowest, double(x));
    auto at = [&](int x, int y, int z) {
        return v[std::size_t(x) + std::size_t(n.x) * (y + std::size_t(n.y) * z)];
    };
    std::vector<float> out(v.size());
    for (int z = 0, i = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x, ++i) {
                if (!std::isnan(v[i])) {
                    out[i] = v[i];
                    continue;
                }
                double sum = 0;
                int count = 0;
                for (int dz = std::max(z - 1, 0); dz <= std::min(z + 1, n.z - 1); ++dz)
                    for (int dy = std::max(y - 1, 0); dy <= std::min(y + 1, n.y - 1); ++dy)
                        for (int dx = std::max(x - 1, 0); dx <= std::min(x + 1, n.x - 1); ++dx)
                            if (!std::isnan(at(dx, dy, dz))) {
                                sum += at(dx, dy, dz);
                                ++count;
                            }
                out[i] = float(count > 0 ? sum / count : std::isinf(lowest) ? 0.0 : lowest);
            }
    return out;
}

}  // namespace volart::ref
