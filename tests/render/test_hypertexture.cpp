// Hypertextures (a sample filter) in the ray caster against the CPU ray marcher, on random volumes
// with their signed distance volumes, for every kind, in the packets and the one-ray kernel; and
// their bad parameters.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/raycast_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/distance.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// A blob field faded to 0 at the faces, so that its iso-surface stays inside the grid.
std::vector<float> Blobs(glm::ivec3 n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.3f, 0.7f);
    std::vector<glm::vec4> blobs;
    for (int i = 0; i < 3; ++i)
        blobs.push_back({u(rng) * n.x, u(rng) * n.y, u(rng) * n.z, 3.0f + 2 * u(rng)});
    std::vector<float> v;
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) {
                double s = 0;
                for (const auto& b : blobs) {
                    const glm::dvec3 d = glm::dvec3(x, y, z) - glm::dvec3(b);
                    s += std::exp(-glm::dot(d, d) / (b.w * b.w));
                }
                v.push_back(float(s));
            }
    return v;
}

}  // namespace

TEST_CASE("hypertextures match the CPU ray marcher", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {21, 19, 17};
    g.spacing = {1.0f, 1.2f, 0.9f};
    g.origin = -0.5f * glm::vec3(g.size - 1) * g.spacing;
    const std::vector<float> values = Blobs(g.size, rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
    v.set_transform(glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(1, 0.2f, 0)));
    DistanceVolume(v, DistanceOptions{0.5f, DistanceMode::kSurface, true});
    const std::vector<float> distance = v.Download("distance");
    const TransferFunction tf({{0, {0.8f, 0.7f, 0.6f}}, {2, {1, 1, 1}}},
                              {{0.6f, 0}, {1.0f, 0.8f}, {2, 0.9f}});
    DeviceTransferFunction table(ctx, tf);

    ref::RayInputs in;
    in.geo = {g.size, &values};
    const ref::Grid dist{g.size, &distance};
    in.distance = &dist;
    in.world_to_index = glm::inverse(glm::dmat4(v.IndexToWorld()));
    in.voxel = v.MinWorldSpacing();
    in.tf = [&](double x) { return glm::dvec4(tf.Evaluate(float(x))); };

    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (auto kind :
         {Hypertexture::Kind::kShell, Hypertexture::Kind::kMelt, Hypertexture::Kind::kFire}) {
        for (int variant = 0; variant < 3; ++variant) {
            const bool shading = variant != 1, packets = variant != 2;
            RenderSettings s;
            s.width = 33;
            s.height = 27;
            s.shading = shading;
            s.ray_packets = packets;
            s.seed = rng();
            s.early_termination = 1.0f;  // as in test_raycast.cpp: no threshold to straddle
            Hypertexture h;
            h.kind = kind;
            h.reach = 1.5f + 2 * u(rng);
            h.frequency = 0.2f + 0.3f * u(rng);
            h.octaves = 1 + int(rng() % 4);
            h.amplitude = 0.6f * u(rng);
            h.bias = 0.2f + 0.6f * u(rng);
            h.gain = 0.2f + 0.6f * u(rng);
            h.density = 0.1f + 0.5f * u(rng);
            h.displacement = kind == Hypertexture::Kind::kShell ? 0.0f : 1.0f + 3 * u(rng);
            h.phase = rng() % 2 ? 0.0f : 20 * u(rng) - 10;  // an animation's: the noise moved
            h.color_inner = {u(rng), u(rng), u(rng)};
            h.color_outer = {u(rng), u(rng), u(rng)};
            s.filters = {h};
            // Bounds grown by the effect, so that it is all in view.
            Bounds b = v.WorldBounds();
            const float m = h.reach * (1 + h.amplitude) + h.displacement;
            b.min -= m;
            b.max += m;
            const Camera cam = Camera::Framing(b, 360 * u(rng), 40 * u(rng) - 20);
            INFO("kind " << int(kind) << " phase " << h.phase << " shading " << shading
                         << " packets " << packets);
            const ImageBuffers img = Render(v, &table, cam, s);
            const ref::RayImage want = ref::RayMarch(in, cam, s);
            std::vector<float> got_color = img.Download(BufferKind::kColor),
                               want_color = want.color;
            const std::size_t ambiguous = ref::BlankAmbiguous(got_color, want_color, want);
            INFO(ambiguous << " pixels met a normal perpendicular to the ray");
            CHECK(ambiguous <= want.ambiguous.size() / 20);
            // A thin sliver of density that only one sample of a ray meets can be met by the
            // double march and missed by the float one, whose lattice drifts by rounding (seen
            // once in about fifty runs, seed 2070732711: one pixel's alpha 0.0018 against 0.0055,
            // fire): a channel in a thousand may miss the tolerance, by little.
            const test::CompareResult r =
                test::CompareArrays(got_color, want_color, test::Tolerance{3e-3});
            INFO(r.message);
            CHECK(r.bad <= got_color.size() / 1000);
            CHECK(r.max_error < 1e-2);
        }
    }
}

TEST_CASE("impossible hypertextures are rejected before any device work", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {4, 4, 4};
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    DeviceTransferFunction table(ctx, TransferFunction({{0, {1, 1, 1}}}, {{0, 1}}));
    const Camera cam = Camera::Framing(v.WorldBounds(), 0, 0);
    RenderSettings s;
    s.filters = {Hypertexture{}};
    CHECK_THROWS_WITH(Render(v, &table, cam, s),
                      Contains("filters[0] (hypertexture): needs the distance channel 'distance'"));
    v.AddChannel("distance");
    ctx.FillFloat(v.channel("distance"), 1.0f);
    auto bad = [&](auto&& change, const char* message) {
        RenderSettings t = s;
        Hypertexture h;
        change(h);
        t.filters = {h};
        CHECK_THROWS_WITH(Render(v, &table, cam, t), Contains(message));
    };
    bad([](Hypertexture& h) { h.reach = 0; }, "reach must be positive");
    bad([](Hypertexture& h) { h.octaves = 0; }, "octaves must be 1 to 16");
    bad([](Hypertexture& h) { h.octaves = 17; }, "octaves must be 1 to 16");
    bad([](Hypertexture& h) { h.bias = 1.5f; }, "bias and gain must be in (0, 1)");
    bad([](Hypertexture& h) { h.density = std::nanf(""); }, "density must be in [0, 1]");
    bad([](Hypertexture& h) { h.up = {0, 0, 0}; }, "up must be non-zero");
    bad([](Hypertexture& h) { h.reach = 1e9f; }, "exceeds four times the volume's size");
    RenderSettings iso = s;
    iso.mode = RenderMode::kIso;
    CHECK_THROWS_WITH(Render(v, &table, cam, iso), Contains("hypertexture needs mode DVR"));
}
