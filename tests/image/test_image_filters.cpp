// The image filters (include/volart/image_passes.hpp: Blur, Posterize, Composite) against the
// reference on random images of odd sizes, and their bad parameters and missing buffers.
#include "tests/reference/image_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// Random colour, shade and normal buffers; some tones beyond [0, 1] and one NaN.
ImageBuffers RandomImage(Context& ctx, std::mt19937& rng, int w, int h) {
    ImageBuffers img(ctx, w, h);
    std::uniform_real_distribution<float> u(-0.2f, 1.2f);
    for (BufferKind k : {BufferKind::kColor, BufferKind::kShade, BufferKind::kNormal}) {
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
    for (glm::ivec2 size : {glm::ivec2(1, 1), glm::ivec2(37, 23), glm::ivec2(5, 61)}) {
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
        for (BufferKind k : {BufferKind::kColor, BufferKind::kShade}) {
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const int levels = 2 + int(rng() % 7);
            auto want = img.Download(k);
            ref::Posterized(want, BufferChannels(k), k == BufferKind::kColor ? 3 : 1, levels);
            ApplyPosterize(img, Posterize{k, levels});
            INFO("posterize " << BufferName(k) << " levels " << levels);
            VOLART_CHECK_CLOSE(img.Download(k), want, test::Tolerance{});
        }
        for (auto mode : {Composite::Mode::kMultiply, Composite::Mode::kScreen}) {
            ImageBuffers img = RandomImage(ctx, rng, w, h);
            const float amount = float(rng() % 1000) / 1000.0f;
            // shade into colour (one channel into three), colour into normal (matching channels)
            for (auto [source, target] : {std::pair{BufferKind::kShade, BufferKind::kColor},
                                          std::pair{BufferKind::kColor, BufferKind::kNormal}}) {
                auto want = img.Download(target);
                ref::Composited(want, BufferChannels(target), 3, img.Download(source),
                                BufferChannels(source), mode, amount);
                ApplyComposite(img, Composite{mode, source, target, amount});
                INFO("composite " << BufferName(source) << " into " << BufferName(target));
                VOLART_CHECK_CLOSE(img.Download(target), want, (test::Tolerance{1e-6, 1e-6}));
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
}
