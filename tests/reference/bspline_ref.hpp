// The cubic B-spline reconstruction (kernels/common/bspline.clh) and the curvature at a point
// (kernels/render/march.clh, set_curvature) in double precision, from their definitions: the
// B-spline basis as a function of the distance to each node (not the kernel's per-segment
// polynomials), and the curvatures as the eigenvalues of the full 3 x 3 tangent-projected Hessian
// (not the kernel's 2 x 2 in a tangent basis).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

#include "tests/reference/volume_ref.hpp"

namespace volart::ref {

// The cubic B-spline basis at distance x from a node, and its first and second derivatives.
inline double BSpline(double x) {
    const double a = std::abs(x);
    if (a >= 2) return 0;
    if (a >= 1) return (2 - a) * (2 - a) * (2 - a) / 6;
    return (4 - 6 * a * a + 3 * a * a * a) / 6;
}
inline double BSpline1(double x) {
    const double a = std::abs(x), s = x < 0 ? -1 : 1;
    if (a >= 2) return 0;
    if (a >= 1) return -s * (2 - a) * (2 - a) / 2;
    return s * (-2 * a + 1.5 * a * a);
}
inline double BSpline2(double x) {
    const double a = std::abs(x);
    if (a >= 2) return 0;
    if (a >= 1) return 2 - a;
    return -2 + 3 * a;
}

struct BSplineJet {
    double value = 0;
    glm::dvec3 gradient{0.0};
    glm::dmat3 hessian{0.0};
};

// Value, gradient and Hessian (index units) at index point p clamped to the grid, the nodes
// beyond the edge repeating the edge voxels.
inline BSplineJet BSplineAt(const Grid& g, glm::dvec3 p) {
    p = glm::clamp(p, glm::dvec3(0.0), glm::dvec3(g.size - 1));
    BSplineJet j;
    const glm::ivec3 base = glm::ivec3(glm::floor(p));
    for (int z = base.z - 1; z <= base.z + 2; ++z)
        for (int y = base.y - 1; y <= base.y + 2; ++y)
            for (int x = base.x - 1; x <= base.x + 2; ++x) {
                const glm::dvec3 d = p - glm::dvec3(x, y, z);
                const double v = g.At(x, y, z);
                const double b[3] = {BSpline(d.x), BSpline(d.y), BSpline(d.z)};
                const double b1[3] = {BSpline1(d.x), BSpline1(d.y), BSpline1(d.z)};
                const double b2[3] = {BSpline2(d.x), BSpline2(d.y), BSpline2(d.z)};
                j.value += v * b[0] * b[1] * b[2];
                for (int a = 0; a < 3; ++a) {
                    double ga = v * b1[a];
                    for (int o = 0; o < 3; ++o)
                        if (o != a) ga *= b[o];
                    j.gradient[a] += ga;
                    for (int c = 0; c < 3; ++c) {
                        double h = v;
                        for (int o = 0; o < 3; ++o)
                            h *= (o == a && o == c) ? b2[o] : (o == a || o == c) ? b1[o] : b[o];
                        j.hessian[c][a] += h;
                    }
                }
            }
    return j;
}

struct Curvature {
    double k1 = 0, k2 = 0;
    glm::dvec3 t1{0.0}, normal{0.0};
};

// At index point p of the grid placed by world -> index `w2i` (linear part), seen along `dir`:
// G = P H P / (g . n) with g, H in world units, n the unit normal along g facing the viewer,
// P = I - n n^T; its two eigenvalues other than the normal's 0, by Jacobi rotations.
inline Curvature CurvatureAt(const Grid& grid, const glm::dmat3& w2i, glm::dvec3 p, glm::dvec3 dir) {
    const BSplineJet j = BSplineAt(grid, p);
    const glm::dvec3 g = glm::transpose(w2i) * j.gradient;
    const glm::dmat3 h = glm::transpose(w2i) * j.hessian * w2i;
    Curvature c;
    if (glm::length(g) == 0) return c;
    glm::dvec3 n = glm::normalize(g);
    if (glm::dot(n, dir) > 0) n = -n;
    c.normal = n;
    const glm::dmat3 proj = glm::dmat3(1.0) - glm::outerProduct(n, n);
    glm::dmat3 m = proj * h * proj / glm::dot(g, n);
    glm::dmat3 vecs(1.0);
    for (int sweep = 0; sweep < 50; ++sweep) {
        for (int pq = 0; pq < 3; ++pq) {
            const int a = pq == 2 ? 1 : 0, b = pq == 0 ? 1 : 2;
            if (std::abs(m[b][a]) < 1e-300) continue;
            const double theta = 0.5 * std::atan2(2 * m[b][a], m[b][b] - m[a][a]);
            glm::dmat3 r(1.0);
            r[a][a] = r[b][b] = std::cos(theta);
            r[b][a] = std::sin(theta);   // column b, row a
            r[a][b] = -std::sin(theta);
            m = glm::transpose(r) * m * r;
            vecs = vecs * r;
        }
    }
    // Drop the eigenvector along n (eigenvalue 0 of the projected matrix).
    int drop = 0;
    for (int k = 1; k < 3; ++k)
        if (std::abs(glm::dot(vecs[k], n)) > std::abs(glm::dot(vecs[drop], n))) drop = k;
    const int e0 = drop == 0 ? 1 : 0, e1 = drop == 2 ? 1 : 2;
    const bool first = m[e0][e0] >= m[e1][e1];
    c.k1 = first ? m[e0][e0] : m[e1][e1];
    c.k2 = first ? m[e1][e1] : m[e0][e0];
    c.t1 = glm::normalize(first ? vecs[e0] : vecs[e1]);
    return c;
}

}  // namespace volart::ref
