// NPR shading (include/volart/npr.hpp): the strokes and their ink against the C++ reference
// (tests/reference/npr_ref.hpp) on random views of random smooth volumes, what light does to them,
// reproducibility, and the errors.
#include "tests/reference/npr_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "volart/error.hpp"

using namespace volart;
using namespace volart::test::render;
using Catch::Matchers::Contains;

namespace {

NprShading RandomNpr(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    NprShading n;
    n.style = u(rng) < 0.5f ? NprShading::Style::kPencil : NprShading::Style::kHatching;
    n.spacing = 1.5f + 2.0f * u(rng);
    n.length = 3.0f + 12.0f * u(rng);
    n.width = 0.5f + 2.0f * u(rng);
    n.darkness = 0.3f + 0.7f * u(rng);
    n.wobble = 0.2f * u(rng);
    n.angle = 360.0f * u(rng);
    n.density = 0.5f + u(rng);
    n.light = u(rng);
    n.layers = 1 + int(u(rng) * 3.99f);
    n.grain = u(rng);
    const float d = u(rng);
    if (d < 0.3f) {
        n.direction = NprShading::Direction::kWorld;
        n.world_direction = {u(rng) - 0.5f, u(rng) - 0.5f, u(rng) + 0.1f};
    } else if (d < 0.6f) {
        n.direction = NprShading::Direction::kCurvature;
    }
    return n;
}

RenderSettings NprSettings(std::mt19937& rng) {
    RenderSettings s = SmallSettings();
    s.width = 121;
    s.height = 97;
    s.mode = RenderMode::kIso;
    s.iso = 700.0f;
    s.seed = rng();
    s.npr = RandomNpr(rng);
    s.buffers = {BufferKind::kDepth, BufferKind::kNormal, BufferKind::kShade, BufferKind::kId,
                 BufferKind::kCurvature};
    return s;
}

}  // namespace

TEST_CASE("NPR strokes and their ink match the C++ reference", "[kernel]") {
    Context& ctx = test::TestContext();
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    // Some rounds draw few strokes (a small object, wide spacing): rounds go on past the fourth
    // until the rounds together compared a good many (seed 935140200 had 59 in four).
    double all_strokes = 0;
    for (int round = 0; round < 4 || (all_strokes <= 80 && round < 16); ++round) {
        const Scene scene = RandomScene(rng);
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(scene.geometry, scene.values));
        v.set_transform(scene.transform);
        Camera cam = Camera::Framing(v.WorldBounds(), 360 * u(rng), 120 * u(rng) - 60, 30, 0.9f);
        if (round % 2) cam.projection = Camera::Projection::kOrthographic;
        const RenderSettings s = NprSettings(rng);
        INFO("round " << round << ": "
                      << (s.npr->style == NprShading::Style::kPencil ? "pencil" : "hatching")
                      << ", direction " << int(s.npr->direction)
                      << (round % 2 ? ", orthographic" : ", perspective"));
        const ImageBuffers img = Render(v, nullptr, cam, s);
        RenderSettings plain = s;
        plain.npr.reset();
        const auto march_color = Render(v, nullptr, cam, plain).Download(BufferKind::kColor);
        const auto depth = img.Download(BufferKind::kDepth);
        const auto normal = img.Download(BufferKind::kNormal);
        const auto shade = img.Download(BufferKind::kShade);
        const auto id = img.Download(BufferKind::kId);
        const auto curvature = img.Download(BufferKind::kCurvature);
        const ref::NprImage want = ref::NprStrokes(
            {s.width, s.height, depth, normal, shade, id, march_color,
             glm::dmat4(v.IndexToWorld()), v.geometry().size, &curvature},
            cam, *s.npr, s.seed);
        // A candidate whose test lands within rounding of its threshold may go either way in
        // float and double: a few strokes, and the pixels under them.
        const double strokes = double(want.strokes.size());
        INFO(img.StrokeCount() << " strokes drawn, the reference " << strokes);
        all_strokes += strokes;
        CHECK(std::abs(double(img.StrokeCount()) - strokes) <= 2 + 0.01 * strokes);
        const auto ink = img.Download(BufferKind::kInk);
        const auto color = img.Download(BufferKind::kColor);
        std::size_t off = 0;
        double sum = 0;
        for (std::size_t i = 0; i < ink.size(); ++i) {
            const double e = std::abs(double(ink[i]) - want.ink[i]);
            sum += e;
            bool pixel_off = e > 2e-3;  // fixed point: 1/2048 a stroke
            for (int c = 0; c < 4; ++c)
                pixel_off |= std::abs(color[i * 4 + c] - want.color[i * 4 + c]) > 2e-3;
            off += pixel_off;
        }
        INFO(off << " of " << ink.size() << " pixels off, mean ink error " << sum / ink.size());
        CHECK(off <= ink.size() / 100);
        CHECK(sum / double(ink.size()) < 2e-3);
        // The other NPR buffers: tone is the clamped shade where strokes are seeded, stroke a unit
        // direction on every hit pixel (or 0 where the direction has none).
        const auto tone = img.Download(BufferKind::kTone);
        const auto dir = img.Download(BufferKind::kStroke);
        for (std::size_t i = 0; i < tone.size(); ++i) {
            const bool hit = !std::isinf(depth[i]);
            CHECK(tone[i] == (hit ? std::clamp(shade[i], 0.0f, 1.0f) : 0.0f));
            const float len = std::hypot(dir[i * 2], dir[i * 2 + 1]);
            if (!hit) CHECK(len == 0.0f);
            if (hit && len != 0.0f) CHECK(std::abs(len - 1.0f) < 1e-4f);
        }
    }
    CHECK(all_strokes > 80);  // the rounds together compared a good many strokes
}

TEST_CASE("NPR strokes are denser and darker in shadow, and the same for a seed", "[kernel]") {
    Context& ctx = test::TestContext();
    Procedure sphere;
    sphere.radius = 15.0f;
    const Volume v = SphereVolume(ctx, {40, 40, 40}, sphere);
    const Camera cam = Camera::Framing(v.WorldBounds(), 0, 0, 30, 0.9f);
    for (auto style : {NprShading::Style::kPencil, NprShading::Style::kHatching}) {
        RenderSettings s;
        s.width = s.height = 96;
        s.mode = RenderMode::kIso;
        s.iso = 0.0f;
        // Lit from the right of the image: the left half is in shadow.
        const glm::vec3 right = glm::normalize(glm::cross(cam.target - cam.eye, cam.up));
        s.lights = {Light{Light::Type::kDirectional, -right, {}, {1, 1, 1}, 1.0f}};
        s.material = Material{0.1f, 0.9f, 0.0f, 32.0f};
        s.npr = NprShading{};
        s.npr->style = style;
        s.npr->spacing = 3;
        s.npr->length = 8;
        s.buffers = {};
        const ImageBuffers a = Render(v, nullptr, cam, s);
        const auto ink = a.Download(BufferKind::kInk);
        const auto tone = a.Download(BufferKind::kTone);
        double dark = 0, light = 0;
        int n_dark = 0, n_light = 0;
        for (std::size_t i = 0; i < ink.size(); ++i) {
            if (tone[i] > 0.0f && tone[i] < 0.3f) dark += ink[i], ++n_dark;
            if (tone[i] > 0.7f) light += ink[i], ++n_light;
        }
        INFO("mean ink in shadow " << dark / n_dark << " (" << n_dark << " pixels), in light "
                                   << light / n_light << " (" << n_light << ")");
        REQUIRE(n_dark > 100);
        REQUIRE(n_light > 100);
        CHECK(dark / n_dark > 2.0 * light / n_light);
        CHECK(a.Download(BufferKind::kColor) == Render(v, nullptr, cam, s).Download(BufferKind::kColor));
        s.seed = 2;
        CHECK(a.Download(BufferKind::kColor) != Render(v, nullptr, cam, s).Download(BufferKind::kColor));
        // Only the NPR buffers and colour come back unless more were asked for.
        CHECK(a.Kinds() == std::vector<BufferKind>{BufferKind::kColor, BufferKind::kInk,
                                                   BufferKind::kTone, BufferKind::kStroke});
    }
}

TEST_CASE("impossible NPR settings are rejected before any device work", "[error]") {
    Context& ctx = test::TestContext();
    Procedure sphere;
    sphere.radius = 10.0f;
    const Volume v = SphereVolume(ctx, {24, 24, 24}, sphere);
    const Camera cam = Camera::Framing(v.WorldBounds(), 0, 0);
    const std::uint64_t launches = ctx.stats().kernel_launches;
    auto bad = [&](auto&& change, const char* message) {
        RenderSettings s;
        s.mode = RenderMode::kIso;
        s.iso = 0.0f;
        s.npr = NprShading{};
        change(s);
        CHECK_THROWS_WITH(Render(v, nullptr, cam, s), Contains(message));
    };
    bad([](RenderSettings& s) { s.npr->spacing = 0; }, "npr.spacing must be 1 to 64");
    bad([](RenderSettings& s) { s.npr->spacing = NAN; }, "npr.spacing");
    bad([](RenderSettings& s) { s.npr->length = 1e6f; }, "npr.length must be 0.5 to 256");
    bad([](RenderSettings& s) { s.npr->width = 0; }, "npr.width");
    bad([](RenderSettings& s) { s.npr->darkness = NAN; }, "npr.darkness");
    bad([](RenderSettings& s) { s.npr->layers = 0; }, "npr.layers must be 1 to 4");
    bad([](RenderSettings& s) { s.npr->layers = 5; }, "npr.layers must be 1 to 4");
    bad([](RenderSettings& s) { s.npr->ids = {3, 40}; }, "npr.ids[1] must be 0 to 31");
    bad([](RenderSettings& s) { s.npr->ink = {2, 0, 0}; }, "npr.paper and ink must be colours");
    bad(
        [](RenderSettings& s) {
            s.npr->direction = NprShading::Direction::kWorld;
            s.npr->world_direction = glm::vec3(0);
        },
        "npr.world_direction");
    bad([](RenderSettings& s) { s.shading = false; }, "npr needs shading");
    bad([](RenderSettings& s) { s.rays.kind = RaySet::Kind::kRandomPixels; },
        "npr needs rays through every pixel");
    bad(
        [](RenderSettings& s) {
            s.image_plane.shape = ImagePlane::Shape::kCurve;
            s.image_plane.points = {{-1, 1, 0}, {1, 1, 0}};
        },
        "npr needs the flat image plane");
    bad(
        [](RenderSettings& s) {
            s.npr.reset();
            s.buffers = {BufferKind::kInk};
        },
        "buffer 'ink' comes from NPR shading");
    CHECK(ctx.stats().kernel_launches == launches);
    // A spacing of one pixel at 16384 x 16384 puts billions of cells on the object.
    bad(
        [](RenderSettings& s) {
            s.width = s.height = 16384;
            s.npr->spacing = 1;
        },
        "lattice cells over the object");
}
