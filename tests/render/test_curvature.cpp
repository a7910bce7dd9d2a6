// The curvature buffer (include/volart/image.hpp): principal curvatures and directions at the
// depth point against the analytic values of a sphere, a cylinder and a torus (signed distance
// fields from expressions), and the B-spline gradients' errors.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/bspline_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "volart/cvg.hpp"
#include "volart/error.hpp"
#include "volart/expression.hpp"

using namespace volart;
using namespace volart::test::render;
using Catch::Matchers::Contains;

namespace {

// A grid of n voxels of `spacing` centred on the origin holding the expression.
Volume Field(Context& ctx, glm::ivec3 n, glm::vec3 spacing, const std::string& text) {
    VolumeGeometry g;
    g.size = n;
    g.spacing = spacing;
    g.origin = -0.5f * glm::vec3(n - 1) * spacing;
    Volume v(ctx, g);
    GenerateExpression(v, Expression::Parse(text));
    return v;
}

struct Analytic {
    double k1, k2;
    glm::dvec3 t1;  // 0: any direction (umbilic)
};

// Renders the iso-surface 0 of `v` from a random view and checks every hit pixel's curvatures
// against `truth` at the world hit point (within 5 % of 1/r over 95 % of the pixels) and the
// direction of K1 (within 10 degrees where it is defined, over 95 % of them).
void CheckCurvature(const Volume& v, std::mt19937& rng, double scale,
                    const std::function<Analytic(glm::dvec3)>& truth) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Camera cam = Camera::Framing(v.WorldBounds(), 360 * u(rng), 100 * u(rng) - 50, 30, 1.0f);
    if (u(rng) < 0.5f) cam.projection = Camera::Projection::kOrthographic;
    RenderSettings s;
    s.width = s.height = 80;
    s.mode = RenderMode::kIso;
    s.iso = 0.0f;
    s.buffers = {BufferKind::kDepth, BufferKind::kCurvature};
    const ImageBuffers img = Render(v, nullptr, cam, s);
    const auto depth = img.Download(BufferKind::kDepth);
    const auto curv = img.Download(BufferKind::kCurvature);
    const glm::dvec3 f = glm::normalize(glm::dvec3(cam.target - cam.eye));
    const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(cam.up)));
    const glm::dvec3 up = glm::cross(r, f);
    const bool persp = cam.projection == Camera::Projection::kPerspective;
    const glm::vec3 box = 0.5f * v.WorldBounds().Extent();  // centred on the origin
    const glm::vec3 sp = v.geometry().spacing;
    const double margin = 3.0 * std::max({sp.x, sp.y, sp.z});
    const double half = persp ? std::tan(glm::radians(double(cam.fov_y)) / 2) : cam.ortho_height / 2;
    int hits = 0, curvature_ok = 0, directions = 0, direction_ok = 0;
    for (int py = 0; py < s.height; ++py) {
        for (int px = 0; px < s.width; ++px) {
            const std::size_t i = std::size_t(py) * s.width + px;
            if (std::isinf(depth[i])) continue;
            const double qx = (2.0 * (px + 0.5) / s.width - 1) * half;
            const double qy = (1 - 2.0 * (py + 0.5) / s.height) * half;
            const glm::dvec3 origin =
                persp ? glm::dvec3(cam.eye) : glm::dvec3(cam.eye) + qx * r + qy * up;
            const glm::dvec3 dir = persp ? glm::normalize(qx * r + qy * up + f) : f;
            const glm::dvec3 x = origin + double(depth[i]) * dir;
            // Where the surface meets the grid's faces the iso-surface is capped and the spline
            // clamped: not the analytic surface.
            if (glm::any(glm::greaterThan(glm::abs(x), glm::dvec3(box) - margin))) continue;
            const Analytic a = truth(x);
            ++hits;
            const double k1 = curv[i * 5], k2 = curv[i * 5 + 1];
            curvature_ok += std::abs(k1 - a.k1) <= 0.05 * scale && std::abs(k2 - a.k2) <= 0.05 * scale;
            if (glm::length(a.t1) > 0) {
                ++directions;
                const glm::dvec3 t1(curv[i * 5 + 2], curv[i * 5 + 3], curv[i * 5 + 4]);
                direction_ok += std::abs(glm::dot(t1, a.t1)) >= std::cos(glm::radians(10.0));
            }
        }
    }
    INFO(hits << " hits, " << curvature_ok << " with both curvatures within 5 %, " << direction_ok
              << " of " << directions << " with K1's direction within 10 degrees");
    REQUIRE(hits > 300);
    CHECK(curvature_ok >= 0.95 * hits);
    CHECK(direction_ok >= 0.95 * directions);
}

}  // namespace

TEST_CASE("curvatures of a sphere, a cylinder and a torus match their analytic values",
          "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    for (glm::vec3 spacing : {glm::vec3(1.0f), glm::vec3(0.8f, 1.0f, 1.5f)}) {
        INFO("spacing " << spacing.x << " " << spacing.y << " " << spacing.z);
        const glm::ivec3 n = glm::ivec3(glm::ceil(glm::vec3(56.0f) / spacing));
        {
            INFO("sphere");
            // Positive inside; seen from outside it bends away: K1 = K2 = 1/r.
            const Volume v = Field(ctx, n, spacing, "18 - length(x, y, z)");
            CheckCurvature(v, rng, 1.0 / 18, [](glm::dvec3) { return Analytic{1 / 18.0, 1 / 18.0, {}}; });
        }
        {
            INFO("cylinder");
            // Around the z axis: K1 = 1/r across it, K2 = 0 along it.
            const Volume v = Field(ctx, n, spacing, "14 - length(x, y)");
            CheckCurvature(v, rng, 1.0 / 14, [](glm::dvec3 x) {
                return Analytic{1 / 14.0, 0.0, glm::normalize(glm::dvec3(-x.y, x.x, 0))};
            });
        }
        {
            INFO("torus");
            // Ring radius 15, tube radius 7, in the xy plane: around the tube 1/7; along the ring
            // cos(phi) / (15 + 7 cos(phi)), phi the angle around the tube from the outer equator.
            const Volume v = Field(ctx, n, spacing, "7 - length(15 - length(x, y), z)");
            CheckCurvature(v, rng, 1.0 / 7, [](glm::dvec3 x) {
                const double rho = std::hypot(x.x, x.y);
                const double c = (rho - 15) / 7;  // cos(phi)
                const double ring = c / (15 + 7 * c), tube = 1 / 7.0;
                const glm::dvec3 around = glm::normalize(glm::dvec3(-x.y, x.x, 0));
                const glm::dvec3 radial = glm::dvec3(x.x, x.y, 0) / rho;
                const glm::dvec3 n = glm::normalize((rho - 15) * radial + glm::dvec3(0, 0, x.z));
                return Analytic{tube, ring, glm::normalize(glm::cross(around, n))};
            });
        }
    }
}

TEST_CASE("B-spline normals and curvatures at iso hits match the C++ reference", "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int round = 0; round < 3; ++round) {
        const Scene scene = RandomScene(rng);
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(scene.geometry, scene.values));
        v.set_transform(scene.transform);
        Camera cam = Camera::Framing(v.WorldBounds(), 360 * u(rng), 120 * u(rng) - 60, 30, 0.9f);
        if (round == 1) cam.projection = Camera::Projection::kOrthographic;
        RenderSettings s;
        s.width = 73;
        s.height = 61;
        s.mode = RenderMode::kIso;
        s.iso = 400.0f + 600.0f * u(rng);
        s.seed = rng();
        s.gradients = Gradients::kBSpline;
        s.buffers = {BufferKind::kDepth, BufferKind::kNormal, BufferKind::kCurvature};
        const ImageBuffers img = Render(v, nullptr, cam, s);
        const auto depth = img.Download(BufferKind::kDepth);
        const auto normal = img.Download(BufferKind::kNormal);
        const auto curv = img.Download(BufferKind::kCurvature);
        const ref::Grid grid{scene.geometry.size, &scene.values};
        const glm::dmat4 w2i = glm::inverse(glm::dmat4(v.IndexToWorld()));
        const glm::dvec3 f = glm::normalize(glm::dvec3(cam.target - cam.eye));
        const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(cam.up)));
        const glm::dvec3 up = glm::cross(r, f);
        const bool persp = cam.projection == Camera::Projection::kPerspective;
        const double half = persp ? std::tan(glm::radians(double(cam.fov_y)) / 2) : cam.ortho_height / 2;
        const double aspect = double(s.width) / s.height;
        std::vector<float> got, want, got_n, want_n;
        int compared = 0, directions = 0, direction_ok = 0;
        for (int py = 0; py < s.height; ++py) {
            for (int px = 0; px < s.width; ++px) {
                const std::size_t i = std::size_t(py) * s.width + px;
                if (std::isinf(depth[i])) continue;
                const double qx = (2.0 * (px + 0.5) / s.width - 1) * half * aspect;
                const double qy = (1 - 2.0 * (py + 0.5) / s.height) * half;
                const glm::dvec3 origin =
                    persp ? glm::dvec3(cam.eye) : glm::dvec3(cam.eye) + qx * r + qy * up;
                const glm::dvec3 dir = persp ? glm::normalize(qx * r + qy * up + f) : f;
                const glm::dvec3 p(w2i * glm::dvec4(origin + double(depth[i]) * dir, 1.0));
                const ref::Curvature c = ref::CurvatureAt(grid, glm::dmat3(w2i), p, dir);
                // Normals nearly perpendicular to the ray face either way by rounding.
                if (std::abs(glm::dot(c.normal, dir)) < 1e-2) continue;
                ++compared;
                for (int k = 0; k < 3; ++k) {
                    got_n.push_back(normal[i * 3 + k]);
                    want_n.push_back(float(c.normal[k]));
                }
                got.insert(got.end(), {curv[i * 5], curv[i * 5 + 1]});
                want.insert(want.end(), {float(c.k1), float(c.k2)});
                if (c.k1 - c.k2 > 0.05 * (std::abs(c.k1) + std::abs(c.k2)) + 1e-3) {
                    ++directions;
                    const glm::dvec3 t1(curv[i * 5 + 2], curv[i * 5 + 3], curv[i * 5 + 4]);
                    direction_ok += std::abs(glm::dot(t1, c.t1)) > 0.99;
                }
            }
        }
        INFO("round " << round << ": " << compared << " hits compared, " << direction_ok << " of "
                      << directions << " K1 directions within 8 degrees");
        REQUIRE(compared >= 50);  // seed 1077799960 drew a scene of exactly 100
        VOLART_CHECK_CLOSE(got_n, want_n, (test::Tolerance{2e-3}));
        VOLART_CHECK_CLOSE(got, want, (test::Tolerance{2e-3, 1e-2}));
        CHECK(direction_ok >= directions * 99 / 100);
    }
}

TEST_CASE("a CVG term rendered deferred has no curvature buffer nor B-spline gradients",
          "[error]") {
    Context& ctx = test::TestContext();
    Volume v = Field(ctx, {8, 8, 8}, glm::vec3(1.0f), "3 - length(x, y, z)");
    Classify(v, DeviceTransferFunction(ctx, TransferFunction({{0, {1, 1, 1}}}, {{0, 0}, {1, 1}})));
    const CvgTree tree = CvgTree::Leaf(v, "ball");
    VolumeGeometry grid = v.geometry();
    const Camera cam = Camera::Framing(v.WorldBounds(), 0, 0);
    RenderSettings s;
    s.buffers = {BufferKind::kCurvature};
    CHECK_THROWS_WITH(RenderCvg(tree, grid, cam, s), Contains("deferred CVG has no curvature buffer"));
    s.buffers = {};
    s.gradients = Gradients::kBSpline;
    CHECK_THROWS_WITH(RenderCvg(tree, grid, cam, s), Contains("gradients 'central'"));
}
