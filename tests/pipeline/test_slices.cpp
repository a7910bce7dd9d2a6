// Slice stacks: folders of TIFF and PNG slices and multi-page TIFFs, written here with
// OpenImageIO from random voxels, read back voxel for voxel; natural order; bad stacks refused
// naming the file; a scene's "slices" source.
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <fstream>

#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/scene.hpp"
#include "volart/slices.hpp"

using namespace volart;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// Random voxels of one type, `channels` values a pixel.
template <class T>
std::vector<T> RandomPixels(std::mt19937& rng, std::size_t count) {
    std::vector<T> v(count);
    std::uniform_int_distribution<int> d(0, 60000);
    for (auto& x : v) x = T(d(rng) % (std::is_same_v<T, std::uint8_t> ? 256 : 65536));
    return v;
}

// Writes pages (each w x h x channels of `format`) as one image file, multi-page if several.
void WriteImage(const fs::path& path, int w, int h, int channels, OIIO::TypeDesc format,
                const std::vector<const void*>& pages) {
    auto out = OIIO::ImageOutput::create(path.string());
    REQUIRE(out);
    const OIIO::ImageSpec spec(w, h, channels, format);
    std::vector<OIIO::ImageSpec> specs(pages.size(), spec);
    if (pages.size() > 1) {
        REQUIRE(out->supports("multiimage"));
        REQUIRE(out->open(path.string(), int(specs.size()), specs.data()));
    } else {
        REQUIRE(out->open(path.string(), spec));
    }
    for (std::size_t p = 0; p < pages.size(); ++p) {
        if (p > 0) REQUIRE(out->open(path.string(), spec, OIIO::ImageOutput::AppendSubimage));
        REQUIRE(out->write_image(format, pages[p]));
    }
    REQUIRE(out->close());
}

}  // namespace

TEST_CASE("slice stacks read voxel for voxel, in natural order", "[pipeline]") {
    VOLART_SEEDED_RNG(rng);
    test::TempDir dir;
    const int w = 7 + int(rng() % 9), h = 5 + int(rng() % 9), n = 12;
    // 16-bit grey TIFFs named so that plain sorting would misorder them (s10 before s2).
    const fs::path folder = dir.path() / "tiff";
    fs::create_directories(folder);
    const auto voxels = RandomPixels<std::uint16_t>(rng, std::size_t(w * h * n));
    for (int k = 0; k < n; ++k)
        WriteImage(folder / ("s" + std::to_string(k + 1) + ".tif"), w, h, 1, OIIO::TypeDesc::UINT16,
                   {voxels.data() + std::size_t(k * w * h)});
    WriteImage(folder / ".hidden.tif", w, h, 1, OIIO::TypeDesc::UINT16, {voxels.data()});
    std::ofstream(folder / "notes.txt") << "not a slice";
    const auto files = SliceFiles(folder);
    REQUIRE(files.size() == std::size_t(n));
    CHECK(files[1].filename() == "s2.tif");
    CHECK(files[9].filename() == "s10.tif");
    const HostVolume v = ReadSliceStack(folder, {{0.5f, 0.5f, 2.0f}, {1, 2, 3}, 0});
    CHECK(v.type == VoxelType::kUInt16);
    CHECK(v.geometry.size == glm::ivec3(w, h, n));
    CHECK(v.geometry.spacing == glm::vec3(0.5f, 0.5f, 2.0f));
    CHECK(v.geometry.origin == glm::vec3(1, 2, 3));
    REQUIRE(v.data.size() == voxels.size() * 2);
    CHECK(std::memcmp(v.data.data(), voxels.data(), v.data.size()) == 0);

    // One multi-page TIFF, and the green channel of 8-bit RGB PNGs, give the same layouts.
    const auto rgb = RandomPixels<std::uint8_t>(rng, std::size_t(w * h * 3 * n));
    std::vector<const void*> pages;
    for (int k = 0; k < n; ++k) pages.push_back(voxels.data() + std::size_t(k * w * h));
    WriteImage(dir.path() / "stack.tiff", w, h, 1, OIIO::TypeDesc::UINT16, pages);
    const HostVolume paged = ReadSliceStack(dir.path() / "stack.tiff");
    CHECK(paged.geometry.size == glm::ivec3(w, h, n));
    CHECK(paged.data == v.data);
    const fs::path png = dir.path() / "png";
    fs::create_directories(png);
    for (int k = 0; k < n; ++k)
        WriteImage(png / ("img_" + std::string(k < 10 ? "0" : "") + std::to_string(k) + ".png"), w,
                   h, 3, OIIO::TypeDesc::UINT8, {rgb.data() + std::size_t(k * w * h * 3)});
    const HostVolume green = ReadSliceStack(png, {{1, 1, 1}, {0, 0, 0}, 1});
    CHECK(green.type == VoxelType::kUInt8);
    bool same = green.data.size() == std::size_t(w * h * n);
    for (std::size_t i = 0; same && i < green.data.size(); ++i)
        same = std::to_integer<std::uint8_t>(green.data[i]) == rgb[3 * i + 1];
    CHECK(same);

    // Half-float TIFFs (OpenImageIO converts, volart reads the file's type): channel 1 of two,
    // exact in half.
    const fs::path half = dir.path() / "half";
    fs::create_directories(half);
    std::vector<float> halves(std::size_t(w * h * 2 * n));
    for (auto& x : halves) x = float(int(rng() % 4096) - 2048) / 64.0f;
    for (int k = 0; k < n; ++k) {
        const fs::path path = half / ("h" + std::to_string(k) + ".tif");
        auto out = OIIO::ImageOutput::create(path.string());
        REQUIRE(out);
        REQUIRE(out->open(path.string(), OIIO::ImageSpec(w, h, 2, OIIO::TypeDesc::HALF)));
        REQUIRE(
            out->write_image(OIIO::TypeDesc::FLOAT, halves.data() + std::size_t(k * w * h * 2)));
        REQUIRE(out->close());
    }
    const HostVolume second = ReadSliceStack(half, {{1, 1, 1}, {0, 0, 0}, 1});
    CHECK(second.type == VoxelType::kFloat);
    REQUIRE(second.data.size() == std::size_t(w * h * n) * sizeof(float));
    std::vector<float> got(std::size_t(w * h * n)), want(got.size());
    std::memcpy(got.data(), second.data.data(), second.data.size());
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = halves[2 * i + 1];
    CHECK(got == want);
}

TEST_CASE("bad slice stacks are refused, naming the file", "[pipeline][error]") {
    test::TempDir dir;
    const std::vector<std::uint16_t> a(6 * 4, 7), b(5 * 4, 7);
    const std::vector<float> f(6 * 4, 0.5f);
    const auto stack = [&](const std::string& name) {
        fs::create_directories(dir.path() / name);
        WriteImage(dir.path() / name / "a1.tif", 6, 4, 1, OIIO::TypeDesc::UINT16, {a.data()});
        return dir.path() / name;
    };
    const fs::path sizes = stack("sizes");
    WriteImage(sizes / "a2.tif", 5, 4, 1, OIIO::TypeDesc::UINT16, {b.data()});
    CHECK_THROWS_WITH(ReadSliceStack(sizes),
                      Contains("a2.tif: is 5 x 4, the first slice") && Contains("one size"));
    const fs::path types = stack("types");
    WriteImage(types / "a2.tif", 6, 4, 1, OIIO::TypeDesc::FLOAT, {f.data()});
    CHECK_THROWS_WITH(ReadSliceStack(types),
                      Contains("a2.tif: has pixels of type float") && Contains("one type"));
    const fs::path one = stack("one");
    CHECK_THROWS_WITH(ReadSliceStack(one, {{1, 1, 1}, {0, 0, 0}, 2}),
                      Contains("a1.tif: has 1 channels, not channel 2"));
    CHECK_THROWS_WITH(ReadSliceStack(one, {{1, 0, 1}, {0, 0, 0}, 0}),
                      Contains("spacing must be positive"));
    fs::create_directories(dir.path() / "empty");
    CHECK_THROWS_AS(ReadSliceStack(dir.path() / "empty"), IoError);
    CHECK_THROWS_WITH(ReadSliceStack(dir.path() / "empty"), Contains("no slice files"));
    std::ofstream(one / "a2.tif") << "not a TIFF";
    CHECK_THROWS_AS(ReadSliceStack(one), IoError);
    CHECK_THROWS_WITH(ReadSliceStack(one), Contains("a2.tif: cannot read it as an image"));
    // tests/io/data/huge_claim.webp: 63 bytes that OpenImageIO's WebP reader (tried when the PNG
    // reader refuses them) takes for a 12663 x 14457 image (fuzz_image): refused before the
    // 183 MB of voxels are allocated.
    fs::create_directories(dir.path() / "claims");
    fs::copy_file(VOLART_SOURCE_DIR "/tests/io/data/huge_claim.webp",
                  dir.path() / "claims" / "a1.png");
    CHECK_THROWS_WITH(ReadSliceStack(dir.path() / "claims"),
                      Contains("a corrupt header: the slices claim 12663 x 14457 x 1 voxels"));
    // tests/io/data/huge_chunk.png: 300 bytes whose tEXt chunk says 1.8 GB, which libpng would
    // allocate (fuzz_image).
    fs::create_directories(dir.path() / "chunk");
    fs::copy_file(VOLART_SOURCE_DIR "/tests/io/data/huge_chunk.png",
                  dir.path() / "chunk" / "a.png");
    CHECK_THROWS_WITH(ReadSliceStack(dir.path() / "chunk"),
                      Contains("a corrupt PNG: chunk 'tEXt' says 1768713312 bytes"));
    // tests/io/data/wide_row.exr, named .tif (fuzz_image): OpenImageIO's EXR reader takes it for
    // 2097408 x 1 pixels of 8 channels, and read channel 0 of them through 256 scanlines, 2.1 GB.
    fs::create_directories(dir.path() / "row");
    fs::copy_file(VOLART_SOURCE_DIR "/tests/io/data/wide_row.exr", dir.path() / "row" / "a.tif");
    CHECK_THROWS_WITH(ReadSliceStack(dir.path() / "row"),
                      Contains("a.tif: reading its pixels failed"));
}

TEST_CASE("a scene's slices source renders as the same volume from a NRRD", "[pipeline]") {
    // The ball of a procedure, written as slices, then rendered from them.
    test::TempDir dir;
    const int n = 16;
    std::vector<float> ball(std::size_t(n * n * n));
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                ball[std::size_t((z * n + y) * n + x)] =
                    glm::length(glm::vec3(x, y, z) - 7.5f) < 5.0f ? 1.0f : 0.0f;
    fs::create_directories(dir.path() / "ball");
    for (int z = 0; z < n; ++z)
        WriteImage(dir.path() / "ball" / ("z" + std::to_string(z) + ".tif"), n, n, 1,
                   OIIO::TypeDesc::FLOAT, {ball.data() + std::size_t(z * n * n)});
    const std::string scene = R"({
      "volumes": { "ball": { "slices": "ball", "spacing": [1, 1, 2], "origin": [0, 0, 0] } },
      "transfer_functions": { "t": { "color": [[0, 1, 1, 1]], "opacity": [[0, 0], [1, 1]] } },
      "objects": { "ball": { "volume": "ball" } },
      "render": { "object": "ball", "transfer_function": "t", "width": 16, "height": 16 } })";
    const Scene s = ParseScene(scene, dir.path(), "slices.json");
    REQUIRE(s.volumes.at("ball").slices);
    const Volume v = ModelScene(test::TestContext(), s, "ball");
    CHECK(v.geometry().size == glm::ivec3(n, n, n));
    CHECK(v.geometry().spacing == glm::vec3(1, 1, 2));
    CHECK(v.DownloadHost("geo").ToFloat() == ball);
    CHECK_THROWS_WITH(ParseScene(R"({ "volumes": { "b": { "slices": "x", "spacing": [1, 0, 1] } },
                                      "objects": {}, "render": { "object": "b" } })",
                                 dir.path(), "bad.json"),
                      Contains("volumes.b.spacing: spacings must be positive"));
}
