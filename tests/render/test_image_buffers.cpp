// Writing image buffers: PNG and multi-channel EXR read back through OpenImageIO, and failures that
// leave no file behind.
#include <OpenImageIO/imageio.h>

#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/image.hpp"

using namespace volart;

namespace {

ImageBuffers RandomBuffers(std::mt19937& rng, int w, int h) {
    Context& ctx = test::TestContext();
    ImageBuffers img(ctx, w, h);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (BufferKind k : {BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                         BufferKind::kShade, BufferKind::kMask}) {
        std::vector<float> v(std::size_t(w) * h * BufferChannels(k));
        for (auto& x : v) x = u(rng);
        ctx.Write(img.Add(k), v.data(), v.size() * sizeof(float));
    }
    return img;
}

std::vector<float> ReadAll(const std::filesystem::path& path, OIIO::ImageSpec* spec) {
    auto in = OIIO::ImageInput::open(path.string());
    REQUIRE(in);
    *spec = in->spec();
    std::vector<float> pixels(std::size_t(spec->width) * spec->height * spec->nchannels);
    REQUIRE(in->read_image(0, 0, 0, spec->nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    return pixels;
}

std::size_t FilesIn(const std::filesystem::path& dir) {
    return std::size_t(std::distance(std::filesystem::directory_iterator(dir), {}));
}

}  // namespace

TEST_CASE("the EXR holds every buffer as named float channels", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    const ImageBuffers img = RandomBuffers(rng, 13, 7);
    WriteExr(dir / "all.exr", img);
    OIIO::ImageSpec spec;
    const auto pixels = ReadAll(dir / "all.exr", &spec);
    const std::vector<std::string> names = {"R",   "G",   "B",   "A",     "Z",
                                            "N.X", "N.Y", "N.Z", "shade", "mask"};
    REQUIRE(spec.nchannels == 10);
    int column = 0;
    for (BufferKind k : img.Kinds()) {
        const auto want = img.Download(k);
        const int nc = BufferChannels(k);
        for (int c = 0; c < nc; ++c, ++column) {
            // OpenEXR files list channels alphabetically; find ours by name.
            const int at = spec.channelindex(names[column]);
            REQUIRE(at >= 0);
            std::vector<float> got, expect;
            for (std::size_t p = 0; p < std::size_t(13 * 7); ++p) {
                got.push_back(pixels[p * 10 + at]);
                expect.push_back(want[p * nc + c]);
            }
            INFO("channel " << names[column]);
            VOLART_CHECK_CLOSE(got, expect, test::Tolerance{});
        }
    }
    CHECK(FilesIn(dir.path()) == 1);  // no temporary file left
    // No time of writing in the header: the same buffers give the same bytes.
    CHECK(spec.get_string_attribute("DateTime").empty());
}

TEST_CASE("the PNG holds the colour buffer in 8 bits", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    const ImageBuffers img = RandomBuffers(rng, 9, 11);
    WritePng(dir / "c.png", img);
    OIIO::ImageSpec spec;
    const auto pixels = ReadAll(dir / "c.png", &spec);
    REQUIRE(spec.nchannels == 3);
    const auto rgba = img.Download(BufferKind::kColor);
    std::vector<float> want;
    for (std::size_t p = 0; p < 99; ++p)
        for (int c = 0; c < 3; ++c) want.push_back(rgba[p * 4 + c]);
    VOLART_CHECK_CLOSE(pixels, want, (test::Tolerance{0.5 / 255 + 1e-6}));
}

TEST_CASE("a failed image write names the file and leaves nothing behind", "[error]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    const ImageBuffers img = RandomBuffers(rng, 4, 4);
    CHECK_THROWS_AS(WritePng(dir / "missing-folder" / "x.png", img), Error);
    CHECK_THROWS_WITH(WriteExr(dir / "x.unknown-format", img),
                      Catch::Matchers::Contains("x.unknown-format"));
    CHECK(FilesIn(dir.path()) == 0);
    CHECK_THROWS_AS(ImageBuffers(test::TestContext(), 0, 5), InvalidArgument);
    CHECK_THROWS_AS(ParseBufferKind("colour"), InvalidArgument);
}
