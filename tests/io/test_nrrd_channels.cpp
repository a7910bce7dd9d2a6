// Tests of multi-channel NRRD files (WriteNrrdChannels, ReadNrrdChannels): round trips of random
// volume objects over sizes, geometries, encodings and byte orders; the header the writer writes;
// 1- to 3-D files and hand-written 4-D headers read as channels; and the errors of both sides:
// channels that do not fit together, bad names, truncated data, too many channels, and 4-D files
// whose first axis is spatial.
#include <string>
#include <utility>
#include <vector>

#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using test::MessageContains;
using test::TempDir;

using Channels = std::vector<std::pair<std::string, HostVolume>>;

// `names.size()` random volumes of `type` on `geometry`, with those names.
Channels RandomChannels(const std::vector<std::string>& names, const VolumeGeometry& geometry,
                        VoxelType type, std::uint32_t seed) {
    Channels channels;
    for (const std::string& name : names) {
        HostVolume volume = test::RandomVolume(type, geometry.size, seed++);
        volume.geometry = geometry;
        channels.emplace_back(name, std::move(volume));
    }
    return channels;
}

void CheckSameChannels(const Channels& got, const Channels& want) {
    REQUIRE(got.size() == want.size());
    for (std::size_t c = 0; c < got.size(); ++c) {
        INFO("channel " << c);
        CHECK(got[c].first == want[c].first);
        CHECK(got[c].second.type == want[c].second.type);
        test::CheckGeometry(got[c].second.geometry, want[c].second.geometry);
        CHECK(got[c].second.data == want[c].second.data);
    }
}

// ReadNrrdChannels(path) must throw `Error` with a message naming the file and every one of
// `parts`.
template <class Error>
void RequireChannelsError(const fs::path& path, std::vector<std::string> parts) {
    parts.push_back(path.filename().string());
    REQUIRE_THROWS_MATCHES(ReadNrrdChannels(path), Error, MessageContains(parts));
}

// The header of a 4-D float file of 2 channels on a 3 x 2 x 1 grid, and its 48 bytes of data.
const std::string kTwoChannelHeader =
    "type: float\ndimension: 4\nsizes: 2 3 2 1\nkinds: list domain domain domain\n"
    "endian: little\nencoding: raw\nvolart channels:=\"a\" \"b\"\n";
const std::string kTwoChannelData(48, '\0');

TEST_CASE("NRRD channels round trip: sizes, geometries, encodings and byte orders",
          "[io][nrrd][channels]") {
    TempDir dir;
    const glm::ivec3 sizes[] = {{1, 1, 1}, {3, 5, 7}, {17, 2, 9}};
    const std::vector<std::string> name_sets[] = {
        {"geo"},
        {"geo", "opacity"},
        {"geo", "opacity", "red", "green", "blue", "with space: and colon"},
    };

    std::uint32_t seed = 1;
    for (NrrdEncoding encoding : {NrrdEncoding::kRaw, NrrdEncoding::kGzip}) {
        for (Endian endian : {Endian::kLittle, Endian::kBig}) {
            for (const glm::ivec3& size : sizes) {
                for (const VolumeGeometry& geometry : test::RoundTripGeometries()) {
                    for (const std::vector<std::string>& names : name_sets) {
                        seed += 10;
                        VolumeGeometry grid = geometry;
                        grid.size = size;
                        const Channels channels =
                            RandomChannels(names, grid, VoxelType::kFloat, seed);
                        const fs::path path = dir / (std::to_string(seed) + ".nrrd");
                        INFO("gzip " << (encoding == NrrdEncoding::kGzip) << ", big "
                                     << (endian == Endian::kBig) << ", " << names.size()
                                     << " channels, seed " << seed);
                        WriteNrrdChannels(path, channels, encoding, endian, {"an object"});
                        NrrdHeader header;
                        CheckSameChannels(ReadNrrdChannels(path, &header), channels);
                        CHECK(header.dimension == 4);
                        CHECK(header.comments == std::vector<std::string>{"an object"});
                        if (encoding == NrrdEncoding::kRaw) {
                            // On disk the channels of a voxel are adjacent, in the asked order.
                            const std::string text = test::ReadFile(path);
                            std::string stored = text.substr(text.find("\n\n") + 2);
                            if (endian == Endian::kBig) stored = test::Swapped(stored, 4);
                            std::string want;
                            for (std::size_t v = 0; v < grid.VoxelCount(); ++v) {
                                for (const auto& channel : channels) {
                                    want += test::AsString(channel.second.data).substr(v * 4, 4);
                                }
                            }
                            CHECK(stored == want);
                        }
                        fs::remove(path);
                    }
                }
            }
        }
    }
}

TEST_CASE("NRRD channels round trip: every voxel type", "[io][nrrd][channels]") {
    TempDir dir;
    VolumeGeometry grid;
    grid.size = {4, 3, 5};
    std::uint32_t seed = 900;
    for (VoxelType type : test::kAllVoxelTypes) {
        INFO(VoxelTypeName(type));
        const Channels channels = RandomChannels({"x", "y", "z"}, grid, type, seed += 5);
        WriteNrrdChannels(dir / "t.nrrd", channels, NrrdEncoding::kRaw, Endian::kBig);
        CheckSameChannels(ReadNrrdChannels(dir / "t.nrrd"), channels);
    }
}

TEST_CASE("WriteNrrdChannels writes a list axis first, names in a key/value",
          "[io][nrrd][channels]") {
    TempDir dir;
    VolumeGeometry grid;
    grid.size = {2, 3, 4};
    grid.spacing = {0.5f, 1.0f, 3.0f};
    Channels channels = RandomChannels({"geo", "opacity"}, grid, VoxelType::kFloat, 3);
    WriteNrrdChannels(dir / "plain.nrrd", channels);
    const std::string plain = test::ReadFile(dir / "plain.nrrd");
    const std::string plain_header = plain.substr(0, plain.find("\n\n") + 1);
    CHECK(plain_header ==
          "NRRD0004\ntype: float\ndimension: 4\nsizes: 2 2 3 4\n"
          "kinds: list domain domain domain\nlabels: \"channel\" \"\" \"\" \"\"\n"
          "spacings: nan 0.5 1 3\nendian: little\nencoding: raw\n"
          "volart channels:=\"geo\" \"opacity\"\n");

    for (auto& channel : channels) channel.second.geometry.origin = {1.0f, 0.0f, -2.0f};
    WriteNrrdChannels(dir / "space.nrrd", channels);
    const std::string space = test::ReadFile(dir / "space.nrrd");
    CHECK(space.find("space dimension: 3\n"
                     "space directions: none (0.5,0,0) (0,1,0) (0,0,3)\n"
                     "space origin: (1,0,-2)\n") != std::string::npos);
    CHECK(space.find("spacings") == std::string::npos);

    // ReadNrrd reads volumes, not objects, and says where to go instead.
    REQUIRE_THROWS_MATCHES(
        ReadNrrd(dir / "space.nrrd"), Unsupported,
        MessageContains({"space.nrrd", "field 'dimension'", "4-D", "ReadNrrdChannels"}));
}

TEST_CASE("ReadNrrdChannels reads 1- to 3-D files as one channel named geo",
          "[io][nrrd][channels]") {
    TempDir dir;
    HostVolume volume = test::RandomVolume(VoxelType::kInt16, {3, 4, 5}, 8);
    volume.geometry.origin = {1.0f, 2.0f, 3.0f};
    WriteNrrd(dir / "v.nrrd", volume, NrrdEncoding::kGzip);
    NrrdHeader header;
    CheckSameChannels(ReadNrrdChannels(dir / "v.nrrd", &header), Channels{{"geo", volume}});
    CHECK(header.dimension == 3);
    CHECK(header.encoding == "gzip");

    const Channels line = ReadNrrdChannels(test::MakeNrrd(
        dir, "line.nrrd", "type: uchar\ndimension: 1\nsizes: 3\nencoding: raw\n", "abc"));
    REQUIRE(line.size() == 1);
    CHECK(line[0].first == "geo");
    CHECK(line[0].second.geometry.size == glm::ivec3(3, 1, 1));
    CHECK(test::AsString(line[0].second.data) == "abc");
}

TEST_CASE("ReadNrrdChannels: the channel axis marked by kind or by 'none', numbered names",
          "[io][nrrd][channels]") {
    TempDir dir;
    // Two uchar channels on a 2 x 1 x 1 grid: voxel 0 is (a, b), voxel 1 is (c, d).
    const std::string base = "type: uchar\ndimension: 4\nsizes: 2 2 1 1\nencoding: raw\n";
    const auto check = [&](const fs::path& path, const std::vector<std::string>& names) {
        INFO(path.filename());
        const Channels channels = ReadNrrdChannels(path);
        REQUIRE(channels.size() == 2);
        CHECK(channels[0].first == names[0]);
        CHECK(channels[1].first == names[1]);
        CHECK(test::AsString(channels[0].second.data) == "ac");
        CHECK(test::AsString(channels[1].second.data) == "bd");
        return channels;
    };
    check(test::MakeNrrd(dir, "vector.nrrd", base + "kinds: vector space space space\n", "abcd"),
          {"channel0", "channel1"});
    const Channels none = check(
        test::MakeNrrd(dir, "none.nrrd",
                       base + "space: RAS\nspace directions: none (0,2,0) (1,0,0) (0,0,1)\n"
                              "space origin: (5,6,7)\nvolart channels:= \"first one\"  \"2nd\" \n",
                       "abcd"),
        {"first one", "2nd"});
    VolumeGeometry want;
    want.size = {2, 1, 1};
    want.spacing = {2.0f, 1.0f, 1.0f};
    want.origin = {5.0f, 6.0f, 7.0f};
    want.axes = glm::mat3(0, 1, 0, 1, 0, 0, 0, 0, 1);
    test::CheckGeometry(none[1].second.geometry, want);

    check(test::MakeNrrd(dir, "ascii.nrrd",
                         test::Replace(base, "raw", "ascii") + "kinds: list domain domain domain\n",
                         "97 98\n99 100\n"),
          {"channel0", "channel1"});
    test::WriteFile(dir / "data.raw", "xyabcd");
    check(test::MakeNrrd(dir, "detached.nhdr",
                         base + "kinds: 2-vector domain domain domain\ndata file: data.raw\n"
                                "byte skip: 2\nvolart channels:=\"r\" \"g\"\n"),
          {"r", "g"});
}

TEST_CASE("WriteNrrdChannels rejects channels that do not fit together and bad names",
          "[io][nrrd][channels][error]") {
    TempDir dir;
    VolumeGeometry grid;
    grid.size = {3, 2, 2};
    const Channels good = RandomChannels({"geo", "opacity", "red"}, grid, VoxelType::kFloat, 4);
    const fs::path path = dir / "object.nrrd";
    const auto require_invalid = [&](const Channels& channels, std::vector<std::string> parts) {
        parts.push_back("object.nrrd");
        REQUIRE_THROWS_MATCHES(WriteNrrdChannels(path, channels), InvalidArgument,
                               MessageContains(parts));
    };

    Channels bad = good;
    bad[1].second.geometry.size = {3, 2, 1};
    bad[1].second.data.resize(6 * 4);
    require_invalid(bad, {"channel 'opacity'", "geometry", "first channel"});
    bad = good;
    bad[2].second.geometry.spacing.z = 1.5f;
    require_invalid(bad, {"channel 'red'", "geometry"});
    bad = good;
    bad[2].second.geometry.origin.x = 0.5f;
    require_invalid(bad, {"channel 'red'", "geometry"});
    bad = good;
    bad[1].second.geometry.axes[0] = {0.0f, 1.0f, 0.0f};
    bad[1].second.geometry.axes[1] = {1.0f, 0.0f, 0.0f};
    require_invalid(bad, {"channel 'opacity'", "geometry"});
    bad = good;
    bad[2].second.type = VoxelType::kInt32;
    require_invalid(bad, {"channel 'red'", "type 'int'", "'float'"});
    bad = good;
    bad[1].second.data.pop_back();
    require_invalid(bad, {"channel 'opacity'", "47 bytes"});

    for (const char* name : {"", "say \"hi\"", "back\\slash", "two\nlines", "tab\there"}) {
        INFO("name '" << name << "'");
        bad = good;
        bad[1].first = name;
        require_invalid(bad, {"invalid name"});
    }
    bad = good;
    bad[2].first = "geo";
    require_invalid(bad, {"channel 'geo'", "twice"});
    require_invalid({}, {"no channels"});
    require_invalid(RandomChannels(std::vector<std::string>(65, ""), grid, VoxelType::kFloat, 5),
                    {"65 channels", "at most 64"});
    CHECK(fs::is_empty(dir.path()));

    // A failed write leaves no file, and no temporary one.
    REQUIRE_THROWS_MATCHES(WriteNrrdChannels(dir / "no" / "such" / "x.nrrd", good), IoError,
                           MessageContains({"x.nrrd"}));
    WriteNrrdChannels(path, good);
    CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 1);
}

TEST_CASE("ReadNrrdChannels: truncated data, too many channels, bad names, spatial first axis",
          "[io][nrrd][channels][error]") {
    TempDir dir;
    const auto with = [&](const std::string& from, const std::string& to,
                          const std::string& data = kTwoChannelData) {
        const std::string header = from.empty() ? kTwoChannelHeader + to + "\n"
                                                : test::Replace(kTwoChannelHeader, from, to);
        return test::MakeNrrd(dir, "bad.nrrd", header, data);
    };
    const auto plain = [&](const std::string& data) {
        return test::MakeNrrd(dir, "plain.nrrd", kTwoChannelHeader, data);
    };
    REQUIRE(ReadNrrdChannels(plain(kTwoChannelData)).size() == 2);

    RequireChannelsError<IoError>(plain(kTwoChannelData.substr(0, 47)),
                                  {"truncated", "47 bytes", "sizes", "48"});
    RequireChannelsError<IoError>(plain(kTwoChannelData + "x"), {"too long", "sizes"});
    VolumeGeometry grid;
    grid.size = {3, 2, 1};
    WriteNrrdChannels(dir / "gz.nrrd", RandomChannels({"a", "b"}, grid, VoxelType::kFloat, 6),
                      NrrdEncoding::kGzip);
    const std::string gz = test::ReadFile(dir / "gz.nrrd");
    test::WriteFile(dir / "cut.nrrd", gz.substr(0, gz.size() - 5));
    RequireChannelsError<IoError>(dir / "cut.nrrd", {"gzip", "truncated"});

    struct Case {
        std::string from;
        std::string to;
        std::vector<std::string> parts;
    };
    const Case malformed[] = {
        {"\"a\" \"b\"", "\"a\" \"a\"", {"key 'volart channels'", "'a'", "twice"}},
        {"\"a\" \"b\"", "\"a\"", {"key 'volart channels'", "expected 2", "names"}},
        {"\"a\" \"b\"", "\"a\" \"b\" \"c\"", {"key 'volart channels'", "expected 2"}},
        {"\"a\" \"b\"", "a b", {"key 'volart channels'", "quoted"}},
        {"\"a\" \"b\"", "\"a\" \"\"", {"key 'volart channels'", "channel 1", "invalid name"}},
        {"", "volart channels:=\"c\" \"d\"", {"key 'volart channels'", "given twice"}},
        {"",
         "space: RAS\nspace directions: (1,0,0) (1,0,0) (0,1,0) (0,0,1)",
         {"field 'space directions'", "kind 'list'", "not spatial", "'none'"}},
        {"",
         "space: RAS\nspace directions: none (1,0,0) (0,1,0)",
         {"field 'space directions'", "expected 4 vectors"}},
        {"kinds: list domain domain domain", "kinds: list domain domain", {"field 'kinds'"}},
    };
    for (const Case& c : malformed) {
        INFO("replacing '" << c.from << "' by '" << c.to << "'");
        RequireChannelsError<IoError>(with(c.from, c.to), c.parts);
    }

    const Case unsupported[] = {
        // A spatial first axis: the channels last (as 3D Slicer's sequences), or not marked.
        {"sizes: 2 3 2 1\nkinds: list domain domain domain",
         "sizes: 1 3 2 2\nkinds: domain domain domain list",
         {"field 'kinds'", "axis 0", "'domain'", "axis 3", "2 samples"}},
        {"kinds: list domain domain domain\n", "", {"field 'kinds'", "axis 0", "'\?\?\?'"}},
        {"kinds: list domain domain domain",
         "kinds: space space space space",
         {"field 'kinds'", "axis 0", "'space'"}},
        {"kinds: list domain domain domain",
         "kinds: list domain list domain",
         {"field 'kinds'", "axis 2", "'list'"}},
        {"",
         "space: RAS\nspace directions: none (1,0,0) none (0,0,1)",
         {"field 'space directions'", "axis 2", "none"}},
        {"sizes: 2 3 2 1\n", "sizes: 65 3 2 1\n", {"field 'sizes'", "65 channels", "at most 64"}},
        {"dimension: 4\nsizes: 2 3 2 1",
         "dimension: 5\nsizes: 2 3 2 1 1",
         {"field 'dimension'", "5-D"}},
    };
    for (const Case& c : unsupported) {
        INFO("replacing '" << c.from << "' by '" << c.to << "'");
        RequireChannelsError<Unsupported>(with(c.from, c.to), c.parts);
    }
}

}  // namespace
}  // namespace volart
