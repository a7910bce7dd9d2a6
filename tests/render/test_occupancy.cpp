// The ray caster's acceleration structures against brute force: brick min/max, occupancy, the
// capped Chebyshev skip map, and the gradient volume (with the same render with and without it).
#include <algorithm>
#include <limits>

#include "host/render/gradient.hpp"
#include "host/render/occupancy.hpp"
#include "tests/reference/volume_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/render.hpp"

using namespace volart;

namespace {

std::vector<std::uint8_t> DownloadBytes(Context& ctx, const Buffer& b) {
    std::vector<std::uint8_t> out(b.bytes());
    ctx.Download(b, out.data(), out.size());
    return out;
}

}  // namespace

TEST_CASE("brick value ranges, occupancy and skip maps match brute force", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(13, 9, 30), glm::ivec3(41, 17, 6)}) {
        VolumeGeometry g;
        g.size = size;
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        std::vector<float> values(g.VoxelCount());
        for (auto& v : values) v = u(rng) < 0.97f ? 0.1f * u(rng) : 1.0f + u(rng);  // sparse
        Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
        const ref::Grid grid{size, &values};
        const int b = detail::kBrickSize;
        const glm::ivec3 n = detail::BrickCounts(size);
        // Min/max over each brick's voxels and the next layer, which its samples read.
        std::vector<float> want_minmax, got_minmax(std::size_t(n.x) * n.y * n.z * 2);
        std::vector<bool> occupied;
        for (int bz = 0; bz < n.z; ++bz)
            for (int by = 0; by < n.y; ++by)
                for (int bx = 0; bx < n.x; ++bx) {
                    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
                    for (int z = bz * b; z <= std::min(bz * b + b, size.z - 1); ++z)
                        for (int y = by * b; y <= std::min(by * b + b, size.y - 1); ++y)
                            for (int x = bx * b; x <= std::min(bx * b + b, size.x - 1); ++x) {
                                lo = std::min(lo, float(grid.At(x, y, z)));
                                hi = std::max(hi, float(grid.At(x, y, z)));
                            }
                    want_minmax.push_back(lo);
                    want_minmax.push_back(hi);
                    occupied.push_back(hi >= 1.0f);
                }
        ctx.Download(detail::BrickMinMax(v, "geo"), got_minmax.data(), got_minmax.size() * 4);
        INFO("size " << size.x << "x" << size.y << "x" << size.z);
        VOLART_CHECK_CLOSE(got_minmax, want_minmax, test::Tolerance{});

        // Occupied where the range meets [1, inf); the skip map is the capped L-infinity distance.
        const auto skip = DownloadBytes(
            ctx, detail::SkipMap(v, detail::OccupancyFromRange(
                                        v, "geo", 1.0f, std::numeric_limits<float>::infinity())));
        std::vector<int> want_skip, got_skip(skip.begin(), skip.end());
        for (int bz = 0; bz < n.z; ++bz)
            for (int by = 0; by < n.y; ++by)
                for (int bx = 0; bx < n.x; ++bx) {
                    int d = detail::kSkipCap;
                    for (int qz = 0; qz < n.z; ++qz)
                        for (int qy = 0; qy < n.y; ++qy)
                            for (int qx = 0; qx < n.x; ++qx)
                                if (occupied[qx + n.x * (qy + n.y * qz)])
                                    d = std::min(d, std::max({std::abs(qx - bx), std::abs(qy - by),
                                                              std::abs(qz - bz)}));
                    want_skip.push_back(d);
                }
        VOLART_CHECK_CLOSE(got_skip, want_skip, test::Tolerance{});
    }
}

TEST_CASE(
    "the skip map is cached for its table or iso-value and remade when they or the data change",
    "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {40, 21, 19};
    // A ramp along x with noise: bricks at small x hold only low values, which one table shows
    // and the other leaves empty, so a stale skip map would cut them out.
    std::uniform_real_distribution<float> u(-0.03f, 0.03f);
    std::vector<float> values(g.VoxelCount()), other(g.VoxelCount());
    for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = float(i % std::size_t(g.size.x)) / float(g.size.x - 1) + u(rng);
        other[i] = 1.0f - values[i];
    }
    const auto table = [&](float lo, float hi, glm::vec3 color) {
        return DeviceTransferFunction(
            ctx, TransferFunction(
                     {{0, color}, {1, color}},
                     {{0, 0}, {lo, 0}, {lo + 0.01f, 0.3f}, {hi, 0.3f}, {hi + 0.01f, 0}, {1, 0}}));
    };
    const DeviceTransferFunction high = table(0.8f, 0.95f, {1, 0.5f, 0.2f}),
                                 low = table(0.1f, 0.3f, {0.2f, 0.5f, 1}),
                                 high_blue = table(0.8f, 0.95f, {0.2f, 0.5f, 1});
    RenderSettings s;
    s.width = s.height = 32;
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
    const Camera cam = Camera::Framing(v.WorldBounds(), 30, 25);
    // The colour of a render of `values` on a volume made for it (nothing cached), and the
    // kernels a render of v launches.
    const auto fresh = [&](const std::vector<float>& data, const DeviceTransferFunction* tf,
                           const RenderSettings& rs) {
        Volume w = Volume::FromHost(ctx, HostVolume::FromFloat(g, data));
        return Render(w, tf, cam, rs).Download(BufferKind::kColor);
    };
    std::vector<float> got;
    const auto launches = [&](const DeviceTransferFunction* tf, const RenderSettings& rs) {
        const std::uint64_t before = ctx.stats().kernel_launches;
        got = Render(v, tf, cam, rs).Download(BufferKind::kColor);
        return ctx.stats().kernel_launches - before;
    };
    launches(&high, s);  // the brick ranges and the gradient volume are made once
    const std::uint64_t hit = launches(&high, s);
    CHECK(launches(&high_blue, s) == hit);  // another table, the same transparent values
    CHECK(got == fresh(values, &high_blue, s));
    const std::uint64_t miss = launches(&low, s);
    CHECK(miss == hit + 4);  // the occupancy and the skip map's three passes
    CHECK(got == fresh(values, &low, s));
    CHECK(launches(&high, s) == miss);  // one skip map is kept a channel: low's replaced it
    // Writing the channel drops what was derived from it.
    ctx.Write(v.channel("geo"), other.data(), other.size() * sizeof(float));
    CHECK(launches(&high, s) > hit);
    CHECK(got == fresh(other, &high, s));

    s.mode = RenderMode::kIso;
    s.iso = 0.5f;
    launches(nullptr, s);
    const std::uint64_t iso_hit = launches(nullptr, s);
    s.iso = 0.9f;
    CHECK(launches(nullptr, s) == iso_hit + 4);
    CHECK(got == fresh(other, nullptr, s));
}

TEST_CASE("the gradient volume holds central differences and renders like the direct path",
          "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {11, 7, 5};
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    std::vector<float> values(g.VoxelCount());
    for (auto& v : values) v = u(rng);
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
    std::vector<float> got(g.VoxelCount() * 4), want;
    ctx.Download(detail::GradientVolume(v, "geo"), got.data(), got.size() * 4);
    const ref::Grid grid{g.size, &values};
    for (int z = 0; z < g.size.z; ++z)
        for (int y = 0; y < g.size.y; ++y)
            for (int x = 0; x < g.size.x; ++x) {
                const glm::dvec3 d = ref::Gradient(grid, glm::dvec3(x, y, z));
                want.insert(want.end(), {float(d.x), float(d.y), float(d.z), 0.0f});
            }
    VOLART_CHECK_CLOSE(got, want, (test::Tolerance{1e-5, 1e-6}));

    DeviceTransferFunction table(ctx,
                                 TransferFunction({{-10, {0.2f, 0.4f, 1}}, {10, {1, 0.6f, 0.2f}}},
                                                  {{-10, 0}, {0, 0.1f}, {10, 0.6f}}));
    RenderSettings s;
    s.width = s.height = 24;
    const Camera cam = Camera::Framing(v.WorldBounds(), 40, 20);
    const auto with = Render(v, &table, cam, s).Download(BufferKind::kColor);
    s.gradient_volume = false;
    const auto without = Render(v, &table, cam, s).Download(BufferKind::kColor);
    VOLART_CHECK_CLOSE(with, without, (test::Tolerance{1e-4}));
}

TEST_CASE("swept occupancy covers the continuous sweep of the occupied bricks, and little more",
          "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {37, 29, 23};
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> values(g.VoxelCount(), 0.0f);
    for (auto& v : values) v = u(rng) < 0.002f ? 1.0f : 0.0f;
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
    const glm::ivec3 n = detail::BrickCounts(g.size);
    const Buffer occupancy = detail::OccupancyFromRange(v, "geo", 0.5f, 2.0f);
    const auto before = DownloadBytes(ctx, occupancy);
    for (int trial = 0; trial < 4; ++trial) {
        // Index units; up to about 4 bricks along each axis, either way.
        const glm::vec3 sweep(32 * u(rng) - 16, 32 * u(rng) - 16, trial == 0 ? 0.0f : 32 * u(rng) - 16);
        INFO("sweep " << sweep.x << " " << sweep.y << " " << sweep.z);
        const auto got = DownloadBytes(ctx, detail::SweepOccupancy(v, occupancy, sweep));
        const glm::dvec3 s = glm::dvec3(sweep) / double(detail::kBrickSize);
        // The max-norm distance from brick b to the segment c + [0, 1] s of occupied brick c,
        // densely sampled: < 1 means the moved cube overlaps c's (it must be marked); the kernel
        // may mark bricks up to 2 away (its pieces' boxes), no further.
        int missed = 0, extra = 0;
        for (int bz = 0; bz < n.z; ++bz)
            for (int by = 0; by < n.y; ++by)
                for (int bx = 0; bx < n.x; ++bx) {
                    double nearest = 1e9;
                    for (int c = 0; c < n.x * n.y * n.z; ++c) {
                        if (before[std::size_t(c)] != 0) continue;
                        const glm::dvec3 cb(c % n.x, (c / n.x) % n.y, c / (n.x * n.y));
                        for (int k = 0; k <= 400; ++k) {
                            const glm::dvec3 d = glm::dvec3(bx, by, bz) - cb - (k / 400.0) * s;
                            nearest = std::min(nearest, std::max({std::abs(d.x), std::abs(d.y),
                                                                  std::abs(d.z)}));
                        }
                    }
                    const bool marked = got[std::size_t(bx + n.x * (by + n.y * bz))] == 0;
                    missed += nearest < 0.99 && !marked;
                    extra += nearest >= 2.0 && marked;
                }
        CHECK(missed == 0);
        CHECK(extra == 0);
    }
}
