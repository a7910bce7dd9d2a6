// The image-space curvatures of depth (include/volart/image_passes.hpp, DepthCurvature) against
// the reference on random depth images of odd sizes with holes and jumps, a sphere's curvature at
// the centre of its image, and the errors.
#include "tests/reference/image_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

using namespace volart;
using Catch::Matchers::Contains;

TEST_CASE("depth curvatures match the reference on random depth images", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (glm::ivec2 size : {glm::ivec2(1, 1), glm::ivec2(37, 23), glm::ivec2(2, 61)}) {
        for (bool perspective : {true, false}) {
            const int w = size.x, h = size.y;
            INFO(w << "x" << h << (perspective ? " perspective" : " orthographic"));
            ImageBuffers img(ctx, w, h);
            // A smooth bowl with noise, some pixels showing nothing and a step.
            std::vector<float> depth(std::size_t(w) * h);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    float z = 50.0f + 0.02f * float((x - w / 2) * (x - w / 2) + (y - h / 3) * (y - h / 3)) +
                              0.05f * u(rng);
                    if (x > 2 * w / 3) z += 10.0f;
                    if (u(rng) < 0.05f) z = INFINITY;
                    depth[std::size_t(y) * w + x] = z;
                }
            ctx.Write(img.Add(BufferKind::kDepth), depth.data(), depth.size() * sizeof(float));
            ImageView view;
            view.perspective = perspective;
            view.pixel = perspective ? 0.01f : 0.4f;
            img.set_view(view);
            const float max_jump = 0.02f + 0.1f * u(rng);
            const int spacing = 1 + int(rng() % 3);
            ApplyDepthCurvature(img, DepthCurvature{max_jump, spacing});
            VOLART_CHECK_CLOSE(img.Download(BufferKind::kDepthCurvature),
                               ref::DepthCurvatures(w, h, depth, perspective, view.pixel, spacing,
                                                    max_jump),
                               (test::Tolerance{1e-4, 1e-3}));
        }
    }
}

TEST_CASE("a sphere's depth curves by 1/r at the centre of its orthographic image", "[kernel]") {
    Context& ctx = test::TestContext();
    Procedure sphere;
    sphere.radius = 15.0f;
    const Volume v = test::render::SphereVolume(ctx, {40, 40, 40}, sphere);
    for (auto projection : {Camera::Projection::kOrthographic, Camera::Projection::kPerspective}) {
        Camera cam = Camera::Framing(v.WorldBounds(), 30, 20, 30, 0.9f);
        cam.projection = projection;
        RenderSettings s;
        s.width = s.height = 101;
        s.mode = RenderMode::kIso;
        s.iso = 0.0f;
        s.buffers = {BufferKind::kDepth};
        ImageBuffers img = Render(v, nullptr, cam, s);
        ApplyDepthCurvature(img, DepthCurvature{0.05f, 5});
        const auto curv = img.Download(BufferKind::kDepthCurvature);
        const std::size_t centre = std::size_t(50) * 101 + 50;
        // Orthographic: 1/r; perspective: D / (r (D - r)), D the eye's distance to the centre.
        const double d = glm::length(cam.eye - cam.target);
        const double want = projection == Camera::Projection::kOrthographic ? 1 / 15.0
                                                                             : d / (15.0 * (d - 15));
        INFO("curv_h " << curv[centre * 2] << ", curv_v " << curv[centre * 2 + 1] << ", want " << want);
        CHECK(std::abs(curv[centre * 2] - want) < 0.05 * want);
        CHECK(std::abs(curv[centre * 2 + 1] - want) < 0.05 * want);
    }
}

TEST_CASE("depth curvatures need depth and the view", "[error]") {
    Context& ctx = test::TestContext();
    ImageBuffers img(ctx, 4, 4);
    img.Add(BufferKind::kColor);
    CHECK_THROWS_WITH(ApplyDepthCurvature(img, DepthCurvature{}), Contains("needs the 'depth' buffer"));
    img.Add(BufferKind::kDepth);
    CHECK_THROWS_WITH(ApplyDepthCurvature(img, DepthCurvature{}),
                      Contains("does not say how wide its pixels are"));
    CHECK_THROWS_WITH(ApplyDepthCurvature(img, DepthCurvature{0.0f}), Contains("max_jump"));
    CHECK_THROWS_WITH(ApplyDepthCurvature(img, DepthCurvature{0.05f, 0}), Contains("spacing"));
}
