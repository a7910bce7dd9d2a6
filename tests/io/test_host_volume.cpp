// Tests of HostVolume and VolumeGeometry (types, index-to-space map, statistics, conversions) and
// of the atomic file writer every volart writer goes through.
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <stdexcept>

#include "atomic_file.hpp"
#include "compare.hpp"
#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/host_volume.hpp"

namespace volart {
namespace {

using test::MessageContains;
using test::TempDir;

TEST_CASE("VoxelTypeSize and VoxelTypeName cover every type", "[io][volume]") {
    const std::size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    const char* names[] = {"signed char", "unsigned char", "short", "unsigned short",
                           "int",         "unsigned int",  "float", "double"};
    for (int i = 0; i < 8; ++i) {
        CHECK(VoxelTypeSize(test::kAllVoxelTypes[i]) == sizes[i]);
        CHECK(std::string(VoxelTypeName(test::kAllVoxelTypes[i])) == names[i]);
    }
    CHECK_THROWS_AS(VoxelTypeSize(VoxelType(99)), InvalidArgument);
}

TEST_CASE("IndexToSpace is translate(origin) * axes * diag(spacing)", "[io][volume]") {
    VolumeGeometry g;
    g.size = {4, 5, 6};
    g.spacing = {0.5f, 2.0f, 3.0f};
    g.origin = {10.0f, -20.0f, 30.0f};
    g.axes = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1.0f, 2.0f, 3.0f) / 3.741657f));
    const glm::mat4 m = g.IndexToSpace();
    const glm::ivec3 index{3, 1, 4};
    const glm::vec3 want = g.origin + g.axes * (g.spacing * glm::vec3(index));
    const glm::vec4 got = m * glm::vec4(glm::vec3(index), 1.0f);
    VOLART_CHECK_CLOSE((std::vector<float>{got.x, got.y, got.z, got.w}),
                       (std::vector<float>{want.x, want.y, want.z, 1.0f}),
                       (test::Tolerance{1e-4, 1e-6}));
    CHECK(VolumeGeometry{}.IndexToSpace() == glm::mat4(1.0f));
}

TEST_CASE("ValueAt reads every type and checks the index", "[io][volume]") {
    HostVolume v;
    v.geometry.size = {2, 1, 1};
    v.type = VoxelType::kInt16;
    const std::int16_t values[] = {-1234, 32767};
    v.data.resize(sizeof values);
    std::memcpy(v.data.data(), values, sizeof values);
    CHECK(v.ValueAt(0) == -1234.0);
    CHECK(v.ValueAt(1) == 32767.0);
    CHECK_THROWS_AS(v.ValueAt(2), InvalidArgument);

    v.type = VoxelType::kUInt32;
    v.geometry.size = {1, 1, 1};
    const std::uint32_t big = 4000000000u;
    std::memcpy(v.data.data(), &big, 4);
    CHECK(v.ValueAt(0) == 4000000000.0);
}

TEST_CASE("Stats on a float volume with NaNs excludes and counts them", "[io][volume]") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    VolumeGeometry g;
    g.size = {7, 1, 1};
    const HostVolume v = HostVolume::FromFloat(g, {1.0f, nan, 3.0f, nan, -2.0f, nan, 4.0f});
    const ValueStats s = v.Stats();
    CHECK(s.nan_count == 3);
    CHECK(s.min == -2.0);
    CHECK(s.max == 4.0);
    CHECK(s.mean == Approx(1.5));

    g.size = {2, 1, 1};
    const ValueStats all_nan = HostVolume::FromFloat(g, {nan, nan}).Stats();
    CHECK(all_nan.nan_count == 2);
    CHECK(std::isnan(all_nan.min));
    CHECK(std::isnan(all_nan.mean));
}

TEST_CASE("Stats on integer and double volumes", "[io][volume]") {
    HostVolume v;
    v.geometry.size = {2, 2, 1};
    v.type = VoxelType::kUInt8;
    v.data = {std::byte(0), std::byte(255), std::byte(10), std::byte(15)};
    ValueStats s = v.Stats();
    CHECK(s.min == 0.0);
    CHECK(s.max == 255.0);
    CHECK(s.mean == 70.0);
    CHECK(s.nan_count == 0);

    v.type = VoxelType::kDouble;
    v.geometry.size = {2, 1, 1};
    const double values[] = {-1e300, std::numeric_limits<double>::quiet_NaN()};
    v.data.resize(sizeof values);
    std::memcpy(v.data.data(), values, sizeof values);
    s = v.Stats();
    CHECK(s.min == -1e300);
    CHECK(s.max == -1e300);
    CHECK(s.nan_count == 1);

    v.data.pop_back();
    CHECK_THROWS_AS(v.Stats(), InvalidArgument);
    CHECK_THROWS_AS(v.ToFloat(), InvalidArgument);
}

TEST_CASE("ToFloat converts every type and FromFloat round-trips", "[io][volume]") {
    HostVolume v;
    v.geometry.size = {3, 1, 1};
    v.type = VoxelType::kInt8;
    v.data = {std::byte(0x80), std::byte(0x7f), std::byte(0xff)};
    CHECK(v.ToFloat() == std::vector<float>{-128.0f, 127.0f, -1.0f});
    v.type = VoxelType::kUInt8;
    CHECK(v.ToFloat() == std::vector<float>{128.0f, 127.0f, 255.0f});

    VolumeGeometry g;
    g.size = {2, 3, 1};
    g.spacing = {1.0f, 2.0f, 3.0f};
    const std::vector<float> values{0.5f, -1.0f, 2.0f, 1e30f, -0.0f, 7.0f};
    const HostVolume f = HostVolume::FromFloat(g, values);
    CHECK(f.type == VoxelType::kFloat);
    CHECK(f.geometry.spacing == g.spacing);
    CHECK(f.data.size() == values.size() * 4);
    CHECK(f.ToFloat() == values);
}

TEST_CASE("FromFloat rejects a value count that does not match the geometry",
          "[io][volume][error]") {
    VolumeGeometry g;
    g.size = {2, 2, 2};
    REQUIRE_THROWS_MATCHES(HostVolume::FromFloat(g, std::vector<float>(7)), InvalidArgument,
                           MessageContains({"FromFloat", "7", "8"}));
    g.size = {0, 2, 2};
    CHECK_THROWS_AS(HostVolume::FromFloat(g, {}), InvalidArgument);
}

TEST_CASE("WriteFileAtomically writes through a temporary that keeps the extension",
          "[io][atomic]") {
    TempDir dir;
    const std::filesystem::path target = dir / "out.png";
    std::filesystem::path seen;
    WriteFileAtomically(target, [&](const std::filesystem::path& temp) {
        seen = temp;
        CHECK(temp.parent_path() == target.parent_path());
        CHECK(temp.extension() == ".png");
        CHECK(temp.filename().string().rfind(".out.png.partial-", 0) == 0);
        CHECK_FALSE(std::filesystem::exists(target));
        test::WriteFile(temp, "new");
    });
    CHECK(test::ReadFile(target) == "new");
    CHECK_FALSE(std::filesystem::exists(seen));
    CHECK(AtomicTempPath(target) != AtomicTempPath(target));
}

TEST_CASE("a killed writer's temporaries are removed by the next write into the folder",
          "[io][atomic][error]") {
    namespace fs = std::filesystem;
    TempDir dir;
    // Ours are ".out.nrrd.partial-MACHINE-PID-N.nrrd"; a process id above the system's largest
    // names no process.
    const std::string prefix = ".out.nrrd.partial-";
    const std::string ours = AtomicTempPath(dir / "out.nrrd").filename().string();
    REQUIRE(ours.rfind(prefix, 0) == 0);
    const std::string machine =
        ours.substr(prefix.size(), ours.find('-', prefix.size()) - prefix.size());
    CHECK(machine.size() == 16);
    long pid_max = 0;
    std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
    REQUIRE(pid_max > 0);
    const std::string dead = std::to_string(pid_max + 1), alive = std::to_string(::getpid());
    auto make = [&](const std::string& name) {
        test::WriteFile(dir / name, "partial");
        return dir / name;
    };
    const fs::path killed = make(prefix + machine + "-" + dead + "-0.nrrd");
    const fs::path killed_raw = make(prefix + machine + "-" + dead + "-1.raw");
    const fs::path live = make(prefix + machine + "-" + alive + "-0.nrrd");
    const fs::path elsewhere = make(prefix + "0123456789abcdef-" + dead + "-0.nrrd");
    const fs::path other = make(".other.nrrd.partial-" + machine + "-" + dead + "-0.nrrd");
    const fs::path unlike = make(prefix + machine + "-x" + dead + "-0.nrrd");
    CHECK(RemoveStrayTemporaries(dir.path()) == 3);
    for (const fs::path& gone : {killed, killed_raw, other}) {
        INFO(gone);
        CHECK_FALSE(fs::exists(gone));
    }
    for (const fs::path& kept : {live, elsewhere, unlike}) {
        INFO(kept);
        CHECK(fs::exists(kept));
    }
    // A write into the folder does it first, once a process.
    const fs::path killed_again = make(prefix + machine + "-" + dead + "-7.nrrd");
    const fs::path other_again = make(".other.nrrd.partial-" + machine + "-" + dead + "-1.nrrd");
    WriteFileAtomically(dir / "out.nrrd",
                        [](const fs::path& temp) { test::WriteFile(temp, "new"); });
    CHECK_FALSE(fs::exists(killed_again));
    CHECK_FALSE(fs::exists(other_again));
    for (const fs::path& kept : {live, elsewhere, unlike}) {
        INFO(kept);
        CHECK(fs::exists(kept));
    }
    CHECK(test::ReadFile(dir / "out.nrrd") == "new");
    const fs::path later = make(prefix + machine + "-" + dead + "-8.nrrd");
    WriteFileAtomically(dir / "second.nrrd",
                        [](const fs::path& temp) { test::WriteFile(temp, "2"); });
    CHECK(fs::exists(later));  // the folder was cleaned once already in this process
}

TEST_CASE("WriteFileAtomically leaves nothing behind when writing fails", "[io][atomic][error]") {
    TempDir dir;
    const std::filesystem::path target = dir / "keep.nrrd";
    test::WriteFile(target, "old");
    CHECK_THROWS_WITH(WriteFileAtomically(target,
                                          [&](const std::filesystem::path& temp) {
                                              test::WriteFile(temp, "partial");
                                              throw std::runtime_error("disk on fire");
                                          }),
                      "disk on fire");
    CHECK(test::ReadFile(target) == "old");
    CHECK(std::distance(std::filesystem::directory_iterator(dir.path()),
                        std::filesystem::directory_iterator()) == 1);

    // A writer that produced no file: the rename fails and names the target.
    REQUIRE_THROWS_MATCHES(
        WriteFileAtomically(dir / "never.nrrd", [](const std::filesystem::path&) {}), IoError,
        MessageContains({"never.nrrd"}));
    CHECK_FALSE(std::filesystem::exists(dir / "never.nrrd"));
}

TEST_CASE("WriteFilesAtomically changes no file when writing one of them fails",
          "[io][atomic][error]") {
    TempDir dir;
    const std::filesystem::path png = dir / "out.png", exr = dir / "out.exr";
    test::WriteFile(png, "old png");
    // The second file fails after the first is complete (the EXR of a render on a full disk).
    CHECK_THROWS_WITH(WriteFilesAtomically({png, exr},
                                           [&](const std::vector<std::filesystem::path>& temps) {
                                               test::WriteFile(temps[0], "new png");
                                               test::WriteFile(temps[1], "half an exr");
                                               throw std::runtime_error("disk full");
                                           }),
                      "disk full");
    CHECK(test::ReadFile(png) == "old png");
    CHECK_FALSE(std::filesystem::exists(exr));
    CHECK(std::distance(std::filesystem::directory_iterator(dir.path()),
                        std::filesystem::directory_iterator()) == 1);
    // Both complete: both in place, nothing else.
    WriteFilesAtomically({png, exr}, [&](const std::vector<std::filesystem::path>& temps) {
        CHECK_FALSE(std::filesystem::exists(exr));
        test::WriteFile(temps[0], "new png");
        test::WriteFile(temps[1], "new exr");
    });
    CHECK(test::ReadFile(png) == "new png");
    CHECK(test::ReadFile(exr) == "new exr");
    CHECK(std::distance(std::filesystem::directory_iterator(dir.path()),
                        std::filesystem::directory_iterator()) == 2);
}

}  // namespace
}  // namespace volart
