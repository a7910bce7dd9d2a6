// f_ray's curved image plane on the host: the Catmull-Rom evaluation the ray caster also does
// (kernels/render/ray.clh), used here to check a plane on a fine grid before any device work.
#include "host/render/image_plane.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "volart/error.hpp"

namespace volart::detail {
namespace {

[[noreturn]] void Fail(const std::string& message) {
    throw InvalidArgument("render settings: image_plane: " + message);
}

// Point i of a row of n, extended linearly beyond both ends (cr_point).
glm::vec3 RowPoint(const glm::vec3* row, int n, int i) {
    if (i < 0) return 2.0f * row[0] - row[1];
    if (i >= n) return 2.0f * row[n - 1] - row[n - 2];
    return row[i];
}

int Segment(float s, int n, float* f) {
    const float x = std::clamp(s, 0.0f, 1.0f) * float(n - 1);
    const int i = std::min(int(x), n - 2);
    *f = x - float(i);
    return i;
}

// Row r of the patch (extended beyond the first and last rows) at s (cr_row).
glm::vec3 PatchRow(const ImagePlane& plane, int nu, int nv, int r, float s, glm::vec3* ds) {
    float f;
    const int i = Segment(s, nu, &f);
    glm::vec3 q[4];
    for (int k = 0; k < 4; ++k) {
        auto at = [&](int rr) { return RowPoint(plane.points.data() + rr * nu, nu, i - 1 + k); };
        q[k] = r < 0 ? 2.0f * at(0) - at(1) : r >= nv ? 2.0f * at(nv - 1) - at(nv - 2) : at(r);
    }
    return CatmullRom(q[0], q[1], q[2], q[3], f, ds);
}

}  // namespace

glm::vec3 CatmullRom(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3, float f,
                     glm::vec3* derivative) {
    const glm::vec3 a = -p0 + 3.0f * p1 - 3.0f * p2 + p3;
    const glm::vec3 b = 2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3;
    const glm::vec3 c = p2 - p0;
    *derivative = 0.5f * (c + f * (2.0f * b + 3.0f * f * a));
    return 0.5f * (2.0f * p1 + f * (c + f * (b + f * a)));
}

glm::vec3 ImagePlanePoint(const ImagePlane& plane, glm::vec2 half, bool perspective, float s,
                          float t, glm::vec3* normal) {
    const float flat_z = perspective ? 1.0f : 0.0f;
    switch (plane.shape) {
        case ImagePlane::Shape::kFlat:
            *normal = {0.0f, 0.0f, 1.0f};
            return {(2.0f * s - 1.0f) * half.x, (1.0f - 2.0f * t) * half.y, flat_z};
        case ImagePlane::Shape::kCurve: {
            const int n = int(plane.points.size());
            float f;
            const int i = Segment(plane.vertical ? t : s, n, &f);
            const glm::vec3* p = plane.points.data();
            glm::vec3 d;
            const glm::vec3 c = CatmullRom(RowPoint(p, n, i - 1), RowPoint(p, n, i),
                                           RowPoint(p, n, i + 1), RowPoint(p, n, i + 2), f, &d);
            if (plane.vertical) {
                *normal = {0.0f, -d.y, d.x};
                return {(2.0f * s - 1.0f) * half.x, c.x, c.y};
            }
            *normal = {-d.y, 0.0f, d.x};
            return {c.x, (1.0f - 2.0f * t) * half.y, c.y};
        }
        case ImagePlane::Shape::kPatch: {
            const int nu = plane.columns, nv = int(plane.points.size()) / nu;
            float f;
            const int j = Segment(t, nv, &f);
            glm::vec3 rows[4], drows[4];
            for (int k = 0; k < 4; ++k) rows[k] = PatchRow(plane, nu, nv, j - 1 + k, s, &drows[k]);
            glm::vec3 dt, unused;
            const glm::vec3 q = CatmullRom(rows[0], rows[1], rows[2], rows[3], f, &dt);
            const glm::vec3 ds = CatmullRom(drows[0], drows[1], drows[2], drows[3], f, &unused);
            *normal = glm::cross(ds, dt);
            return q;
        }
    }
    return {};
}

std::vector<cl_float4> PackImagePlane(const ImagePlane& plane, glm::vec2 half, bool perspective,
                                      RenderParams& params) {
    params.plane_nu = params.plane_nv = 0;
    if (plane.shape == ImagePlane::Shape::kFlat) return {cl_float4{}};
    const int n = int(plane.points.size());
    for (const glm::vec3& p : plane.points)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            Fail("control points must be finite");
    int nu = n, nv = 1;
    if (plane.shape == ImagePlane::Shape::kCurve) {
        if (n < 2 || n > 16) Fail("a curve takes 2 to 16 control points, got " + std::to_string(n));
    } else {
        nu = plane.columns;
        if (nu < 2 || nu > 8 || n % nu != 0 || n / nu < 2 || n / nu > 8)
            Fail("a patch takes 2 x 2 to 8 x 8 control points (columns " + std::to_string(nu) +
                 ", " + std::to_string(n) + " points)");
        nv = n / nu;
    }
    // On a fine grid of the image: the plane must not fold (the curve's across coordinate runs one
    // way; the patch's image-plane Jacobian keeps its sign), normals must not vanish, and rays
    // from the eye need points in front of it.
    const bool curve = plane.shape == ImagePlane::Shape::kCurve;
    const int steps = 128;
    float sign = 0.0f;
    for (int b = 0; b <= (curve ? 0 : steps); ++b) {
        for (int a = 0; a <= steps; ++a) {
            const float s = float(a) / steps, t = curve ? 0.5f : float(b) / steps;
            glm::vec3 normal;
            const glm::vec3 q = ImagePlanePoint(plane, half, perspective,
                                                curve && plane.vertical ? 0.5f : s,
                                                curve && plane.vertical ? s : t, &normal);
            if (plane.rays == ImagePlane::Rays::kFromEye && perspective && !(q.z > 1e-6f))
                Fail("the plane passes behind the eye (z <= 0) near image point (" +
                     std::to_string(curve && plane.vertical ? 0.5f : s) + ", " +
                     std::to_string(curve && plane.vertical ? s : t) + "): no ray leaves there");
            const float turn = curve ? (plane.vertical ? normal.z : normal.z)
                                     : glm::dot(normal, glm::vec3(0.0f, 0.0f, -1.0f));
            if (!(std::abs(turn) > 1e-9f) || glm::length(normal) < 1e-9f)
                Fail("the plane folds onto itself (or stops) near image point (" +
                     std::to_string(s) + ", " + std::to_string(t) + ")");
            if (sign == 0.0f) sign = turn > 0.0f ? 1.0f : -1.0f;
            if (turn * sign < 0.0f)
                Fail("the plane folds onto itself near image point (" + std::to_string(s) + ", " +
                     std::to_string(t) + ")");
        }
    }
    params.plane_nu = nu;
    params.plane_nv = nv;
    std::vector<cl_float4> points;
    for (const glm::vec3& p : plane.points) points.push_back(cl_float4{{p.x, p.y, p.z, 0.0f}});
    return points;
}

}  // namespace volart::detail
