// Plain C++ references for control volumes and the modelling filters they drive: the procedures'
// formulas in double, stored channels resampled at world points with the boundary rules, and
// f_scale, f_distort and f_lookup as loops over voxel centres.
#pragma once

#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <vector>

#include "tests/reference/noise_ref.hpp"
#include "tests/reference/volume_ref.hpp"
#include "volart/expression.hpp"
#include "volart/model.hpp"

namespace volart::ref {

// A grid in host memory placed in the world: values, size and index -> world.
struct PlacedGrid {
    std::vector<float> values;
    glm::ivec3 size{1};
    glm::dmat4 index_to_world{1.0};
};

inline glm::dvec3 Apply(const glm::dmat4& m, glm::dvec3 p) {
    return glm::dvec3(m * glm::dvec4(p, 1.0));
}

// How far index point i is from the box of voxel centres +- 0.5 (negative inside), in voxels.
inline double BoxMargin(glm::ivec3 size, glm::dvec3 i) {
    double m = -1e300;
    for (int a = 0; a < 3; ++a) m = std::max({m, -0.5 - i[a], i[a] - (size[a] - 0.5)});
    return m;
}

// The grid's trilinear value at world point p, clamped to the edge voxels or 0 beyond the box;
// `ambiguous` is set when p lies so close to the box that float rounding may put it on either
// side (zero_outside only).
inline double SampleAt(const PlacedGrid& g, glm::dvec3 p, bool zero_outside, bool* ambiguous) {
    const glm::dvec3 i = Apply(glm::inverse(g.index_to_world), p);
    const double margin = BoxMargin(g.size, i);
    if (zero_outside && std::abs(margin) < 1e-3) *ambiguous = true;
    if (zero_outside && margin > 0) return 0.0;
    return Trilinear(Grid{g.size, &g.values}, i);
}

// A stored control volume's component: SampleAt with the NaN rule (NaN reads as 0).
inline double StoredAt(const PlacedGrid& g, glm::dvec3 p, bool zero_outside, bool* ambiguous) {
    const double v = SampleAt(g, p, zero_outside, ambiguous);
    return std::isnan(v) ? 0.0 : v;
}

// Procedure `p` at world point q (the formulas of include/volart/model.hpp). For the checker,
// `ambiguous` is set within 1e-4 cells of a cell face.
inline double ProcedureAt(const Procedure& p, glm::dvec3 q, bool* ambiguous) {
    using K = Procedure::Kind;
    const glm::dvec3 c(p.center);
    const glm::dvec3 axis =
        glm::length(glm::dvec3(p.axis)) > 0 ? glm::normalize(glm::dvec3(p.axis)) : glm::dvec3(0.0);
    const glm::dvec3 n = q * double(p.frequency) + glm::dvec3(p.offset);
    switch (p.kind) {
        case K::kSphere:
            return p.radius - glm::length(q - c);
        case K::kBox: {
            const glm::dvec3 d = glm::abs(q - c) - glm::dvec3(p.half_size);
            return -(glm::length(glm::max(d, 0.0)) + std::min(std::max({d.x, d.y, d.z}), 0.0));
        }
        case K::kTorus: {
            const double h = glm::dot(q - c, axis);
            return p.minor - std::hypot(glm::length(q - c - h * axis) - p.major, h);
        }
        case K::kBlobs: {
            double s = 0;
            for (const auto& b : p.blobs) {
                const glm::dvec3 d = q - glm::dvec3(b);
                s += std::exp(-glm::dot(d, d) / (double(b.w) * b.w));
            }
            return s;
        }
        case K::kRings: {
            const double r = glm::length(q - c - glm::dot(q - c, axis) * axis);
            return 0.5 + 0.5 * std::cos(2.0 * M_PI * r / p.period);
        }
        case K::kChecker: {
            const glm::dvec3 cell = (q - c) / double(p.period);
            double sum = 0;
            for (int a = 0; a < 3; ++a) {
                const double f = cell[a] - std::floor(cell[a]);
                if (f < 1e-4 || f > 1 - 1e-4) *ambiguous = true;
                sum += std::floor(cell[a]);
            }
            return std::fmod(std::abs(sum), 2.0) < 0.5 ? 1.0 : 0.0;
        }
        case K::kGradient:
            return glm::dot(q - c, axis);
        case K::kConstant:
            return p.value;
        case K::kNoise:
            return Noise(n.x, n.y, n.z);
        case K::kFbm:
            return Fbm(float(n.x), float(n.y), float(n.z), p.octaves, p.lacunarity, p.gain);
        case K::kTurbulence:
            return Turbulence(float(n.x), float(n.y), float(n.z), p.octaves, p.lacunarity, p.gain);
    }
    return 0.0;
}

// Expression e at world point p and normalised point uvw, in double. `*ambiguous` is set near a
// jump (fract, mod, floor, step, a condition): the device computes p and uvw in float, and a
// point within rounding of the jump may land on its other side. A jump shows as a second
// difference over a tiny step far beyond any smooth term's, and as the same one over twice the
// step. A kink (abs, max) within the step shows too, but grows at least twofold with the step (a
// smooth term's fourfold), so it is told apart: the device's value there differs from the
// reference's only by the slope times the rounding. (Flagging kinks as well left a grid's whole
// slab ambiguous when it lay that close to one: z = 0.99936 of max(abs(z), 1) at seed 663074767
// with a step of 1e-3, and again at seed 2692500396 with 1e-4.)
inline double ExpressionAt(const Expression& e, glm::dvec3 p, glm::dvec3 uvw, bool* ambiguous) {
    const double v = e.Evaluate(p, uvw);
    // Steps ten times the float rounding of points ~30 units out (~1e-5) and of uvw; a smooth
    // term's second difference (f'' h^2) stays far under kJump, and a jump under it moves a
    // value by less than the tests' tolerances.
    constexpr double kWorldStep = 1e-4, kUvwStep = 1e-5, kJump = 1e-5;
    const auto jump = [&](auto at, double step) {
        const double near = at(step) - 2 * v + at(-step),
                     wide = at(2 * step) - 2 * v + at(-2 * step);
        return !(std::abs(near) <= kJump) && !(std::abs(wide) >= 1.5 * std::abs(near));
    };
    for (int a = 0; a < 3; ++a) {
        const auto along_p = [&](double d) {
            glm::dvec3 q = p;
            q[a] += d;
            return e.Evaluate(q, uvw);
        };
        const auto along_u = [&](double d) {
            glm::dvec3 q = uvw;
            q[a] += d;
            return e.Evaluate(p, q);
        };
        if (jump(along_p, kWorldStep) || jump(along_u, kUvwStep)) *ambiguous = true;
    }
    return v;
}

// A control volume as a function of the world point and the normalised position in the target box;
// it sets `*ambiguous` where the device may legitimately differ.
using ControlFn = std::function<glm::dvec4(glm::dvec3 p, glm::dvec3 uvw, bool* ambiguous)>;

// Calls f(linear index, world point, uvw) for each voxel centre of `target`.
template <class F>
void ForEachVoxel(glm::ivec3 size, const glm::dmat4& index_to_world, F&& f) {
    std::size_t at = 0;
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x, ++at) {
                const glm::dvec3 idx(x, y, z);
                f(at, Apply(index_to_world, idx), (idx + 0.5) / glm::dvec3(size));
            }
}

// f_scale: values times component 0 of the control.
inline std::vector<double> Scale(const PlacedGrid& x, const ControlFn& c,
                                 std::vector<bool>* ambiguous) {
    std::vector<double> out(x.values.size());
    ambiguous->assign(out.size(), false);
    ForEachVoxel(x.size, x.index_to_world, [&](std::size_t at, glm::dvec3 p, glm::dvec3 uvw) {
        bool amb = false;
        out[at] = x.values[at] * c(p, uvw, &amb).x;
        (*ambiguous)[at] = amb;
    });
    return out;
}

// f_distort: X at p + C(p), clamped to the edge voxels or 0 beyond the box.
inline std::vector<double> Distort(const PlacedGrid& x, const ControlFn& c, bool zero_outside,
                                   std::vector<bool>* ambiguous) {
    std::vector<double> out(x.values.size());
    ambiguous->assign(out.size(), false);
    ForEachVoxel(x.size, x.index_to_world, [&](std::size_t at, glm::dvec3 p, glm::dvec3 uvw) {
        bool amb = false;
        const glm::dvec3 q = p + glm::dvec3(c(p, uvw, &amb));
        out[at] = SampleAt(x, q, zero_outside, &amb);
        (*ambiguous)[at] = amb;
    });
    return out;
}

}  // namespace volart::ref
