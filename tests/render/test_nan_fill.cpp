// NaN voxels before rendering (host/render/nan_fill.hpp): the fill against the reference on random
// grids and NaN densities, and DVR, iso and MIP of data with NaN voxels against the CPU ray marcher
// on the reference's filled data.
#include <cmath>

#include "host/render/nan_fill.hpp"
#include "tests/reference/volume_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/render.hpp"

using namespace volart;
using namespace volart::test::render;

TEST_CASE("NaN voxels are filled as the reference fills them", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(13, 9, 30), glm::ivec3(41, 17, 6)}) {
        for (float share : {0.0f, 1.0f / 7.0f, 0.5f, 0.97f, 1.0f}) {
            VolumeGeometry g;
            g.size = size;
            std::vector<float> values(g.VoxelCount()), other(g.VoxelCount());
            for (auto& v : values) v = u(rng) < share ? NAN : -5.0f + 10.0f * u(rng);
            for (auto& v : other) v = u(rng);
            Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
            ctx.Write(v.AddChannel("other"), other.data(), other.size() * sizeof(float));
            v.set_transform(glm::mat4(2.0f));
            INFO("size " << size.x << "x" << size.y << "x" << size.z << ", NaN share " << share);
            const bool any = std::any_of(values.begin(), values.end(),
                                         [](float x) { return std::isnan(x); });
            CHECK(v.holds_nan("geo") == any);  // FromHost knows
            CHECK_FALSE(v.holds_nan("other"));
            const std::optional<Volume> filled = detail::NanFilled(v);
            REQUIRE(filled.has_value() == any);
            if (!any) continue;
            CHECK(filled->transform() == v.transform());
            CHECK(filled->Download("other") == other);  // copied as it is
            const std::vector<float> got = filled->Download("geo");
            CHECK_FALSE(filled->holds_nan("geo"));
            VOLART_CHECK_CLOSE(got, ref::NanFilled(size, values), (test::Tolerance{1e-6, 1e-6}));
            // A write forgets it; data made on the device is marked by hand.
            v.channel("geo");
            CHECK_FALSE(v.holds_nan("geo"));
            CHECK_FALSE(detail::NanFilled(v).has_value());
            v.set_holds_nan("geo", true);
            CHECK(detail::NanFilled(v).has_value());
            CHECK_THROWS_AS(v.set_holds_nan("nope", true), InvalidArgument);
        }
    }
}

TEST_CASE("DVR, iso and MIP of data with NaN voxels render the filled data", "[kernel]") {
    // Before: NaN spread by interpolation made every sample it reached NaN, and DVR of this
    // volume with every 7th voxel NaN drew nothing at all.
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const Scene sc = RandomScene(rng);
    const glm::ivec3 n = sc.geometry.size;
    const TransferFunction tf = RandomTf(rng);
    DeviceTransferFunction table(ctx, tf);
    const float iso = 500.0f;
    // The region without data is the half in x holding fewer voxels above the iso value: the
    // other half keeps a surface for iso mode to hit on any seed's bumps.
    std::size_t above_low_half = 0, above = 0;
    for (std::size_t i = 0; i < sc.values.size(); ++i) {
        above += sc.values[i] > iso;
        above_low_half += sc.values[i] > iso && int(i % std::size_t(n.x)) < n.x / 2;
    }
    const bool drop_low_half = 2 * above_low_half <= above;
    for (int pattern = 0; pattern < 2; ++pattern) {
        // every 7th voxel (scattered holes), or half the volume in x (a region without data)
        std::vector<float> values = sc.values;
        for (std::size_t i = 0; i < values.size(); ++i) {
            const bool low_half = int(i % std::size_t(n.x)) < n.x / 2;
            if (pattern == 0 ? i % 7 == 3 : low_half == drop_low_half) values[i] = NAN;
        }
        const std::vector<float> want_filled = ref::NanFilled(n, values);
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, values));
        v.set_transform(sc.transform);
        ref::RayInputs in = Inputs(v, &want_filled);
        in.tf = [&](double x) { return glm::dvec4(tf.Evaluate(float(x))); };
        for (RenderMode mode : {RenderMode::kDvr, RenderMode::kIso, RenderMode::kMip}) {
            RenderSettings s = SmallSettings();
            s.mode = mode;
            s.iso = iso;
            s.seed = rng();
            const Camera cam =
                Camera::Framing(v.WorldBounds(), 360.0f * (rng() % 1000) / 1000.0f, 20.0f);
            INFO("pattern " << pattern << " mode " << int(mode));
            const TransferStats before = ctx.stats();
            const ImageBuffers got = Render(v, &table, cam, s);
            CHECK(ctx.stats().bytes_down == before.bytes_down);  // nothing read back to fill
            const ref::RayImage want = ref::RayMarch(in, cam, s);
            if (mode == RenderMode::kMip) {
                VOLART_CHECK_CLOSE(got.Download(BufferKind::kColor), want.color,
                                   (test::Tolerance{2e-3}));
            } else if (mode == RenderMode::kDvr) {
                CompareImages(got, want, 2e-3);
            } else {
                const auto depth = got.Download(BufferKind::kDepth);
                std::size_t off = 0, hit = 0;
                for (std::size_t i = 0; i < depth.size(); ++i) {
                    hit += !std::isinf(depth[i]);
                    off += std::isinf(depth[i]) != std::isinf(want.depth[i]) ||
                           std::abs(depth[i] - want.depth[i]) > 0.05f;
                }
                // Not an empty comparison: 1.9 % to 15 % of the pixels hit over 100 seeds.
                CHECK(hit > depth.size() / 100);
                CHECK(off <= depth.size() / 100);
            }
            if (pattern == 0 && mode == RenderMode::kDvr) {
                // The holes close: the picture is nearly that of the data without them.
                Volume whole = Volume::FromHost(ctx, HostVolume::FromFloat(sc.geometry, sc.values));
                whole.set_transform(sc.transform);
                const auto a = got.Download(BufferKind::kColor);
                const auto b = Render(whole, &table, cam, s).Download(BufferKind::kColor);
                double diff = 0, lit = 0;
                for (std::size_t i = 0; i < a.size(); ++i) {
                    diff += std::abs(a[i] - b[i]);
                    lit += b[i];
                }
                // 40 seeds gave up to 4.0 % of the lit sum, seed 2114492007 5.3 %; a hole in
                // every 7th voxel touches most of the trilinear cells, so open holes show.
                CHECK(lit > 0.0);
                CHECK(diff <= 0.08 * lit);
            }
        }
    }
}
