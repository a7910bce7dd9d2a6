// The image filters (include/volart/image_passes.hpp: Blur, Posterize, Composite, Sobel, Unsharp,
// Adjust) against the reference on random images of odd sizes, and their bad parameters and
// missing buffers.
#include "tests/reference/image_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// Random colour, shade, normal and curvature (5 channels) buffers; some tones beyond [0, 1] and
// one NaN.
ImageBuffers RandomImage(Context& ctx, std::mt19937& rng, int w, int h) {
    ImageBuffers img(ctx, w, h);
    std::uniform_real_distribution<float> u(-0.2f, 1.2f);
    for (BufferKind k :
         {BufferKind::kColor, BufferKind::kShade, BufferKind::kNormal, BufferKind::kCurvature}) {
        std::vector<float> v(std::size_t(w) * h * BufferChannels(k));
        for (auto& x : v) x = u(rng);
        if (k == BufferKind::kShade) v[v.size() / 2] = NAN;
        ctx.Write(img.Add(k), v.data(), v.size() * sizeof(float));
    }
    return img;
}

}  // namespace

TEST_CASE("image filters match the reference on random images", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    // 613 wide: the blur's work-groups away from the row's ends read their taps unclamped.
    for (glm::ivec2 size :
         {glm::ivec2(1, 1), glm::ivec2(37, 23), glm::ivec2(5, 61), glm::ivec2(613, 9)}) {
        const int w = size.x, h = size.y;
        INFO("size " << w << "x" << h);
        for (BufferKind k : {BufferKind::kColor, BufferKind::kNormal}) {
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const float sigma = 0.3f + 4.0f * float(rng() % 1000) / 1000.0f;
            const auto want = ref::Blurred(w, h, BufferChannels(k), img.Download(k), sigma);
            ApplyBlur(img, Blur{k, sigma});
            INFO("blur " << BufferName(k) << " sigma " << sigma);
            VOLART_CHECK_CLOSE(img.Download(k), want, (test::Tolerance{1e-5, 1e-5}));
        }
        for (BufferKind k : {BufferKind::kColor, BufferKind::kShade, BufferKind::kNormal,
                             BufferKind::kCurvature}) {
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const int levels = 2 + int(rng() % 7);
            auto want = img.Download(k);
            ref::Posterized(want, BufferChannels(k),
                            k == BufferKind::kColor ? 3 : BufferChannels(k), levels);
            ApplyPosterize(img, Posterize{k, levels});
            INFO("posterize " << BufferName(k) << " levels " << levels);
            VOLART_CHECK_CLOSE(img.Download(k), want, test::Tolerance{});
        }
        for (auto mode : {Composite::Mode::kMultiply, Composite::Mode::kScreen}) {
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const float amount = float(rng() % 1000) / 1000.0f;
            // shade into colour (one channel into three of four), colour into normal (three of
            // four channels into three), shade into curvature (one into five)
            for (auto [source, target] : {std::pair{BufferKind::kShade, BufferKind::kColor},
                                          std::pair{BufferKind::kColor, BufferKind::kNormal},
                                          std::pair{BufferKind::kShade, BufferKind::kCurvature}}) {
                auto want = img.Download(target);
                const int tones = target == BufferKind::kColor ? 3 : BufferChannels(target);
                ref::Composited(want, BufferChannels(target), tones, img.Download(source),
                                BufferChannels(source), mode, amount);
                ApplyComposite(img, Composite{mode, source, target, amount});
                INFO("composite " << BufferName(source) << " into " << BufferName(target));
                VOLART_CHECK_CLOSE(img.Download(target), want, (test::Tolerance{1e-6, 1e-6}));
            }
        }
        {
            // over: shade's coverage of a colour laid over the colour and the normal
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const float amount = float(rng() % 1000) / 1000.0f;
            const glm::vec3 color(float(rng() % 100) / 99.0f, 0.25f, 1.0f);
            for (BufferKind target : {BufferKind::kColor, BufferKind::kNormal}) {
                auto want = img.Download(target);
                ref::Composited(want, BufferChannels(target), 3, img.Download(BufferKind::kShade),
                                1, Composite::Mode::kOver, amount, color);
                ApplyComposite(img, Composite{Composite::Mode::kOver, BufferKind::kShade, target,
                                              amount, color});
                INFO("composite over into " << BufferName(target));
                VOLART_CHECK_CLOSE(img.Download(target), want, (test::Tolerance{1e-6, 1e-6}));
            }
        }
        for (BufferKind k : {BufferKind::kColor, BufferKind::kShade, BufferKind::kNormal}) {
            const int tones = k == BufferKind::kColor ? 3 : BufferChannels(k);
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            INFO("buffer " << BufferName(k));
            {
                auto edges = ref::SobelEdges(w, h, BufferChannels(k), tones, img.Download(k));
                ApplySobel(img, Sobel{k});
                VOLART_CHECK_CLOSE(img.Download(BufferKind::kEdge), edges,
                                   (test::Tolerance{1e-5, 1e-5}));
            }
            {
                Unsharp u{k, 0.3f + 3.0f * float(rng() % 1000) / 1000.0f,
                          5.0f * float(rng() % 1000) / 1000.0f,
                          0.2f * float(rng() % 1000) / 1000.0f};
                INFO("unsharp sigma " << u.sigma << " amount " << u.amount << " threshold "
                                      << u.threshold);
                auto want = img.Download(k);
                ref::Unsharpened(w, h, BufferChannels(k), tones, want, u);
                ApplyUnsharp(img, u);
                // A value within the blur's float error of the threshold may go either way.
                const auto got = img.Download(k);
                std::size_t off = 0;
                for (std::size_t i = 0; i < got.size(); ++i)
                    off += !(std::abs(got[i] - want[i]) <= 1e-4f * (1.0f + std::abs(want[i]))) &&
                           !(std::isnan(got[i]) && std::isnan(want[i]));
                CHECK(off <= got.size() / 500);
            }
        }
        // Adjust takes buffers of any channels: curvature's five are all tones.
        for (BufferKind k : {BufferKind::kColor, BufferKind::kShade, BufferKind::kNormal,
                             BufferKind::kCurvature}) {
            const int tones = k == BufferKind::kColor ? 3 : BufferChannels(k);
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            INFO("buffer " << BufferName(k));
            {
                Adjust a{k, float(rng() % 1000) / 1000.0f - 0.5f,
                         2.0f * float(rng() % 1000) / 1000.0f, 2.0f * float(rng() % 1000) / 1000.0f,
                         rng() % 4 == 0 ? 1.0f : 0.3f + 2.0f * float(rng() % 1000) / 1000.0f};
                INFO("adjust " << a.brightness << " " << a.contrast << " " << a.saturation << " "
                               << a.gamma);
                auto want = img.Download(k);
                std::vector<double> before;
                ref::Adjusted(want, BufferChannels(k), tones, a, &before);
                ApplyAdjust(img, a);
                // The kernel's tone before the gamma carries the rounding of its float sums (a
                // few ulps of terms up to 2: kToneError), which the gamma turns into a relative
                // error 1/gamma times as large as the tone's own: near 0 that dominates (seed
                // 4062604437: a tone of 1.5e-6 came out 0.7 % off).
                constexpr double kToneError = 1e-6;
                const auto got = img.Download(k);
                std::size_t off = 0, first = 0;
                for (std::size_t i = 0; i < got.size(); ++i) {
                    const double magnified =
                        before[i] > 0 ? std::abs(want[i]) / a.gamma * kToneError / before[i] : 0;
                    const bool close = std::abs(double(got[i]) - want[i]) <=
                                           1e-5 * (1 + std::abs(want[i])) + magnified ||
                                       (std::isnan(got[i]) && std::isnan(want[i]));
                    if (!close && off++ == 0) first = i;
                }
                INFO(off << " floats off; first at " << first << ": got " << got[first] << ", want "
                         << want[first] << ", tone before the gamma " << before[first]);
                CHECK(off == 0);
            }
        }
    }
}

TEST_CASE("bad image filters and missing buffers are named", "[error]") {
    Context& ctx = test::TestContext();
    ImageBuffers img(ctx, 3, 3);
    img.Add(BufferKind::kColor);
    CHECK_THROWS_WITH(ApplyBlur(img, Blur{BufferKind::kColor, 0.0f}),
                      Contains("blur: sigma must be 0.3 to 32 pixels"));
    CHECK_THROWS_WITH(ApplyBlur(img, Blur{BufferKind::kColor, NAN}), Contains("sigma"));
    CHECK_THROWS_WITH(ApplyBlur(img, Blur{BufferKind::kDepth, 1.0f}),
                      Contains("blur: the image has no 'depth' buffer"));
    CHECK_THROWS_WITH(ApplyPosterize(img, Posterize{BufferKind::kColor, 1}),
                      Contains("levels must be 2 to 256"));
    CHECK_THROWS_WITH(ApplyComposite(img, Composite{}), Contains("no 'shade' buffer"));
    img.Add(BufferKind::kNormal);
    CHECK_THROWS_WITH(
        ApplyComposite(img, Composite{Composite::Mode::kMultiply, BufferKind::kNormal,
                                      BufferKind::kColor, 1.0f}),
        Contains("the source 'normal' has 3 channels"));
    CHECK_THROWS_WITH(
        ApplyComposite(img, Composite{Composite::Mode::kScreen, BufferKind::kColor,
                                      BufferKind::kColor, 1.0f}),
        Contains("source and target are the same buffer"));
    CHECK_THROWS_WITH(
        ApplyComposite(img, Composite{Composite::Mode::kScreen, BufferKind::kColor,
                                      BufferKind::kNormal, 2.0f}),
        Contains("amount must be in [0, 1]"));
    img.Add(BufferKind::kShade);
    CHECK_THROWS_WITH(ApplyComposite(img, Composite{Composite::Mode::kOver, BufferKind::kNormal,
                                                    BufferKind::kColor, 1.0f}),
                      Contains("over lays a one-channel coverage, and 'normal' has 3 channels"));
    CHECK_THROWS_WITH(ApplyComposite(img, Composite{Composite::Mode::kOver,
                                                    BufferKind::kShade,
                                                    BufferKind::kColor,
                                                    1.0f,
                                                    {2.0f, 0.0f, 0.0f}}),
                      Contains("color must be a colour"));
    img.Add(BufferKind::kCurvature);
    CHECK_THROWS_WITH(ApplyComposite(img, Composite{Composite::Mode::kOver, BufferKind::kShade,
                                                    BufferKind::kCurvature, 1.0f}),
                      Contains("over lays a colour (3 channels), and 'curvature' has 5"));
    CHECK_THROWS_WITH(ApplySobel(img, Sobel{BufferKind::kDepth}),
                      Contains("sobel: the image has no 'depth'"));
    CHECK_THROWS_WITH(ApplySobel(img, Sobel{BufferKind::kCurvature}), Contains("1 to 4"));
    CHECK_THROWS_WITH(ApplyUnsharp(img, Unsharp{BufferKind::kColor, 40.0f}),
                      Contains("unsharp: sigma"));
    CHECK_THROWS_WITH(ApplyUnsharp(img, Unsharp{BufferKind::kColor, 1.0f, -1.0f}),
                      Contains("amount"));
    CHECK_THROWS_WITH(ApplyUnsharp(img, Unsharp{BufferKind::kColor, 1.0f, 1.0f, NAN}),
                      Contains("threshold"));
    CHECK_THROWS_WITH(ApplyAdjust(img, Adjust{BufferKind::kColor, 2.0f}), Contains("brightness"));
    CHECK_THROWS_WITH(ApplyAdjust(img, Adjust{BufferKind::kColor, 0.0f, 1.0f, 1.0f, 0.0f}),
                      Contains("gamma"));
}
