// Tests of the OpenVDB writer and reader (vdb.hpp): a round trip of a volume object's channels
// through WriteVdb and ReadVdb, a cross-check both ways with Debian's python3-openvdb
// (vdb_cases.py writes files with known grids for ReadVdb, and checks what WriteVdb wrote), and
// the errors: not a VDB file, no float grid, an empty grid, a grid that is not there.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compare.hpp"
#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"
#include "volart/vdb.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using test::MessageContains;
using test::TempDir;

using Channels = std::vector<std::pair<std::string, HostVolume>>;

// Rotated axes, non-uniform spacing and an origin away from 0.
VolumeGeometry Placed(glm::ivec3 size) {
    VolumeGeometry g;
    g.size = size;
    g.spacing = {0.5f, 1.25f, 2.0f};
    g.origin = {-12.5f, 3.0f, 104.25f};
    g.axes = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, -2, 0.5f))));
    return g;
}

// Random values of both signs, about half of them exactly 0 (the background, not stored).
HostVolume RandomChannel(const VolumeGeometry& g, std::mt19937& random) {
    std::uniform_real_distribution<float> value(-1.0f, 2.0f);
    std::vector<float> values(g.VoxelCount());
    for (float& v : values) v = random() % 2 ? value(random) : 0.0f;
    return HostVolume::FromFloat(g, std::move(values));
}

Channels Object(const VolumeGeometry& g, std::uint32_t seed,
                std::vector<std::string> names = {"geo", "opacity", "red", "green", "blue",
                                                  "stroke"}) {
    std::mt19937 random(seed);
    Channels channels;
    for (const std::string& name : names) channels.emplace_back(name, RandomChannel(g, random));
    return channels;
}

std::vector<double> Values(const HostVolume& v) {
    std::vector<double> out(v.geometry.VoxelCount());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = v.ValueAt(i);
    return out;
}

std::vector<double> Matrix(const glm::mat4& m) {
    std::vector<double> out;
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) out.push_back(m[c][r]);
    }
    return out;
}

const VdbGridInfo& FindGrid(const std::vector<VdbGridInfo>& grids, const std::string& name) {
    for (const VdbGridInfo& g : grids) {
        if (g.name == name) return g;
    }
    FAIL("no grid " << name);
    return grids.front();
}

TEST_CASE("VDB: a volume object round-trips through WriteVdb and ReadVdb", "[io][vdb]") {
    TempDir dir;
    const std::uint32_t seed = test::FreshSeed();
    INFO("seed " << seed << " (replay with VOLART_TEST_SEED)");
    for (const glm::ivec3 size :
         {glm::ivec3(1, 1, 1), glm::ivec3(13, 7, 22), glm::ivec3(40, 3, 9)}) {
        INFO("size " << size.x << " " << size.y << " " << size.z);
        Channels channels = Object(Placed(size), seed);
        // Non-zero corners, so the active box is the whole grid and the geometry comes back as
        // written.
        for (auto& [name, volume] : channels) {
            float* v = reinterpret_cast<float*>(volume.data.data());
            v[0] = 1.0f;
            v[volume.geometry.VoxelCount() - 1] = -3.0f;
        }
        const fs::path path = dir / "object.vdb";
        WriteVdb(path, channels, {{"volart_command", "test"}});
        const std::vector<VdbGridInfo> grids = ReadVdbGrids(path);
        std::vector<std::string> names;
        for (const VdbGridInfo& g : grids) names.push_back(g.name);
        CHECK(names == std::vector<std::string>{"color", "density", "geo", "stroke"});  // by name
        CHECK(FindGrid(grids, "density").grid_class == "fog volume");
        CHECK(FindGrid(grids, "density").volart_channel == "opacity");
        CHECK(FindGrid(grids, "color").type == "vec3s");
        CHECK(FindGrid(grids, "color").volart_channel == "red green blue");
        CHECK(FindGrid(grids, "geo").type == "float");
        for (const auto& [channel, grid] : {std::pair<std::string, std::string>{"geo", "geo"},
                                            {"opacity", "density"},
                                            {"stroke", "stroke"}}) {
            INFO("channel " << channel << ", grid " << grid);
            // (clang 14 lets no lambda capture a structured binding)
            const HostVolume& want =
                std::find_if(channels.begin(), channels.end(), [&, name = channel](auto& c) {
                    return c.first == name;
                })->second;
            const VdbFile file = ReadVdb(path, grid);
            CHECK(file.grid == grid);
            CHECK(file.index_min == glm::ivec3(0));
            REQUIRE(file.volume.type == VoxelType::kFloat);
            REQUIRE(file.volume.geometry.size == size);
            CHECK(Values(file.volume) == Values(want));  // exact
            VOLART_CHECK_CLOSE(Matrix(file.volume.geometry.IndexToSpace()),
                               Matrix(want.geometry.IndexToSpace()), (test::Tolerance{1e-4, 1e-6}));
            test::CheckGeometry(file.volume.geometry, want.geometry);
            // Only the non-zero voxels are stored.
            std::size_t nonzero = 0;
            for (double v : Values(want)) nonzero += v != 0.0;
            CHECK(FindGrid(file.grids, grid).active_voxels == nonzero);
        }
        // "density" by default, also through ReadVolumeFile's dispatch; else the first float
        // grid by name.
        CHECK(ReadVdb(path).grid == "density");
        CHECK(Values(ReadVolumeFile(path)) == Values(channels[1].second));
        WriteVdb(path, {channels[5], channels[0]});
        CHECK(ReadVdb(path).grid == "geo");
    }
}

TEST_CASE("VDB: a grid whose active voxels do not start at 0 is placed by its box", "[io][vdb]") {
    TempDir dir;
    VolumeGeometry g = Placed({6, 5, 4});
    std::vector<float> values(g.VoxelCount(), 0.0f);
    const glm::ivec3 lo(1, 2, 1), hi(4, 3, 2);
    values[std::size_t(lo.x + 6 * (lo.y + 5 * lo.z))] = 2.5f;
    values[std::size_t(hi.x + 6 * (hi.y + 5 * hi.z))] = -0.5f;
    WriteVdb(dir / "a.vdb", {{"geo", HostVolume::FromFloat(g, values)}});
    const VdbFile file = ReadVdb(dir / "a.vdb");
    CHECK(file.index_min == lo);
    REQUIRE(file.volume.geometry.size == hi - lo + 1);
    const std::vector<double> got = Values(file.volume);
    CHECK(got.front() == 2.5);
    CHECK(got.back() == -0.5);
    CHECK(std::count(got.begin(), got.end(), 0.0) == std::ptrdiff_t(got.size() - 2));
    const glm::vec4 want = g.IndexToSpace() * glm::vec4(glm::vec3(lo), 1.0f);
    VOLART_CHECK_CLOSE(test::Flatten(file.volume.geometry.origin), test::Flatten(glm::vec3(want)),
                       (test::Tolerance{1e-5, 1e-6}));
}

// ----- the python3-openvdb cross-check -----

std::vector<float> ReadFloats(const fs::path& path) {
    const std::string bytes = test::ReadFile(path);
    std::vector<float> values(bytes.size() / sizeof(float));
    std::memcpy(values.data(), bytes.data(), values.size() * sizeof(float));
    return values;
}

void WriteFloats(const fs::path& path, const HostVolume& volume) {
    test::WriteFile(path, test::AsString(volume.data));
}

int RunPeer(const std::string& arguments, const TempDir& dir) {
    const std::string command =
        test::Quote(VOLART_PYTHON3) + " " + test::Quote(VOLART_VDB_CASES) + " " + arguments;
    const int status = test::Run(command, dir / "python.log");
    UNSCOPED_INFO(command << "\n" << test::ReadFile(dir / "python.log"));
    return status;
}

TEST_CASE("VDB: tiles, far root children and half floats pass the layout walk", "[io][vdb]") {
    TempDir dir;
    REQUIRE(RunPeer("write " + test::Quote(dir.path()) + " 1", dir) == 0);
    const std::vector<VdbGridInfo> grids = ReadVdbGrids(dir / "shapes.vdb");
    REQUIRE(grids.size() == 2);
    const VdbGridInfo& tiles = FindGrid(grids, "tiles");
    CHECK(tiles.active_voxels == 301ull * 201 * 161 + 3);
    CHECK(tiles.bbox_min == glm::ivec3(-70, 0, -4000));
    CHECK(tiles.bbox_max == glm::ivec3(5000, 300, 260));
    const VdbFile half = ReadVdb(dir / "shapes.vdb", "half");
    REQUIRE(half.volume.geometry.size == glm::ivec3(31, 21, 21));
    const std::vector<double> values = Values(half.volume);
    const auto at = [&](int i, int j, int k) { return values[(std::size_t(k) * 21 + j) * 31 + i]; };
    CHECK(at(0, 0, 0) == 0.25);
    CHECK(at(3, 3, 3) == 7.0);
    CHECK(at(30, 3, 3) == -1.5);
    CHECK(at(25, 3, 3) == 0.0);
}

TEST_CASE("VDB: files python3-openvdb writes read to its values and transform", "[io][vdb]") {
    TempDir dir;
    const std::uint32_t seed = test::FreshSeed();
    std::printf("vdb_cases.py seed %u (replay with VOLART_TEST_SEED)\n", seed);
    INFO("vdb_cases.py seed " << seed << " (replay with VOLART_TEST_SEED)");
    REQUIRE(RunPeer("write " + test::Quote(dir.path()) + " " + std::to_string(seed), dir) == 0);
    for (const std::string grid : {"", "density", "temperature"}) {
        const std::string name = grid.empty() ? "density" : grid;  // the default
        INFO("grid '" << grid << "'");
        const VdbFile file = ReadVdb(dir / "peer.vdb", grid);
        CHECK(file.grid == name);
        std::ifstream side(dir / (name + ".txt"));
        glm::ivec3 lo, hi;
        side >> lo.x >> lo.y >> lo.z >> hi.x >> hi.y >> hi.z;
        std::vector<double> corners(12);  // world of index 0, x, y, z
        for (double& c : corners) side >> c;
        REQUIRE(side.good());
        CHECK(file.index_min == lo);
        REQUIRE(file.volume.geometry.size == hi - lo + 1);
        CHECK(Values(file.volume) == Values(HostVolume::FromFloat(
                                         file.volume.geometry, ReadFloats(dir / (name + ".f32")))));
        // The peer's index -> world map, at the box's first voxel and one step along each axis.
        const glm::dvec3 origin(corners[0], corners[1], corners[2]);
        glm::dmat4 m(1.0);
        for (int a = 0; a < 3; ++a) {
            m[a] = glm::dvec4(
                glm::dvec3(corners[std::size_t(3 + 3 * a)], corners[std::size_t(4 + 3 * a)],
                           corners[std::size_t(5 + 3 * a)]) -
                    origin,
                0.0);
        }
        m[3] = glm::dvec4(origin + glm::dmat3(m) * glm::dvec3(lo), 1.0);
        VOLART_CHECK_CLOSE(Matrix(file.volume.geometry.IndexToSpace()), Matrix(glm::mat4(m)),
                           (test::Tolerance{1e-5, 1e-6}));
        CHECK(FindGrid(file.grids, "color").type == "vec3s");
        CHECK(FindGrid(file.grids, "density").grid_class == "fog volume");
    }
}

TEST_CASE("VDB: python3-openvdb reads what WriteVdb wrote", "[io][vdb]") {
    TempDir dir;
    const std::uint32_t seed = test::FreshSeed();
    INFO("seed " << seed << " (replay with VOLART_TEST_SEED)");
    const Channels channels = Object(Placed({9, 14, 5}), seed);
    WriteVdb(dir / "volart.vdb", channels,
             {{"creator", "volart test"}, {"volart_command", "test_vdb"}});
    std::ofstream expected(dir / "expected.txt");
    const auto line = [&](const std::string& grid, const std::string& grid_class,
                          const std::string& channel) {
        expected << grid << " " << grid_class << " " << channel << " 9 14 5";
        for (double v : Matrix(channels.front().second.geometry.IndexToSpace())) {
            char text[32];
            std::snprintf(text, sizeof text, " %.9g", v);
            expected << text;
        }
        expected << "\n";
    };
    line("geo", "unknown", "geo");
    line("density", "fog+volume", "opacity");  // '+' for ' '
    line("stroke", "unknown", "stroke");
    line("color", "unknown", "red+green+blue");
    expected.close();
    for (const auto& [name, volume] : channels) WriteFloats(dir / (name + ".f32"), volume);
    CHECK(RunPeer("check " + test::Quote(dir / "volart.vdb") + " " + test::Quote(dir.path()),
                  dir) == 0);
}

// ----- errors -----

template <class Error>
void RequireError(const fs::path& path, const std::string& grid, std::vector<std::string> parts) {
    parts.push_back(path.filename().string());
    REQUIRE_THROWS_MATCHES(ReadVdb(path, grid), Error, MessageContains(parts));
}

TEST_CASE("VDB: files that are not OpenVDB or lack a readable grid name the problem",
          "[io][vdb][error]") {
    TempDir dir;
    test::WriteFile(dir / "text.vdb", "this is not a VDB file\n");
    RequireError<IoError>(dir / "text.vdb", "", {"not an OpenVDB file", "this is "});
    REQUIRE_THROWS_MATCHES(ReadVolumeFile(dir / "text.vdb"), IoError,
                           MessageContains({"not an OpenVDB file"}));
    test::WriteFile(dir / "short.vdb", "VDB");
    RequireError<IoError>(dir / "short.vdb", "", {"not an OpenVDB file"});
    RequireError<IoError>(dir / "missing.vdb", "", {"cannot open"});
    // OpenVDB's magic number and then garbage.
    test::WriteFile(dir / "garbage.vdb", std::string(" BDV\0\0\0\0", 8) + std::string(64, 'x'));
    // A known version, then garbage: OpenVDB itself reads no grids from it, without an error.
    test::WriteFile(dir / "truncated.vdb",
                    std::string(" BDV\0\0\0\0\xe0\0\0\0", 12) + std::string(20, '\x7f'));
    RequireError<IoError>(dir / "truncated.vdb", "",
                          {"a corrupt OpenVDB file", "the header's UUID", "more than the 11 left"});
    RequireError<IoError>(dir / "garbage.vdb", "", {"file format version 2021161080"});

    REQUIRE(RunPeer("write " + test::Quote(dir.path()) + " 1", dir) == 0);
    RequireError<IoError>(dir / "only_vec3.vdb", "",
                          {"no float grid", "'color' (vec3s)", "'mask' (bool)"});
    RequireError<Unsupported>(dir / "only_vec3.vdb", "color", {"'color'", "vec3s", "only float"});
    RequireError<IoError>(dir / "peer.vdb", "pressure",
                          {"no grid named 'pressure'", "'density' (float)", "'temperature'"});
    RequireError<IoError>(dir / "empty.vdb", "", {"grid 'density' is empty", "no active voxels"});
}

// `bytes` with the 32-bit value after the first `after` replaced by `value`.
std::string Patched(std::string bytes, const std::string& after, std::uint32_t value,
                    std::size_t skip = 0) {
    const std::size_t at = bytes.find(after);
    REQUIRE(at != std::string::npos);
    std::memcpy(&bytes[at + after.size() + skip], &value, sizeof value);
    return bytes;
}

std::string LengthPrefixed(const std::string& text) {
    const std::uint32_t n = std::uint32_t(text.size());
    return std::string(reinterpret_cast<const char*>(&n), 4) + text;
}

TEST_CASE("VDB: corrupt lengths, counts and offsets are refused before OpenVDB reads them",
          "[io][vdb][error]") {
    // OpenVDB 10 takes them as they are: a name length of 1.6 GB made io::File::open allocate it.
    TempDir dir;
    const VolumeGeometry g = Placed({6, 5, 4});
    WriteVdb(dir / "good.vdb", Object(g, 3, {"density"}), {{"source", "test"}});
    const std::string good = test::ReadFile(dir / "good.vdb");
    REQUIRE(ReadVdb(dir / "good.vdb").grid == "density");
    const auto check = [&](const std::string& name, const std::string& bytes,
                           std::vector<std::string> parts) {
        test::WriteFile(dir / name, bytes);
        parts.insert(parts.begin(), "a corrupt OpenVDB file");
        RequireError<IoError>(dir / name, "", parts);
        REQUIRE_THROWS_MATCHES(ReadVdbGrids(dir / name), IoError, MessageContains(parts));
    };
    // The grid descriptor's name: its length first, then "density".
    const std::string name = LengthPrefixed("density");
    check("name.vdb", Patched(good, LengthPrefixed("source"), 0x60000000u, 0),
          {"the file's metadata entry 0's type name", "more than the"});
    {
        std::string bytes = good;
        const std::size_t at = bytes.find(name);
        REQUIRE(at != std::string::npos);
        const std::uint32_t huge = 0x60000000u;
        std::memcpy(&bytes[at], &huge, 4);
        check("descriptor.vdb", bytes, {"grid descriptor 0's name takes", "bytes, more than the"});
    }
    // The file metadata's string value says 2 GB.
    check("value.vdb",
          Patched(good, LengthPrefixed("source") + LengthPrefixed("string"), 0x7fffffffu),
          {"the file's metadata 'source' takes", "bytes, more than the"});
    // A typed value whose size disagrees with its type (OpenVDB would read 8 and go on).
    check("typed.vdb",
          Patched(good, LengthPrefixed("file_voxel_count") + LengthPrefixed("int64"), 9u),
          {"'file_voxel_count' of type int64 says 9 bytes; the type holds 8"});
    // The grid's end offset, the third 64-bit offset after its three strings, past the file.
    check("offsets.vdb",
          Patched(good, name + LengthPrefixed("Tree_float_5_4_3") + LengthPrefixed(""), 0x7fffffffu,
                  16),
          {"in grid 'density', the offsets", "are not in order"});
    // The header's grid-offsets flag cleared: a streamed file.
    std::string streamed = good;
    streamed[20] = 0;
    test::WriteFile(dir / "streamed.vdb", streamed);
    RequireError<Unsupported>(dir / "streamed.vdb", "", {"a streamed OpenVDB file", "io::File"});
    // Every truncation of the good file is refused with volart's error, none is read.
    for (std::size_t n = 0; n < good.size(); n += 97) {
        test::WriteFile(dir / "cut.vdb", good.substr(0, n));
        REQUIRE_THROWS_AS(ReadVdb(dir / "cut.vdb"), Error);
    }
}

TEST_CASE("VDB: a float tree's compressed chunks must fit the values they hold",
          "[io][vdb][error]") {
    // OpenVDB 10's bloscFromStream copies a plain chunk of its stored size into the leaf's
    // buffer, whatever the buffer's size: a heap overflow from a corrupt file (fuzz_vdb).
    TempDir dir;
    WriteVdb(dir / "good.vdb", Object(Placed({6, 5, 4}), 5, {"geo"}));
    const std::string good = test::ReadFile(dir / "good.vdb");
    // The file's last chunk, the leaf's values: its 64-bit size, then that many bytes to the end.
    std::size_t at = good.size() - 8;
    for (; at > 0; --at) {
        std::int64_t stored = 0;
        std::memcpy(&stored, &good[at], 8);
        if (stored > 0 && std::uint64_t(stored) == good.size() - at - 8) break;
    }
    REQUIRE(at > 0);
    const auto with = [&](std::int64_t stored) {
        std::string bytes = good;
        std::memcpy(&bytes[at], &stored, 8);
        test::WriteFile(dir / "chunk.vdb", bytes);
        return dir / "chunk.vdb";
    };
    REQUIRE_THROWS_MATCHES(ReadVdb(with(-(1 << 20))), IoError,
                           MessageContains({"a corrupt OpenVDB file", "'geo'", "tree",
                                            "a plain chunk of 1048576 bytes for"}));
    REQUIRE_THROWS_MATCHES(ReadVdb(with(std::int64_t(1) << 40)), IoError,
                           MessageContains({"a corrupt OpenVDB file", "leaf values", "more than"}));
    // Any 32-bit word of the file set to a large value (or, every other word, to 0) is read or
    // refused with volart's error: never a crash, a hang or a sanitizer report (this suite runs
    // under ASan in CI).
    for (std::size_t i = 0; i + 4 <= good.size(); i += 4) {
        const std::uint32_t value = i % 8 ? 0u : 0x7fffffffu;
        std::string bytes = good;
        std::memcpy(&bytes[i], &value, 4);
        test::WriteFile(dir / "word.vdb", bytes);
        try {
            ReadVdbGrids(dir / "word.vdb");
            ReadVdb(dir / "word.vdb");
        } catch (const Error&) {
        }
    }
}

TEST_CASE("VDB: WriteVdb refuses channels it cannot write", "[io][vdb][error]") {
    TempDir dir;
    const VolumeGeometry g = Placed({3, 4, 5});
    const fs::path path = dir / "out.vdb";
    REQUIRE_THROWS_MATCHES(WriteVdb(path, {}), InvalidArgument, MessageContains({"no channels"}));
    Channels clash = Object(g, 1, {"opacity", "density"});
    REQUIRE_THROWS_MATCHES(WriteVdb(path, clash), InvalidArgument,
                           MessageContains({"'density'", "second grid"}));
    Channels other = Object(g, 1, {"geo", "opacity"});
    other[1].second.geometry.spacing.x = 2.0f;
    REQUIRE_THROWS_MATCHES(WriteVdb(path, other), InvalidArgument,
                           MessageContains({"'opacity'", "geometry"}));
    Channels typed = Object(g, 1, {"geo"});
    typed[0].second.type = VoxelType::kInt32;
    REQUIRE_THROWS_MATCHES(WriteVdb(path, typed), InvalidArgument,
                           MessageContains({"'geo'", "int"}));
    CHECK(!fs::exists(path));
    CHECK(fs::is_empty(dir.path()));  // no temporary file left
}

}  // namespace
}  // namespace volart
