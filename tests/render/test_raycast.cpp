// The ray caster against the CPU ray marcher (tests/reference/raycast_ref.hpp) on random volumes,
// and direct surface rendering against analytic ray-sphere intersections.
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>

#include "tests/reference/raycast_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;
using Catch::Matchers::Contains;

using namespace volart::test::render;


TEST_CASE("DVR with per-sample classification matches the CPU ray marcher", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    v.set_transform(sc.transform);
    const TransferFunction tf = RandomTf(rng);
    DeviceTransferFunction table(ctx, tf);
    ref::RayInputs in = Inputs(v, &sc.values);
    in.tf = [&](double x) { return glm::dvec4(tf.Evaluate(float(x))); };
    for (auto projection : {Camera::Projection::kPerspective, Camera::Projection::kOrthographic}) {
        for (bool shading : {true, false}) {
            for (bool jitter : {false, true}) {
                RenderSettings s = SmallSettings();
                s.shading = shading;
                s.jitter = jitter;
                s.seed = rng();
                s.background = {0.1f, 0.2f, 0.3f};
                Camera cam =
                    Camera::Framing(v.WorldBounds(), 360.0f * (rng() % 1000) / 1000.0f, 20.0f);
                cam.projection = projection;
                INFO("projection " << int(projection) << " shading " << shading << " jitter "
                                   << jitter);
                CompareImages(Render(v, &table, cam, s), ref::RayMarch(in, cam, s), 2e-3);
            }
        }
    }
}

TEST_CASE("CPU ray packets render what the one-ray kernel renders", "[kernel]") {
    // Render marches DVR (post- and pre-classified) and iso-surfaces in packets of rays on CPU
    // devices; the
    // test context is the CPU device, so the other DVR and iso tests check the packets against the
    // reference and this one against the scalar kernel, where both run float arithmetic and should
    // agree to rounding.
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    if (ctx.device().type != "cpu") return;  // ray packets are a CPU path
    for (int scene = 0; scene < 2; ++scene) {
        Scene sc = RandomScene(rng);
        if (scene == 1) {
            // Visible up to the faces, so that rays sample the clamped edges (the packets read
            // pairs of voxels along x, and the grid's last x has no neighbour).
            std::size_t i = 0;
            for (int z = 0; z < sc.geometry.size.z; ++z)
                for (int y = 0; y < sc.geometry.size.y; ++y)
                    for (int x = 0; x < sc.geometry.size.x; ++x, ++i)
                        sc.values[i] += 700.0f + 20.0f * float(x + y);
        }
        // The iso-values below stay under the field's top (seed 1740114080 drew bumps that all
        // stayed under 2100, so the highest iso-value had no surface to compare).
        const float top = *std::max_element(sc.values.begin(), sc.values.end());
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
        v.set_transform(sc.transform);
        DeviceTransferFunction table(ctx, RandomTf(rng));
        Classify(v, table);  // the channels of pre-classified DVR
        for (auto [projection, mode, pre] :
             {std::tuple{Camera::Projection::kPerspective, RenderMode::kDvr, false},
              std::tuple{Camera::Projection::kOrthographic, RenderMode::kDvr, false},
              std::tuple{Camera::Projection::kPerspective, RenderMode::kDvr, true},
              std::tuple{Camera::Projection::kOrthographic, RenderMode::kDvr, true},
              std::tuple{Camera::Projection::kPerspective, RenderMode::kIso, false},
              std::tuple{Camera::Projection::kOrthographic, RenderMode::kIso, false}}) {
            for (int variant = 0; variant < 4; ++variant) {
                const bool iso = mode == RenderMode::kIso;
                RenderSettings s = SmallSettings();
                s.mode = mode;
                if (pre) s.classification = Classification::kPre;
                // Scene 1 rises to 2200 at its faces' far corner: rays can start inside the
                // surface.
                s.iso = std::min(1200.0f + 300.0f * variant, 0.8f * top);
                s.width = 37 + scene * 6;  // not multiples of the packets' tiles
                s.shading = variant != 1;
                s.jitter = variant >= 2;
                s.seed = rng();
                s.early_termination = variant == 3 && !iso ? 0.9f : 1.0f;
                // The packets raise whole shininess to its power by squarings, other by exp2/log2.
                if (variant == 2) s.material.shininess = 13.7f;
                s.buffers = {BufferKind::kDepth, BufferKind::kNormal, BufferKind::kShade,
                             BufferKind::kMask, BufferKind::kSamples};
                Camera cam =
                    Camera::Framing(v.WorldBounds(), 360.0f * (rng() % 1000) / 1000.0f, 20.0f);
                cam.projection = projection;
                INFO("scene " << scene << " projection " << int(projection) << " mode " << int(mode)
                              << " pre " << pre << " variant " << variant);
                // Iso-surfaces take their colour from the table or, without one, the surface's.
                const DeviceTransferFunction* tf = (iso && variant == 3) || pre ? nullptr : &table;
                const ImageBuffers packets = Render(v, tf, cam, s);
                s.ray_packets = false;
                const ImageBuffers scalar = Render(v, tf, cam, s);
                // The same samples: the same lattice, leaps and termination in every ray, but for
                // the rare ray whose threshold test rounding decides.
                const auto count = packets.Download(BufferKind::kSamples);
                const auto want_count = scalar.Download(BufferKind::kSamples);
                CHECK(std::accumulate(want_count.begin(), want_count.end(), 0.0) > 0.0);
                const auto samples = test::CompareArrays(count, want_count, test::Tolerance{});
                CHECK(samples.bad <= count.size() / 200);
                VOLART_CHECK_CLOSE(packets.Download(BufferKind::kMask),
                                   scalar.Download(BufferKind::kMask), test::Tolerance{});
                // The packets take a step's opacity by vpow, the one-ray march by native exp2 and
                // log2, so pre-classified colours differ in their last bits where the packets ran
                // (at more than one ray lane).
                if (pre && ctx.ray_lanes() > 1)
                    CHECK(packets.Download(BufferKind::kColor) !=
                          scalar.Download(BufferKind::kColor));
                // An iso-surface's colour is taken at its hit, which rounding can move by a halving
                // of the bisection: it agrees where the hit does (like depth below).
                const auto color = test::CompareArrays(
                    packets.Download(BufferKind::kColor), scalar.Download(BufferKind::kColor),
                    test::Tolerance{variant == 3 && !iso ? 0.1 : 1e-4});
                INFO(color.message);
                CHECK(color.bad <= (iso ? count.size() / 200 : 0));
                // Depth, normal and shade are taken at one sample and agree where its test does.
                const auto depth = packets.Download(BufferKind::kDepth);
                const auto want_depth = scalar.Download(BufferKind::kDepth);
                CHECK(test::CompareArrays(depth, want_depth, test::Tolerance{1e-4}).bad <=
                      depth.size() / 200);
                const auto shade =
                    test::CompareArrays(packets.Download(BufferKind::kShade),
                                        scalar.Download(BufferKind::kShade), test::Tolerance{1e-4});
                CHECK(shade.bad <= depth.size() / 200);
            }
        }
    }
}

TEST_CASE("DVR of a pre-classified volume matches the CPU ray marcher", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    const TransferFunction tf = RandomTf(rng);
    Classify(v, DeviceTransferFunction(ctx, tf));
    const HostClassified classified(v);
    ref::RayInputs in = Inputs(v, &sc.values);
    classified.Attach(in);
    RenderSettings s = SmallSettings();
    s.classification = Classification::kPre;
    const Camera cam = Camera::Framing(v.WorldBounds(), 120.0f, -30.0f);
    CompareImages(Render(v, nullptr, cam, s), ref::RayMarch(in, cam, s), 2e-3);
}

TEST_CASE("normals come from the normal channel", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    v.set_transform(sc.transform);
    Classify(v, DeviceTransferFunction(ctx, RandomTf(rng)));
    // An opacity that is no function of geo (a classified one has geo's normals up to sign).
    std::vector<float> opacity = SmoothField(sc.geometry.size, rng);
    for (float& x : opacity) x *= 0.5f / 4000.0f;
    ctx.Write(v.channel("opacity"), opacity.data(), opacity.size() * sizeof(float));
    const HostClassified classified(v);
    // Pre-classified DVR reads "geo" for nothing but normals: the reference given the opacity as
    // its geo shades with opacity normals. Scaled to the range of CT values, which its test for a
    // vanishing gradient is made for; the normals' directions do not change.
    std::vector<float> scaled = opacity;
    for (float& x : scaled) x *= 8000.0f;
    ref::RayInputs in = Inputs(v, &scaled);
    classified.Attach(in);
    RenderSettings s = SmallSettings();
    s.classification = Classification::kPre;
    const Camera cam = Camera::Framing(v.WorldBounds(), 300.0f, 15.0f);
    const auto geo_normals = Render(v, nullptr, cam, s).Download(BufferKind::kNormal);
    s.normal_channel = "opacity";
    const ref::RayImage want = ref::RayMarch(in, cam, s);
    for (bool gradient_volume : {true, false}) {
        s.gradient_volume = gradient_volume;
        INFO("gradient volume " << gradient_volume);
        const ImageBuffers got = Render(v, nullptr, cam, s);
        // The random opacity field has flat stretches where its gradient vanishes (normals left
        // to rounding): up to 6 % of the pixels were seen (seeds 577300102, 1868632043).
        CompareImages(got, want, 2e-3, 0.1);
        CHECK(test::CompareArrays(got.Download(BufferKind::kNormal), geo_normals,
                                  test::Tolerance{0.1})
                  .bad > 0);
    }
}

TEST_CASE("early termination changes a pixel by at most what the rest of the ray could add",
          "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    // Dense enough that rays through the bumps reach the threshold.
    DeviceTransferFunction table(
        ctx, TransferFunction({{0, {0.2f, 0.5f, 0.9f}}, {4095, {1, 0.8f, 0.3f}}},
                              {{0, 0}, {300, 0}, {900, 0.6f}, {4095, 0.9f}}));
    RenderSettings full = SmallSettings();
    full.buffers = {BufferKind::kSamples};
    full.material.specular = 0.0f;  // shaded colours then stay within [0, 1]
    RenderSettings early = full;
    early.early_termination = 0.9f;
    const Camera cam = Camera::Framing(v.WorldBounds(), 70.0f, 30.0f);
    const ImageBuffers a = Render(v, &table, cam, full), b = Render(v, &table, cam, early);
    VOLART_CHECK_CLOSE(b.Download(BufferKind::kColor), a.Download(BufferKind::kColor),
                       (test::Tolerance{0.1 + 1e-4}));
    const auto sa = a.Download(BufferKind::kSamples), sb = b.Download(BufferKind::kSamples);
    double total_a = 0, total_b = 0;
    for (std::size_t i = 0; i < sa.size(); ++i) {
        CHECK(sb[i] <= sa[i]);
        total_a += sa[i];
        total_b += sb[i];
    }
    CHECK(total_b < total_a);  // some rays stopped early
}

TEST_CASE("MIP matches the CPU ray marcher", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    v.set_transform(sc.transform);
    const TransferFunction tf = RandomTf(rng);
    ref::RayInputs in = Inputs(v, &sc.values);
    in.tf = [&](double x) { return glm::dvec4(tf.Evaluate(float(x))); };
    RenderSettings s = SmallSettings();
    s.mode = RenderMode::kMip;
    s.seed = rng();
    const Camera cam = Camera::Framing(v.WorldBounds(), 45.0f, 10.0f);
    DeviceTransferFunction table(ctx, tf);
    VOLART_CHECK_CLOSE(Render(v, &table, cam, s).Download(BufferKind::kColor),
                       ref::RayMarch(in, cam, s).color, (test::Tolerance{2e-3}));
}

TEST_CASE("iso-surface depth matches the analytic ray-sphere intersection", "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (glm::vec3 spacing :
         {glm::vec3(1, 1, 1), glm::vec3(1, 1, 2), glm::vec3(0.7f, 1.1f, 1.6f)}) {
        Procedure sphere;
        sphere.center = {2 * u(rng), 2 * u(rng), 2 * u(rng)};
        sphere.radius = 15.0f;
        const Volume v = SphereVolume(ctx, glm::ivec3(glm::ceil(glm::vec3(44.0f) / spacing)),
                                      sphere, spacing);
        for (auto projection :
             {Camera::Projection::kOrthographic, Camera::Projection::kPerspective}) {
            Camera cam = Camera::Framing(v.WorldBounds(), 360 * (u(rng) + 1), 60 * u(rng));
            cam.projection = projection;
            RenderSettings s;
            s.width = s.height = 48;
            s.mode = RenderMode::kIso;
            s.iso = 0.0f;
            s.seed = rng();
            const ImageBuffers img = Render(v, nullptr, cam, s);
            const auto depth = img.Download(BufferKind::kDepth);
            const auto normal = img.Download(BufferKind::kNormal);
            // Rays as in the renderer, intersected with the sphere analytically.
            const glm::dvec3 f = glm::normalize(glm::dvec3(cam.target - cam.eye));
            const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(cam.up)));
            const glm::dvec3 up = glm::cross(r, f);
            const double half = projection == Camera::Projection::kPerspective
                                    ? std::tan(glm::radians(double(cam.fov_y)) / 2)
                                    : cam.ortho_height / 2.0;
            double worst = 0;
            int hits = 0;
            for (int py = 0; py < s.height; ++py) {
                for (int px = 0; px < s.width; ++px) {
                    const double x = (px + 0.5) / s.width * 2 - 1,
                                 y = 1 - (py + 0.5) / s.height * 2;
                    glm::dvec3 o(cam.eye), d = f;
                    if (projection == Camera::Projection::kPerspective)
                        d = glm::normalize(f + x * half * r + y * half * up);
                    else
                        o += x * half * r + y * half * up;
                    const glm::dvec3 oc = o - glm::dvec3(sphere.center);
                    const double b = glm::dot(oc, d);
                    const double impact = glm::length(oc - b * d);
                    const std::size_t i = std::size_t(py) * s.width + px;
                    if (impact < 0.95 * sphere.radius) REQUIRE(std::isfinite(depth[i]));
                    // Depth is checked where rays meet the surface at under ~53 degrees; grazing
                    // rays turn the field's interpolation error into a larger depth error.
                    if (impact < 0.8 * sphere.radius) {
                        const double t =
                            -b - std::sqrt(sphere.radius * sphere.radius - impact * impact);
                        worst = std::max(worst, std::abs(depth[i] - t));
                        const glm::dvec3 want_n =
                            glm::normalize(o + t * d - glm::dvec3(sphere.center));
                        const glm::dvec3 got_n(normal[i * 3], normal[i * 3 + 1], normal[i * 3 + 2]);
                        CHECK(glm::dot(got_n, want_n) > 0.995);
                        ++hits;
                    } else if (impact > 1.05 * sphere.radius) {
                        CHECK(std::isinf(depth[i]));
                    }
                }
            }
            INFO("spacing " << spacing.x << " " << spacing.y << " " << spacing.z << ", projection "
                            << int(projection) << ": worst depth error " << worst);
            CHECK(hits > 60);
            CHECK(worst < 0.1 * std::min({spacing.x, spacing.y, spacing.z}));
        }
    }
}

TEST_CASE("jitter is reproducible for a seed and changes with it", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
    DeviceTransferFunction table(ctx, RandomTf(rng));
    RenderSettings s = SmallSettings();
    s.step = 2.0f;  // coarse steps make the jitter visible
    const Camera cam = Camera::Framing(v.WorldBounds(), 10.0f, 10.0f);
    const auto a = Render(v, &table, cam, s).Download(BufferKind::kColor);
    const auto b = Render(v, &table, cam, s).Download(BufferKind::kColor);
    s.seed += 1;
    const auto c = Render(v, &table, cam, s).Download(BufferKind::kColor);
    VOLART_CHECK_CLOSE(a, b, test::Tolerance{});
    CHECK(test::CompareArrays(a, c, test::Tolerance{1e-4}).bad > 0);
}

TEST_CASE("rays that miss the volume see the background", "[kernel]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {1, 1, 1};  // the smallest grid: one voxel, constant field
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, {5.0f}));
    RenderSettings s;
    s.width = 9;
    s.height = 7;
    s.mode = RenderMode::kIso;
    s.iso = 1.0f;
    s.background = {0.25f, 0.5f, 0.75f};
    Camera cam;
    cam.eye = {0, -3, 0};
    cam.up = {0, 0, 1};
    cam.fov_y = 60;
    const ImageBuffers img = Render(v, nullptr, cam, s);
    const auto color = img.Download(BufferKind::kColor);
    const auto depth = img.Download(BufferKind::kDepth);
    // The voxel's box is [-0.5, 0.5]^3, seen from 3 units away with 60 degrees: the centre pixel
    // hits the box face (the grid starts inside the iso-surface: capped), the corners miss.
    const std::size_t centre = 3 * 9 + 4, corner = 0;
    CHECK(depth[centre] == Approx(2.5).margin(1e-4));
    CHECK(std::isinf(depth[corner]));
    CHECK(color[corner * 4 + 0] == 0.25f);
    CHECK(color[corner * 4 + 2] == 0.75f);
    CHECK(color[corner * 4 + 3] == 0.0f);
    CHECK(color[centre * 4 + 3] == 1.0f);
}

TEST_CASE("only the requested buffers are rendered", "[kernel]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {4, 4, 4};
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    RenderSettings s;
    s.width = s.height = 8;
    s.mode = RenderMode::kMip;
    s.buffers = {BufferKind::kDepth};
    const ImageBuffers img = Render(v, nullptr, Camera::Framing(v.WorldBounds(), 0, 0), s);
    CHECK(img.Has(BufferKind::kColor));
    CHECK(img.Has(BufferKind::kDepth));
    CHECK_FALSE(img.Has(BufferKind::kNormal));
    CHECK_THROWS_WITH(img.Download(BufferKind::kNormal), Contains("'normal' was not rendered"));
}

TEST_CASE("impossible render settings are rejected before any device work", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {4, 4, 4};
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    DeviceTransferFunction table(ctx, TransferFunction({{0, {1, 1, 1}}}, {{0, 1}}));
    const Camera cam = Camera::Framing(v.WorldBounds(), 0, 0);
    const std::uint64_t launches = ctx.stats().kernel_launches;
    auto bad = [&](auto&& change, const char* message) {
        RenderSettings s;
        Camera c = cam;
        change(s, c);
        CHECK_THROWS_WITH(Render(v, &table, c, s), Contains(message));
    };
    bad([](RenderSettings& s, Camera&) { s.width = 0; }, "width and height");
    bad([](RenderSettings& s, Camera&) { s.step = 0; }, "step");
    bad([](RenderSettings& s, Camera&) { s.iso = std::nanf(""); }, "iso is not finite");
    bad([](RenderSettings& s, Camera&) { s.lights.assign(9, Light{}); }, "at most 8 lights");
    bad(
        [](RenderSettings& s, Camera&) {
            s.lights[0].direction = {0, 0, 0};
        },
        "lights[0].direction");
    bad([](RenderSettings&, Camera& c) { c.eye = c.target; }, "eye equals its target");
    bad([](RenderSettings&, Camera& c) { c.up = c.target - c.eye; }, "up is parallel");
    bad([](RenderSettings& s, Camera&) { s.classification = Classification::kPre; },
        "run Classify on the volume first");
    const RenderSettings defaults;
    CHECK_THROWS_WITH(Render(v, nullptr, cam, defaults), Contains("needs a transfer function"));
    CHECK(ctx.stats().kernel_launches == launches);
}
