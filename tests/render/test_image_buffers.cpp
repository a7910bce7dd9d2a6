// Writing image buffers: PNG and multi-channel EXR read back through OpenImageIO, and failures that
// leave no file behind.
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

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
    // The system's reason, not only OpenImageIO's "could not open".
    CHECK_THROWS_WITH(
        WritePng(dir / "missing-folder" / "x.png", img),
        Catch::Matchers::Contains("x.png: cannot create the file: No such file or directory"));
    CHECK_THROWS_WITH(WriteExr(dir / "x.unknown-format", img),
                      Catch::Matchers::Contains("x.unknown-format"));
    CHECK(FilesIn(dir.path()) == 0);
    CHECK_THROWS_AS(ImageBuffers(test::TestContext(), 0, 5), InvalidArgument);
    CHECK_THROWS_WITH(
        ImageBuffers(test::TestContext(), 65536, 65536),
        Catch::Matchers::Contains("65536 x 65536 pixels is too large: at most 429496729 pixels"));
    CHECK_NOTHROW(ImageBuffers(test::TestContext(), 20000, 20000));  // allocates nothing yet
    CHECK_THROWS_AS(ParseBufferKind("colour"), InvalidArgument);
}

TEST_CASE("ReadExr gives back every buffer and the view WriteExr stored", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    Context& ctx = test::TestContext();
    ImageBuffers img = RandomBuffers(rng, 17, 5);
    std::vector<float> curvature(std::size_t(17) * 5 * 5);
    for (auto& v : curvature) v = float(rng() % 1000) / 7.0f - 70.0f;
    ctx.Write(img.Add(BufferKind::kCurvature), curvature.data(), curvature.size() * sizeof(float));
    std::vector<float> depth = img.Download(BufferKind::kDepth);
    depth[3] = INFINITY;  // nothing hit there
    ctx.Write(img.Add(BufferKind::kDepth), depth.data(), depth.size() * sizeof(float));
    ImageView view;
    view.perspective = false;
    view.pixel = 0.37f;
    view.right = glm::normalize(glm::vec3(0.3f, 0.9f, -0.1f));
    view.up = glm::normalize(glm::vec3(-0.2f, 0.1f, 1.0f));
    img.set_view(view);
    WriteExr(dir / "all.exr", img);
    const ImageBuffers back = ReadExr(ctx, dir / "all.exr");
    REQUIRE(back.width() == 17);
    REQUIRE(back.height() == 5);
    REQUIRE(back.Kinds() == img.Kinds());
    for (BufferKind k : img.Kinds()) {
        INFO("buffer " << BufferName(k));
        CHECK(back.Download(k) == img.Download(k));
    }
    CHECK(!back.view().perspective);
    CHECK(back.view().pixel == 0.37f);
    CHECK(back.view().right == view.right);
    CHECK(back.view().up == view.up);
}

TEST_CASE("ReadExr reads half, mixed and integer channels as floats", "[io]") {
    // volart reads the file's own types and converts them (image_io/oiio_module.cpp).
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    Context& ctx = test::TestContext();
    const int w = 5 + int(rng() % 40), h = 1 + int(rng() % 6);
    std::vector<float> rgba(std::size_t(w * h * 4));
    for (auto& x : rgba) x = float(rng() % 65536) / 65535.0f;
    const auto write = [&](const std::string& name, OIIO::TypeDesc format,
                           std::vector<OIIO::TypeDesc> channels, const std::vector<float>& pixels) {
        OIIO::ImageSpec spec(w, h, 4, format);
        spec.channelformats = std::move(channels);
        auto out = OIIO::ImageOutput::create((dir / name).string());
        REQUIRE(out);
        REQUIRE(out->open((dir / name).string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        REQUIRE(out->close());
    };
    // 16-bit integers: k / 65535 for each stored k.
    write("rgba.tif", OIIO::TypeDesc::UINT16, {}, rgba);
    VOLART_CHECK_CLOSE(ReadExr(ctx, dir / "rgba.tif").Download(BufferKind::kColor), rgba,
                       (test::Tolerance{1e-6, 1e-6}));
    // Half and float channels in one EXR, each at its own type: values exact in half.
    for (auto& x : rgba) x = std::round(x * 1024.0f) / 1024.0f;
    const OIIO::TypeDesc f = OIIO::TypeDesc::FLOAT, half = OIIO::TypeDesc::HALF;
    write("mixed.exr", f, {half, f, half, f}, rgba);
    OIIO::ImageSpec spec;
    ReadAll(dir / "mixed.exr", &spec);
    REQUIRE(spec.channelformats.size() == 4);  // the file keeps its mixed types
    CHECK(ReadExr(ctx, dir / "mixed.exr").Download(BufferKind::kColor) == rgba);
}

TEST_CASE("ReadExr names what is wrong with a file", "[error]") {
    test::TempDir dir;
    Context& ctx = test::TestContext();
    using Catch::Matchers::Contains;
    auto write = [&](const std::string& name, std::vector<std::string> channels, float value) {
        OIIO::ImageSpec spec(3, 2, int(channels.size()), OIIO::TypeDesc::FLOAT);
        spec.channelnames = channels;
        std::vector<float> pixels(6 * channels.size(), 0.5f);
        pixels.back() = value;
        auto out = OIIO::ImageOutput::create((dir / name).string());
        REQUIRE(out);
        REQUIRE(out->open((dir / name).string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        REQUIRE(out->close());
    };
    write("part.exr", {"R", "G", "B", "A", "N.X", "N.Z"}, 0.5f);
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "part.exr"),
                      Contains("part of the 'normal' buffer: no channel N.Y"));
    write("nan.exr", {"Z", "shade"}, NAN);
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "nan.exr"),
                      Contains("channel shade is NaN at pixel (2, 1)"));
    write("other.exr", {"Y", "foo"}, 0.0f);
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "other.exr"), Contains("holds none of volart's buffers"));
    { std::ofstream(dir / "junk.exr") << "not an image"; }
    CHECK_THROWS_AS(ReadExr(ctx, dir / "junk.exr"), IoError);
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "missing.exr"), Contains("missing.exr"));
    // Colour without alpha is opaque.
    write("rgb.exr", {"R", "G", "B"}, 0.25f);
    const ImageBuffers rgb = ReadExr(ctx, dir / "rgb.exr");
    const auto color = rgb.Download(BufferKind::kColor);
    CHECK(color[3] == 1.0f);
    CHECK(color[5 * 4 + 2] == 0.25f);
    // An attribute whose size runs past the end of the file (OpenEXR itself would allocate it):
    // the size of the first attribute, after the magic number, the version and its two names.
    {
        std::ifstream file(dir / "rgb.exr", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
        const std::size_t at = 8 + std::strlen(bytes.c_str() + 8) + 1;
        const std::size_t size_at = at + std::strlen(bytes.c_str() + at) + 1;
        const std::int32_t huge = 2016813106;
        std::memcpy(&bytes[size_at], &huge, 4);
        std::ofstream(dir / "huge.exr", std::ios::binary) << bytes;
    }
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "huge.exr"), Contains("a corrupt OpenEXR header") &&
                                                          Contains("says 2016813106 bytes") &&
                                                          Contains("huge.exr"));
    // OpenEXR reads a known type's value by the type's layout, not by the size the file gives: a
    // compression of 2 bytes would make it read the next attribute from the second.
    {
        std::ifstream file(dir / "rgb.exr", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
        const std::string field("compression\0compression\0", 24);
        const std::size_t at = bytes.find(field);
        REQUIRE(at != std::string::npos);
        const std::int32_t two = 2;
        std::memcpy(&bytes[at + field.size()], &two, 4);
        bytes.insert(at + field.size() + 5, 1, '\0');
        std::ofstream(dir / "long.exr", std::ios::binary) << bytes;
    }
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "long.exr"),
                      Contains("attribute 'compression' of type compression says 2 bytes, and its "
                               "type has 1 bytes"));
    // tests/io/data/short_chlist.exr (fuzz_image): its channel list ends at byte 39 of the 151 it
    // says, where OpenEXR read the next attribute: a string whose size said 1.9 GB.
    std::filesystem::copy_file(VOLART_SOURCE_DIR "/tests/io/data/short_chlist.exr",
                               dir / "short.exr");
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "short.exr"),
                      Contains("attribute 'channels' of type chlist says 151 bytes, and data after "
                               "its last channel"));
    // tests/io/data/huge_claim.webp: 63 bytes that OpenImageIO's WebP reader takes for a 12663 x
    // 14457 image of 4 channels (fuzz_image): refused before 2.9 GB of floats are allocated.
    std::filesystem::copy_file(VOLART_SOURCE_DIR "/tests/io/data/huge_claim.webp",
                               dir / "claims.exr");
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "claims.exr"),
                      Contains("a corrupt header: it claims 12663 x 14457 pixels of 4 channels"));
    // tests/io/data/wide_strip.tif: 191 bytes that OpenImageIO's TIFF reader takes for 26483 x 4
    // pixels of 129 32-bit channels, whose conversion to float went through 256 scanlines, 3.5 GB
    // (fuzz_image; the fuzz corpus keeps it as tiff_wide_strip, under a 2 GB malloc limit).
    std::filesystem::copy_file(VOLART_SOURCE_DIR "/tests/io/data/wide_strip.tif",
                               dir / "strip.exr");
    CHECK_THROWS_WITH(ReadExr(ctx, dir / "strip.exr"), Contains("reading its pixels failed"));
}

TEST_CASE("the PNG shows a one-channel buffer as grey", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    const ImageBuffers img = RandomBuffers(rng, 6, 4);
    WritePng(dir / "shade.png", img, BufferKind::kShade);
    OIIO::ImageSpec spec;
    const auto pixels = ReadAll(dir / "shade.png", &spec);
    const auto shade = img.Download(BufferKind::kShade);
    std::vector<float> want;
    for (float s : shade)
        for (int c = 0; c < 3; ++c) want.push_back(s);
    VOLART_CHECK_CLOSE(pixels, want, (test::Tolerance{0.5 / 255 + 1e-6}));
    CHECK_THROWS_WITH(WritePng(dir / "n.png", img, BufferKind::kNormal),
                      Catch::Matchers::Contains("not 'normal'"));
}
