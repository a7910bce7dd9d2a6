// Cross-checks against Teem, the reference NRRD implementation (its `unu` tool): files that unu
// makes (attached and detached, every type, raw, gzip, bzip2 and ascii, both byte orders, space
// geometry, byte skips) must read back to the voxels and geometry they were made from, and files
// WriteNrrd makes must give unu the same voxels, value range and geometry. The same for
// multi-channel files: unu slices single channels out of what WriteNrrdChannels writes, and what
// unu joins ReadNrrdChannels reads.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "compare.hpp"
#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using test::AsString;
using test::Quote;
using test::TempDir;

const std::string kUnu = VOLART_TEEM_UNU;
const fs::path kData = VOLART_DATA_DIR;

// Runs `command` in `dir` and requires it to succeed; returns its standard output.
std::string RunIn(const TempDir& dir, const std::string& command) {
    const std::string full =
        "cd " + Quote(dir.path()) + " && { " + command + "; } 2>" + Quote(dir / "stderr.txt");
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(full.c_str(), "r"), pclose);
    REQUIRE(pipe);
    std::string output;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0;) {
        output.append(buffer, n);
    }
    const int status = pclose(pipe.release());
    INFO("command: " << full << "\nstderr: " << test::ReadFile(dir / "stderr.txt"));
    REQUIRE(status == 0);
    return output;
}

const char* UnuEndian(Endian endian) { return endian == Endian::kBig ? "big" : "little"; }

// The number after `label` in unu's output ("min: -12.5").
double ValueAfter(const std::string& output, const std::string& label) {
    const std::size_t at = output.find(label);
    INFO("unu output: " << output);
    REQUIRE(at != std::string::npos);
    return std::strtod(output.c_str() + at + label.size(), nullptr);
}

// A volume whose values are ordinary numbers (random bytes would give NaNs to float types, which
// unu minmax and ascii output treat differently).
HostVolume RandomValues(VoxelType type, glm::ivec3 size, std::uint32_t seed) {
    HostVolume volume = test::RandomVolume(type, size, seed);
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> uniform(-1e6, 1e6);
    const std::size_t count = volume.geometry.VoxelCount();
    for (std::size_t i = 0; i < count; ++i) {
        if (type == VoxelType::kFloat) {
            const float v = float(uniform(random));
            std::memcpy(volume.data.data() + i * 4, &v, 4);
        } else if (type == VoxelType::kDouble) {
            const double v = uniform(random);
            std::memcpy(volume.data.data() + i * 8, &v, 8);
        }
    }
    return volume;
}

// A rotated grid with an origin, its directions exact in decimal (so unu's text matches ours).
VolumeGeometry RotatedGeometry(glm::ivec3 size) {
    VolumeGeometry g;
    g.size = size;
    g.spacing = {0.25f, 1.0f, 4.0f};
    g.origin = {-3.0f, 0.125f, 100.0f};
    g.axes = glm::mat3(0.6f, 0.8f, 0.0f, -0.8f, 0.6f, 0.0f, 0.0f, 0.0f, 1.0f);
    return g;
}

TEST_CASE("Teem: attached files made by unu read back exactly", "[io][nrrd][teem]") {
    TempDir dir;
    const glm::ivec3 size{5, 3, 7};
    std::uint32_t seed = 100;
    for (VoxelType type : test::kAllVoxelTypes) {
        for (const char* encoding : {"raw", "gzip", "bzip2"}) {
            for (Endian endian : {Endian::kLittle, Endian::kBig}) {
                ++seed;
                INFO(VoxelTypeName(type) << " " << encoding << " " << UnuEndian(endian));
                const HostVolume volume = test::RandomVolume(type, size, seed);
                const std::string native = AsString(volume.data);
                test::WriteFile(dir / "in.bin", endian == Endian::kBig
                                                    ? test::Swapped(native, VoxelTypeSize(type))
                                                    : native);
                RunIn(dir, kUnu + " make -i in.bin -t '" + VoxelTypeName(type) +
                               "' -s 5 3 7 -sp 0.5 1.5 2 -en " + UnuEndian(endian) + " -o - | " +
                               kUnu + " save -f nrrd -e " + encoding + " -en " + UnuEndian(endian) +
                               " -o out.nrrd");
                const NrrdFile file = ReadNrrd(dir / "out.nrrd");
                CHECK(file.volume.type == type);
                CHECK(file.volume.geometry.size == size);
                CHECK(file.volume.geometry.spacing == glm::vec3(0.5f, 1.5f, 2.0f));
                CHECK(file.header.encoding == encoding);
                if (VoxelTypeSize(type) > 1) CHECK(file.header.endian == endian);
                CHECK(AsString(file.volume.data) == native);
            }
        }
    }
}

TEST_CASE("Teem: detached headers made by unu make -h", "[io][nrrd][teem]") {
    TempDir dir;
    const HostVolume volume = test::RandomVolume(VoxelType::kUInt16, {4, 6, 3}, 7);
    const std::string big = test::Swapped(AsString(volume.data), 2);
    test::WriteFile(dir / "skip.raw", "a text line\n1234567" + big);
    RunIn(dir, kUnu +
                   " make -h -i skip.raw -t ushort -s 4 6 3 -sp 1 2 3 -en big -ls 1 -bs 7 "
                   "-o skip.nhdr");
    NrrdFile file = ReadNrrd(dir / "skip.nhdr");
    CHECK(file.volume.data == volume.data);
    CHECK(file.volume.geometry.spacing == glm::vec3(1.0f, 2.0f, 3.0f));
    CHECK(file.header.data_file == dir / "skip.raw");

    test::WriteFile(dir / "tail.raw", std::string(33, 'h') + big);
    RunIn(dir, kUnu + " make -h -i tail.raw -t ushort -s 4 6 3 -en big -bs -1 -o tail.nhdr");
    CHECK(ReadNrrd(dir / "tail.nhdr").volume.data == volume.data);

    test::WriteFile(dir / "data.raw", big);
    RunIn(dir, "gzip -c data.raw > data.raw.gz && " + kUnu +
                   " make -h -i data.raw.gz -t ushort -s 4 6 3 -en big -e gzip "
                   "-spc LPS -orig '(1.5,-2,3)' -dirs '(0,0.5,0) (2,0,0) (0,0,-3)' -o gz.nhdr");
    file = ReadNrrd(dir / "gz.nhdr");
    CHECK(file.volume.data == volume.data);
    CHECK(file.header.encoding == "gzip");
    const VolumeGeometry& g = file.volume.geometry;
    CHECK(g.spacing == glm::vec3(0.5f, 2.0f, 3.0f));
    CHECK(g.origin == glm::vec3(1.5f, -2.0f, 3.0f));
    CHECK(g.axes == glm::mat3(0, 1, 0, 1, 0, 0, 0, 0, -1));

    // The same data through unu's own reader: it must agree with ours on every voxel.
    RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i gz.nhdr -o again.nhdr");
    CHECK(test::ReadFile(dir / "again.raw") == AsString(volume.data));
}

// Compressed data after bytes to skip, by count or (byte skip -1) as the stream's last bytes,
// which Teem counts in the decompressed stream; pynrrd's suite has such a file
// (BallBinary30x30x30_gz_byteskip_minus_one.nrrd). Teem (Debian 12's 1.12.0~2016) reads bzip2 data
// with byte skip -1 from the stream's start, skipping nothing (its bzip2 reader does not handle
// -1); volart takes the last bytes, as with gzip, so unu is compared there only where it skips.
TEST_CASE("Teem: byte skips in gzip and bzip2 data", "[io][nrrd][teem]") {
    TempDir dir;
    const HostVolume volume = test::RandomVolume(VoxelType::kInt16, {7, 5, 3}, 11);
    const std::string data = AsString(volume.data);
    std::uint32_t seed = 1;
    for (const char* tool : {"gzip", "bzip2"}) {
        // More junk than a chunk of kChunkBytes (1 MiB) once: the ring of byte skip -1 turns.
        for (std::size_t junk : {std::size_t(0), std::size_t(13), std::size_t(1) << 21}) {
            INFO(tool << ", " << junk << " bytes before the data");
            std::mt19937 random(seed++);
            std::string prefix(junk, '\0');
            for (char& c : prefix) c = char(random());
            test::WriteFile(dir / "data.bin", prefix + data);
            RunIn(dir, std::string(tool) + " -c data.bin > data.z");
            const std::string fields =
                "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 5 3\n"
                "endian: little\nencoding: " +
                std::string(tool) + "\ndata file: data.z\n";
            for (const std::string& skip : {std::to_string(junk), std::string("-1")}) {
                INFO("byte skip: " << skip);
                test::WriteFile(dir / "skip.nhdr", fields + "byte skip: " + skip + "\n");
                CHECK(AsString(ReadNrrd(dir / "skip.nhdr").volume.data) == data);
                if (std::string(tool) == "bzip2" && skip == "-1") continue;
                RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i skip.nhdr -o plain.nhdr");
                CHECK(test::ReadFile(dir / "plain.raw") == data);
            }
        }
    }
    // Fewer decompressed bytes than the data, with byte skip -1.
    test::WriteFile(dir / "data.bin", data.substr(1));
    RunIn(dir, "gzip -c data.bin > data.z");
    test::WriteFile(dir / "short.nhdr",
                    "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 5 3\nendian: little\n"
                    "encoding: gzip\nbyte skip: -1\ndata file: data.z\n");
    REQUIRE_THROWS_MATCHES(ReadNrrd(dir / "short.nhdr"), IoError,
                           test::MessageContains({"data.z", "truncated", "209 bytes", "sizes"}));
}

// pynrrd's test_simple4d_raw.nrrd: a 4-D file of one sample, its last axis not spatial (by its
// space direction there, by its kind here too).
TEST_CASE("Teem: a 4-D file whose last axis is one non-spatial sample", "[io][nrrd][teem]") {
    TempDir dir;
    const HostVolume volume = RandomValues(VoxelType::kDouble, {3, 2, 4}, 21);
    const std::pair<std::string, glm::vec3> files[] = {
        {"NRRD0005\ntype: double\ndimension: 4\nspace: right-anterior-superior\n"
         "sizes: 3 2 4 1\nspace directions: (1.5,0,0) (0,1.5,0) (0,0,1) none\n",
         {1.5f, 1.5f, 1.0f}},
        {"NRRD0004\ntype: double\ndimension: 4\nsizes: 3 2 4 1\n"
         "kinds: domain domain domain list\nspacings: 0.5 1 2 nan\n",
         {0.5f, 1.0f, 2.0f}},
    };
    for (const auto& [header, spacing] : files) {
        INFO(header);
        test::WriteFile(dir / "four.nrrd",
                        header + "endian: little\nencoding: raw\n\n" + AsString(volume.data));
        const auto channels = ReadNrrdChannels(dir / "four.nrrd");
        REQUIRE(channels.size() == 1);
        CHECK(channels[0].first == "geo");
        CHECK(channels[0].second.geometry.size == glm::ivec3(3, 2, 4));
        CHECK(channels[0].second.geometry.spacing == spacing);
        CHECK(channels[0].second.data == volume.data);
        RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i four.nrrd -o plain.nhdr");
        CHECK(test::ReadFile(dir / "plain.raw") == AsString(volume.data));
    }
}

TEST_CASE("Teem: unu reads what WriteNrrd writes", "[io][nrrd][teem]") {
    TempDir dir;
    std::uint32_t seed = 500;
    for (VoxelType type : test::kAllVoxelTypes) {
        for (NrrdEncoding encoding : {NrrdEncoding::kRaw, NrrdEncoding::kGzip}) {
            for (Endian endian : {Endian::kLittle, Endian::kBig}) {
                ++seed;
                const bool plain = seed % 2 == 0;
                INFO(VoxelTypeName(type) << " gzip " << (encoding == NrrdEncoding::kGzip) << " "
                                         << UnuEndian(endian) << " plain " << plain);
                HostVolume volume = RandomValues(type, {6, 5, 3}, seed);
                if (plain) {
                    volume.geometry.spacing = {1.0f, 0.5f, 2.0f};
                } else {
                    volume.geometry = RotatedGeometry(volume.geometry.size);
                }
                WriteNrrd(dir / "ours.nrrd", volume, encoding, endian, {"made by volart"});

                RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i ours.nrrd -o back.nhdr");
                CHECK(test::ReadFile(dir / "back.raw") == AsString(volume.data));
                const VolumeGeometry g = ReadNrrd(dir / "back.nhdr").volume.geometry;
                CHECK(g.size == volume.geometry.size);
                VOLART_CHECK_CLOSE(
                    (std::vector<float>{g.spacing.x, g.spacing.y, g.spacing.z, g.origin.x,
                                        g.origin.y, g.origin.z}),
                    (std::vector<float>{volume.geometry.spacing.x, volume.geometry.spacing.y,
                                        volume.geometry.spacing.z, volume.geometry.origin.x,
                                        volume.geometry.origin.y, volume.geometry.origin.z}),
                    (test::Tolerance{1e-6, 1e-6}));
                for (int c = 0; c < 3; ++c) {
                    CHECK(glm::length(g.axes[c] - volume.geometry.axes[c]) < 1e-6f);
                }

                const std::string minmax = RunIn(dir, kUnu + " minmax ours.nrrd");
                const ValueStats stats = volume.Stats();
                VOLART_CHECK_CLOSE(
                    (std::vector<double>{ValueAfter(minmax, "min: "), ValueAfter(minmax, "max: ")}),
                    (std::vector<double>{stats.min, stats.max}), (test::Tolerance{0.0, 1e-6}));

                RunIn(dir, kUnu + " save -f nrrd -e ascii -i ours.nrrd -o ascii.nrrd");
                const NrrdFile ascii = ReadNrrd(dir / "ascii.nrrd");
                CHECK(ascii.volume.type == type);
                VOLART_CHECK_CLOSE(ascii.volume.ToFloat(), volume.ToFloat(),
                                   (test::Tolerance{0.0, 1e-7}));
            }
        }
    }
}

TEST_CASE("Teem: unu slices the channels out of what WriteNrrdChannels writes",
          "[io][nrrd][teem][channels]") {
    TempDir dir;
    const VolumeGeometry rotated = RotatedGeometry({5, 4, 3});
    VolumeGeometry plain;
    plain.size = {7, 1, 3};
    plain.spacing = {1.0f, 0.5f, 2.0f};
    const std::vector<std::string> names = {"geo", "opacity", "red", "green", "blue"};
    std::uint32_t seed = 700;
    for (const bool is_plain : {true, false}) {
        const VolumeGeometry& geometry = is_plain ? plain : rotated;
        for (NrrdEncoding encoding : {NrrdEncoding::kRaw, NrrdEncoding::kGzip}) {
            for (Endian endian : {Endian::kLittle, Endian::kBig}) {
                INFO("plain " << is_plain << " gzip " << (encoding == NrrdEncoding::kGzip) << " "
                              << UnuEndian(endian));
                std::vector<std::pair<std::string, HostVolume>> channels;
                for (const std::string& name : names) {
                    HostVolume volume = RandomValues(VoxelType::kFloat, geometry.size, ++seed);
                    volume.geometry = geometry;
                    channels.emplace_back(name, std::move(volume));
                }
                WriteNrrdChannels(dir / "object.nrrd", channels, encoding, endian);
                WriteNrrd(dir / "channel1.nrrd", channels[1].second, encoding, endian);

                // Channel 1 sliced out by unu is channel 1 written as a 3-D volume: the same
                // voxels, and the same geometry to unu and to us.
                RunIn(dir, kUnu + " slice -a 0 -p 1 -i object.nrrd -o sliced.nrrd");
                const NrrdFile sliced = ReadNrrd(dir / "sliced.nrrd");
                const NrrdFile single = ReadNrrd(dir / "channel1.nrrd");
                CHECK(sliced.volume.data == channels[1].second.data);
                CHECK(sliced.volume.geometry.size == single.volume.geometry.size);
                CHECK(sliced.volume.geometry.spacing == single.volume.geometry.spacing);
                CHECK(sliced.volume.geometry.origin == single.volume.geometry.origin);
                CHECK(sliced.volume.geometry.axes == single.volume.geometry.axes);
                RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i sliced.nrrd -o a.nhdr && " +
                               kUnu + " save -f nrrd -e raw -en little -i channel1.nrrd -o b.nhdr");
                CHECK(test::ReadFile(dir / "a.raw") == test::ReadFile(dir / "b.raw"));

                // unu sees the channel axis as we wrote it.
                const std::string head = RunIn(dir, kUnu + " head object.nrrd");
                CHECK(head.find("kinds: list domain domain domain") != std::string::npos);
                const std::string last =
                    RunIn(dir, kUnu + " slice -a 0 -p M -i object.nrrd | " + kUnu + " minmax -");
                const ValueStats stats = channels[4].second.Stats();
                CHECK(ValueAfter(last, "min: ") == Approx(stats.min).epsilon(1e-6));
                CHECK(ValueAfter(last, "max: ") == Approx(stats.max).epsilon(1e-6));
            }
        }
    }
}

TEST_CASE("Teem: volumes joined by unu join -a 0 -incr read back as channels",
          "[io][nrrd][teem][channels]") {
    TempDir dir;
    std::vector<HostVolume> volumes;
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        volumes.push_back(RandomValues(VoxelType::kFloat, {4, 3, 5}, seed));
        volumes.back().geometry.spacing = {0.5f, 1.5f, 2.0f};
        WriteNrrd(dir / ("v" + std::to_string(seed) + ".nrrd"), volumes.back(), NrrdEncoding::kGzip,
                  Endian::kBig);
    }
    // unu join marks the new axis with nothing, so a kind says it holds channels.
    RunIn(dir, kUnu + " join -a 0 -incr -i v1.nrrd v2.nrrd v3.nrrd -o joined.nrrd && " + kUnu +
                   " axinfo -a 0 -k list -i joined.nrrd -o object.nrrd");
    const auto channels = ReadNrrdChannels(dir / "object.nrrd");
    REQUIRE(channels.size() == 3);
    for (std::size_t c = 0; c < 3; ++c) {
        INFO("channel " << c);
        CHECK(channels[c].first == "channel" + std::to_string(c));
        CHECK(channels[c].second.data == volumes[c].data);
        CHECK(channels[c].second.geometry.size == volumes[c].geometry.size);
        CHECK(channels[c].second.geometry.spacing == volumes[c].geometry.spacing);
    }
    // Unmarked, the first axis might as well be spatial.
    REQUIRE_THROWS_MATCHES(ReadNrrdChannels(dir / "joined.nrrd"), Unsupported,
                           test::MessageContains({"joined.nrrd", "field 'kinds'", "axis 0"}));
}

TEST_CASE("Teem: unu and ReadNrrd agree on the sample datasets (data/)", "[io][nrrd][teem][data]") {
    TempDir dir;
    for (const char* name : {"cthead.nrrd", "engine.nrrd", "colin27_t1.nrrd"}) {
        INFO(name);
        RunIn(dir, kUnu + " save -f nrrd -e raw -en little -i " + Quote(kData / name) +
                       " -o plain.nhdr");
        CHECK(test::ReadFile(dir / "plain.raw") == AsString(ReadNrrd(kData / name).volume.data));
    }
}

}  // namespace
}  // namespace volart
