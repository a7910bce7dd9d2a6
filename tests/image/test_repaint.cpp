// f_repaint (include/volart/image_passes.hpp, Repaint) against its reference on random buffers of
// odd sizes (a bowl of depth with holes and a step, a random tone, random curvature directions);
// the blue-noise priorities; more ink where the tone is darker; and the errors.
#include <numeric>

#include "host/image/blue_noise.hpp"
#include "tests/reference/repaint_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

struct RandomBuffers {
    int w, h;
    std::vector<float> depth, shade, curvature;
};

RandomBuffers MakeBuffers(std::mt19937& rng, int w, int h) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    RandomBuffers b{w, h, {}, {}, {}};
    b.depth.resize(std::size_t(w) * h);
    b.shade.resize(b.depth.size());
    b.curvature.resize(b.depth.size() * 5);
    const float fx = 0.1f + 0.3f * u(rng), fy = 0.1f + 0.3f * u(rng);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            float z =
                80.0f + 0.03f * float((x - w / 2) * (x - w / 2)) + 0.05f * float(y * y) / 3.0f;
            if (x > 2 * w / 3) z += 20.0f;  // a jump
            if (u(rng) < 0.03f || (x - w / 4) * (x - w / 4) + (y - h / 4) * (y - h / 4) < 9)
                z = INFINITY;
            b.depth[i] = z;
            // A smooth tone over [-0.2, 1.2] (clamped by the pass) with a little noise.
            b.shade[i] =
                0.5f + 0.7f * std::sin(fx * float(x)) * std::cos(fy * float(y)) + 0.05f * u(rng);
            const glm::vec3 t =
                glm::normalize(glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f));
            for (int c = 0; c < 3; ++c) b.curvature[i * 5 + 2 + c] = t[c];
            b.curvature[i * 5] = u(rng);
            b.curvature[i * 5 + 1] = -u(rng);
        }
    return b;
}

ImageBuffers Upload(Context& ctx, const RandomBuffers& b, const ImageView& view) {
    ImageBuffers img(ctx, b.w, b.h);
    ctx.Write(img.Add(BufferKind::kDepth), b.depth.data(), b.depth.size() * sizeof(float));
    ctx.Write(img.Add(BufferKind::kShade), b.shade.data(), b.shade.size() * sizeof(float));
    ctx.Write(img.Add(BufferKind::kCurvature), b.curvature.data(),
              b.curvature.size() * sizeof(float));
    img.set_view(view);
    return img;
}

// The share of pixels whose ink differs by more than `tol`.
double ShareOff(const std::vector<float>& got, const std::vector<float>& want, float tol) {
    REQUIRE(got.size() == want.size());
    std::size_t off = 0;
    for (std::size_t i = 0; i < got.size(); ++i) off += std::fabs(got[i] - want[i]) > tol;
    return double(off) / double(got.size());
}

double Mean(const std::vector<float>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

}  // namespace

TEST_CASE("repaint matches the reference on random buffers", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    ImageView view;
    view.right = glm::normalize(glm::vec3(1.0f, 0.2f, -0.1f));
    view.up = glm::normalize(glm::cross(glm::vec3(0.1f, 0.3f, 1.0f), view.right));
    using S = Repaint::Style;
    using D = Repaint::Direction;
    const std::vector<std::pair<S, D>> kinds = {{S::kPenAndInk, D::kFixed},
                                                {S::kPenAndInk, D::kDepthIsolines},
                                                {S::kPenAndInk, D::kCurvature},
                                                {S::kStipple, D::kFixed}};
    for (glm::ivec2 size : {glm::ivec2(1, 1), glm::ivec2(61, 37), glm::ivec2(23, 71)}) {
        const RandomBuffers b = MakeBuffers(rng, size.x, size.y);
        for (const auto& [style, direction] : kinds) {
            Repaint r;
            r.style = style;
            r.direction = direction;
            // A right angle keeps a fixed direction's positions exact; curved fields take any.
            r.angle = direction == D::kFixed ? 90.0f * float(rng() % 4) : 360.0f * u(rng);
            r.spacing = 1.5f + 4.0f * u(rng);
            r.length = 2.0f + 30.0f * u(rng);
            r.width = 0.5f + 2.5f * u(rng);
            r.darkness = 0.3f + 0.7f * u(rng);
            r.density = 0.5f + 1.5f * u(rng);
            r.gamma = 0.5f + 2.0f * u(rng);
            r.max_jump = 0.01f + 0.1f * u(rng);
            r.paper = {u(rng), u(rng), u(rng)};
            r.ink = {u(rng), u(rng), u(rng)};
            r.seed = std::uint32_t(rng());
            INFO(size.x << "x" << size.y << " style " << int(style) << " direction "
                        << int(direction) << " angle " << r.angle << " spacing " << r.spacing
                        << " length " << r.length << " width " << r.width << " seed " << r.seed);
            ImageBuffers img = Upload(ctx, b, view);
            ApplyRepaint(img, r);
            const auto want = ref::Repaint({b.w, b.h, b.depth, b.shade, &b.curvature, view}, r);
            const auto ink = img.Download(BufferKind::kInk);
            if (direction == D::kFixed) {
                // Exact positions: only the fixed-point rounding of -log(1 - ink) may differ.
                VOLART_CHECK_CLOSE(ink, want.ink, (test::Tolerance{2e-3}));
                VOLART_CHECK_CLOSE(img.Download(BufferKind::kColor), want.color,
                                   (test::Tolerance{2e-3}));
            } else {
                // A streamline is a chain of pixel decisions: a last-bit difference (a fused
                // multiply-add on the device) may move one a pixel. Few pixels may differ, and
                // the ink overall must agree.
                CHECK(ShareOff(ink, want.ink, 0.05f) <= 0.02);
                CHECK(std::fabs(Mean(ink) - Mean(want.ink)) <= 0.01 + 0.02 * Mean(want.ink));
            }
        }
    }
}

TEST_CASE("repaint is deterministic and inks dark tones more", "[kernel]") {
    Context& ctx = test::TestContext();
    const int w = 240, h = 64;
    RandomBuffers b{w, h, std::vector<float>(std::size_t(w) * h, 50.0f), {}, {}};
    b.shade.resize(b.depth.size());
    // Three bands of tone, left to right: dark, middle, light.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            b.shade[std::size_t(y) * w + x] = x < w / 3 ? 0.1f : x < 2 * w / 3 ? 0.5f : 0.9f;
    b.curvature.assign(b.depth.size() * 5, 0.0f);
    for (auto style : {Repaint::Style::kPenAndInk, Repaint::Style::kStipple}) {
        INFO("style " << int(style));
        Repaint r;
        r.style = style;
        r.direction = Repaint::Direction::kFixed;
        r.angle = 30.0f;
        r.spacing = 3.0f;
        ImageBuffers first = Upload(ctx, b, ImageView{});
        ApplyRepaint(first, r);
        ImageBuffers second = Upload(ctx, b, ImageView{});
        ApplyRepaint(second, r);
        const auto ink = first.Download(BufferKind::kInk);
        CHECK(ink == second.Download(BufferKind::kInk));
        // The ink laid down (-log(1 - ink) adds up where strokes cross) in the middle half of
        // each band, away from strokes that cross into it: the tone asks 0.9, 0.5 and 0.1.
        double band[3] = {0, 0, 0};
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (std::abs(x % (w / 3) - w / 6) < w / 12)
                    band[x * 3 / w] -=
                        std::log(1.0 - std::min(ink[std::size_t(y) * w + x], 0.999f));
        INFO("ink in the bands " << band[0] << " " << band[1] << " " << band[2]);
        CHECK(band[0] > 1.5 * band[1]);
        CHECK(band[1] > 1.5 * band[2]);
        // Another seed draws elsewhere.
        r.seed = 2;
        ImageBuffers other = Upload(ctx, b, ImageView{});
        ApplyRepaint(other, r);
        CHECK(ink != other.Download(BufferKind::kInk));
    }
}

TEST_CASE("repaint's priorities are blue noise", "[kernel]") {
    const std::vector<float>& ranks = detail::BlueNoiseRanks();
    const int m = detail::kBlueNoiseSize, n = m * m;
    REQUIRE(ranks.size() == std::size_t(n));
    // A permutation of 0, 1/n, ..., (n - 1)/n.
    std::vector<float> sorted = ranks;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) REQUIRE(sorted[std::size_t(i)] == float(i) / float(n));
    // The points under a threshold keep apart: white noise puts some of them side by side (the
    // nearest pair of 5 % of 4096 random points is almost surely 1 apart); blue noise spaces them
    // at least 2.5 apart, of an ideal 4.5 (wrapping around: the mask tiles).
    for (auto [share, apart] : {std::pair{0.02, 4.0}, std::pair{0.05, 2.5}, std::pair{0.1, 2.0}}) {
        std::vector<glm::ivec2> points;
        for (int i = 0; i < n; ++i)
            if (ranks[std::size_t(i)] < share) points.push_back({i % m, i / m});
        double nearest = 1e9;
        for (std::size_t a = 0; a < points.size(); ++a)
            for (std::size_t c = a + 1; c < points.size(); ++c) {
                const glm::ivec2 d = glm::abs(points[a] - points[c]);
                const int dx = std::min(d.x, m - d.x), dy = std::min(d.y, m - d.y);
                nearest = std::min(nearest, std::sqrt(double(dx * dx + dy * dy)));
            }
        INFO("share " << share << ": nearest pair " << nearest << " apart");
        CHECK(nearest >= apart);
    }
    CHECK(detail::BlueNoiseOffset(1) != detail::BlueNoiseOffset(2));
}

TEST_CASE("repaint names missing buffers and impossible parameters", "[error]") {
    Context& ctx = test::TestContext();
    ImageBuffers img(ctx, 8, 8);
    img.Add(BufferKind::kDepth);
    CHECK_THROWS_WITH(ApplyRepaint(img, Repaint{}), Contains("needs the 'shade' buffer"));
    img.Add(BufferKind::kShade);
    Repaint r;
    r.direction = Repaint::Direction::kCurvature;
    CHECK_THROWS_WITH(ApplyRepaint(img, r), Contains("needs the 'curvature' buffer"));
    auto bad = [&](auto change, const char* what) {
        Repaint p;
        change(p);
        CHECK_THROWS_WITH(ApplyRepaint(img, p), Contains(what));
    };
    bad([](Repaint& p) { p.spacing = 0.5f; }, "spacing");
    bad([](Repaint& p) { p.length = NAN; }, "length");
    bad([](Repaint& p) { p.width = 0.0f; }, "width");
    bad([](Repaint& p) { p.darkness = 1.5f; }, "darkness");
    bad([](Repaint& p) { p.density = -1.0f; }, "density");
    bad([](Repaint& p) { p.gamma = INFINITY; }, "gamma");
    bad([](Repaint& p) { p.max_jump = 0.0f; }, "max_jump");
    bad([](Repaint& p) { p.angle = NAN; }, "angle");
    bad([](Repaint& p) { p.ink = {2.0f, 0.0f, 0.0f}; }, "ink");
}
