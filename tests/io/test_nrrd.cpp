// Tests of the NRRD reader and writer and of ReadRaw/ReadVolumeFile: round trips over every type,
// encoding and byte order; the shared real datasets; hand-written headers exercising the NRRD
// features the reader supports; and malformed, inconsistent or unsupported files, each of which
// must fail with an error naming the file and the field.
#include <bzlib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <string>
#include <vector>

#include "compare.hpp"
#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using test::AsString;
using test::CheckGeometry;
using test::MakeNrrd;
using test::MessageContains;
using test::Replace;
using test::TempDir;

const fs::path kData = VOLART_DATA_DIR;

// The 24 int16 voxels 0, 1, ... 23 as little-endian bytes, the data of kShortHeader.
std::string ShortData() {
    std::string data;
    for (int i = 0; i < 24; ++i) {
        data += char(i);
        data += char(0);
    }
    return data;
}

const std::string kShortHeader =
    "type: short\ndimension: 3\nsizes: 2 3 4\nendian: little\nencoding: raw\n";

// ReadNrrd(path) must throw `Error` with a message naming the file and every one of `parts`.
template <class Error>
void RequireReadError(const fs::path& path, std::vector<std::string> parts) {
    parts.push_back(path.filename().string());
    REQUIRE_THROWS_MATCHES(ReadNrrd(path), Error, MessageContains(parts));
}

// A short file with the default header and one field changed (or added when `from` is empty).
fs::path WithField(const TempDir& dir, const std::string& from, const std::string& to,
                   const std::string& data = ShortData()) {
    const std::string header =
        from.empty() ? kShortHeader + to + "\n" : Replace(kShortHeader, from, to);
    return MakeNrrd(dir, "bad.nrrd", header, data);
}

TEST_CASE("NRRD round trip: every type, encoding and byte order", "[io][nrrd]") {
    TempDir dir;
    const glm::ivec3 sizes[] = {{1, 1, 1}, {3, 5, 7}, {17, 2, 9}};
    std::uint32_t seed = 1;
    for (VoxelType type : test::kAllVoxelTypes) {
        for (NrrdEncoding encoding : {NrrdEncoding::kRaw, NrrdEncoding::kGzip}) {
            for (Endian endian : {Endian::kLittle, Endian::kBig}) {
                for (const glm::ivec3& size : sizes) {
                    for (const VolumeGeometry& geometry : test::RoundTripGeometries()) {
                        ++seed;
                        HostVolume volume = test::RandomVolume(type, size, seed);
                        const glm::ivec3 kept = volume.geometry.size;
                        volume.geometry = geometry;
                        volume.geometry.size = kept;
                        const fs::path path = dir / (std::to_string(seed) + ".nrrd");
                        INFO("type " << VoxelTypeName(type) << ", gzip "
                                     << (encoding == NrrdEncoding::kGzip) << ", big "
                                     << (endian == Endian::kBig) << ", seed " << seed);
                        WriteNrrd(path, volume, encoding, endian, {"first", "second line"});
                        const NrrdFile file = ReadNrrd(path);
                        CHECK(file.volume.type == type);
                        CheckGeometry(file.volume.geometry, volume.geometry);
                        CHECK(file.volume.data == volume.data);
                        CHECK(file.header.magic == "NRRD0004");
                        CHECK(file.header.encoding ==
                              (encoding == NrrdEncoding::kGzip ? "gzip" : "raw"));
                        if (VoxelTypeSize(type) > 1) CHECK(file.header.endian == endian);
                        CHECK(file.header.comments ==
                              std::vector<std::string>{"first", "second line"});
                        CHECK(file.header.data_file.empty());
                        if (encoding == NrrdEncoding::kRaw) {
                            // The bytes on disk really are in the requested order.
                            const std::string text = test::ReadFile(path);
                            const std::string stored = text.substr(text.find("\n\n") + 2);
                            const std::string native = AsString(volume.data);
                            CHECK(stored == (endian == Endian::kBig
                                                 ? test::Swapped(native, VoxelTypeSize(type))
                                                 : native));
                        }
                        fs::remove(path);
                    }
                }
            }
        }
    }
}

TEST_CASE("WriteNrrd writes spacings for plain geometry, space fields otherwise", "[io][nrrd]") {
    TempDir dir;
    HostVolume volume = test::RandomVolume(VoxelType::kUInt8, {2, 2, 2}, 5);
    volume.geometry.spacing = {0.1f, 1.0f, 3.0f};
    WriteNrrd(dir / "a.nrrd", volume);
    const std::string plain = test::ReadFile(dir / "a.nrrd");
    CHECK(plain.find("spacings: 0.1 1 3\n") != std::string::npos);
    CHECK(plain.find("space d") == std::string::npos);
    CHECK(plain.find("space o") == std::string::npos);
    CHECK(plain.find("endian") == std::string::npos);  // one-byte type

    volume.geometry.origin = {0.0f, 0.0f, 1.0f / 3.0f};
    WriteNrrd(dir / "b.nrrd", volume, NrrdEncoding::kRaw, Endian::kLittle, {"two\nlines"});
    const std::string spaced = test::ReadFile(dir / "b.nrrd");
    CHECK(spaced.find("space dimension: 3\n") != std::string::npos);
    CHECK(spaced.find("space directions: (0.1,0,0) (0,1,0) (0,0,3)\n") != std::string::npos);
    CHECK(spaced.find("space origin: (0,0,0.33333334)\n") != std::string::npos);
    CHECK(spaced.find("spacings") == std::string::npos);
    CHECK(spaced.find("# two\n# lines\n") != std::string::npos);
    CHECK(ReadNrrd(dir / "b.nrrd").volume.geometry.origin.z == 1.0f / 3.0f);
}

TEST_CASE("WriteNrrd rejects inconsistent volumes and leaves no file on failure",
          "[io][nrrd][error]") {
    TempDir dir;
    HostVolume volume = test::RandomVolume(VoxelType::kFloat, {2, 2, 2}, 6);
    volume.data.pop_back();
    REQUIRE_THROWS_MATCHES(WriteNrrd(dir / "x.nrrd", volume), InvalidArgument,
                           MessageContains({"x.nrrd", "31 bytes"}));
    volume.data.push_back(std::byte(0));
    volume.geometry.spacing.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_AS(WriteNrrd(dir / "x.nrrd", volume), InvalidArgument);
    volume.geometry.spacing.y = 1.0f;
    REQUIRE_THROWS_MATCHES(WriteNrrd(dir / "no" / "such" / "x.nrrd", volume), IoError,
                           MessageContains({"x.nrrd"}));
    CHECK(fs::is_empty(dir.path()));
}

TEST_CASE("The sample datasets (data/) read with the documented sizes, types and ranges",
          "[io][nrrd][data]") {
    struct Expected {
        const char* name;
        glm::ivec3 size;
        VoxelType type;
        glm::vec3 spacing;
        const char* encoding;
        double min, max, mean_low, mean_high;
    };
    const Expected datasets[] = {
        // Means (379.54, 22.35, 44.61) as computed by unu project.
        {"cthead.nrrd", {256, 256, 113}, VoxelType::kInt16, {1, 1, 2}, "gzip", 0, 3272, 370, 390},
        {"engine.nrrd", {256, 256, 128}, VoxelType::kUInt8, {1, 1, 1}, "gzip", 0, 255, 21, 24},
        {"colin27_t1.nrrd", {181, 217, 181}, VoxelType::kUInt8, {1, 1, 1}, "gzip", 0, 254, 43, 46},
    };
    for (const Expected& want : datasets) {
        INFO(want.name);
        const NrrdFile file = ReadNrrd(kData / want.name);
        CHECK(file.volume.geometry.size == want.size);
        CHECK(file.volume.type == want.type);
        CHECK(file.volume.geometry.spacing == want.spacing);
        CHECK(file.volume.geometry.origin == glm::vec3(0.0f));
        CHECK(file.volume.geometry.axes == glm::mat3(1.0f));
        CHECK(file.header.encoding == want.encoding);
        CHECK_FALSE(file.header.comments.empty());
        const ValueStats stats = file.volume.Stats();
        CHECK(stats.min == want.min);
        CHECK(stats.max == want.max);
        CHECK(stats.nan_count == 0);
        CHECK(stats.mean > want.mean_low);
        CHECK(stats.mean < want.mean_high);
        CHECK(ReadVolumeFile(kData / want.name).data == file.volume.data);
    }
}

TEST_CASE("Every NRRD spelling of the supported types", "[io][nrrd]") {
    const std::pair<const char*, VoxelType> aliases[] = {
        {"signed char", VoxelType::kInt8},
        {"int8", VoxelType::kInt8},
        {"int8_t", VoxelType::kInt8},
        {"uchar", VoxelType::kUInt8},
        {"unsigned char", VoxelType::kUInt8},
        {"uint8", VoxelType::kUInt8},
        {"uint8_t", VoxelType::kUInt8},
        {"short", VoxelType::kInt16},
        {"short int", VoxelType::kInt16},
        {"signed short", VoxelType::kInt16},
        {"signed short int", VoxelType::kInt16},
        {"int16", VoxelType::kInt16},
        {"int16_t", VoxelType::kInt16},
        {"ushort", VoxelType::kUInt16},
        {"unsigned short", VoxelType::kUInt16},
        {"unsigned short int", VoxelType::kUInt16},
        {"uint16", VoxelType::kUInt16},
        {"uint16_t", VoxelType::kUInt16},
        {"int", VoxelType::kInt32},
        {"signed int", VoxelType::kInt32},
        {"int32", VoxelType::kInt32},
        {"int32_t", VoxelType::kInt32},
        {"uint", VoxelType::kUInt32},
        {"unsigned int", VoxelType::kUInt32},
        {"uint32", VoxelType::kUInt32},
        {"uint32_t", VoxelType::kUInt32},
        {"float", VoxelType::kFloat},
        {"double", VoxelType::kDouble},
        {"Unsigned  Short", VoxelType::kUInt16},
    };
    TempDir dir;
    for (const auto& [name, type] : aliases) {
        INFO(name);
        const std::string data(VoxelTypeSize(type), '\x01');
        const fs::path path = MakeNrrd(
            dir, "t.nrrd",
            std::string("type: ") + name + "\ndimension: 1\nsizes: 1\nendian: big\nencoding: raw\n",
            data);
        const NrrdFile file = ReadNrrd(path);
        CHECK(file.volume.type == type);
        CHECK(AsString(file.volume.data) == data);
    }
}

TEST_CASE("Big-endian data is converted to native order", "[io][nrrd]") {
    TempDir dir;
    const fs::path path = MakeNrrd(
        dir, "big.nrrd", "type: int\ndimension: 2\nsizes: 2 1\nendian: big\nencoding: raw\n",
        std::string("\x01\x02\x03\x04\xff\xff\xff\xfe", 8));
    const HostVolume volume = ReadNrrd(path).volume;
    CHECK(volume.geometry.size == glm::ivec3(2, 1, 1));
    CHECK(volume.ValueAt(0) == 0x01020304);
    CHECK(volume.ValueAt(1) == -2);
}

TEST_CASE("Header fields: comments, key/values, content, per-axis fields, unknown fields",
          "[io][nrrd]") {
    TempDir dir;
    const std::string header =
        "# first comment\r\n"
        "content: a test volume\r\n"
        "type: unsigned char\r\n"
        "dimension: 3\r\n"
        "sizes: 2 1 1\r\n"
        "kinds: domain space ???\r\n"
        "centerings: cell node none\r\n"
        "labels: \"x\" \"a \\\"quoted\\\" y\" \"\"\r\n"
        "units: \"mm\" \"mm\" \"mm\"\r\n"
        "thicknesses: 1 nan 2\r\n"
        "axis mins: 0 0 0\r\n"
        "axismaxs: 1 1 1\r\n"
        "min: 0\r\n"
        "max: 255\r\n"
        "old min: -1.5\r\n"
        "old max: 1e3\r\n"
        "sample units: HU\r\n"
        "measurement frame: (1,0,0) (0,1,0) (0,0,1)\r\n"
        "number: 2\r\n"
        "future field: whatever\r\n"
        "modality:=CT: head\r\n"
        "note:=two\\nlines \\\\ done\r\n"
        "#   indented comment\r\n"
        "encoding: raw\r\n";
    const fs::path path = MakeNrrd(dir, "fields.nrrd", header, "\r\n", "NRRD0005\r");
    const NrrdFile file = ReadNrrd(path);
    CHECK(file.header.magic == "NRRD0005");
    CHECK(file.header.content == "a test volume");
    CHECK(file.header.comments == std::vector<std::string>{"first comment", "indented comment"});
    using KeyValue = std::pair<std::string, std::string>;
    CHECK(file.header.key_values ==
          std::vector<KeyValue>{{"modality", "CT: head"}, {"note", "two\nlines \\ done"}});
    CHECK(file.header.ignored_fields == std::vector<std::string>{"future field: whatever"});
    CHECK(AsString(file.volume.data) == "\r\n");
}

TEST_CASE("Old magics and spelling variants are accepted", "[io][nrrd]") {
    TempDir dir;
    for (const char* magic : {"NRRD0001", "NRRD0002", "NRRD0003", "NRRD00.01"}) {
        INFO(magic);
        const fs::path path =
            MakeNrrd(dir, "m.nrrd", Replace(kShortHeader, "raw", "RAW"), ShortData(), magic);
        CHECK(ReadNrrd(path).volume.ValueAt(23) == 23.0);
    }
}

TEST_CASE("Spacings (nan means 1, negative flips the axis), 1-D and 2-D data", "[io][nrrd]") {
    TempDir dir;
    const HostVolume line = ReadNrrd(MakeNrrd(dir, "line.nrrd",
                                              "type: uchar\ndimension: 1\nsizes: 5\n"
                                              "spacings: 2.5\nencoding: raw\n",
                                              "abcde"))
                                .volume;
    VolumeGeometry want;
    want.size = {5, 1, 1};
    want.spacing = {2.5f, 1.0f, 1.0f};
    CheckGeometry(line.geometry, want);

    const HostVolume image = ReadNrrd(MakeNrrd(dir, "image.nrrd",
                                               "type: uchar\ndimension: 2\nsizes: 2 3\n"
                                               "spacings: NaN -0.5\nencoding: raw\n",
                                               "abcdef"))
                                 .volume;
    want.size = {2, 3, 1};
    want.spacing = {1.0f, 0.5f, 1.0f};
    want.axes = glm::mat3(1.0f);
    want.axes[1] = {0.0f, -1.0f, 0.0f};
    CheckGeometry(image.geometry, want);
}

TEST_CASE("Space directions and origin give spacing, axes and origin", "[io][nrrd]") {
    TempDir dir;
    const std::string data(24, 'v');
    const HostVolume v = ReadNrrd(MakeNrrd(dir, "space.nrrd",
                                           "type: uchar\ndimension: 3\nsizes: 2 3 4\n"
                                           "space: right-anterior-superior\n"
                                           "space directions: (0,0,2) ( 3 , 4 , 0 ) (-0.5,0,0)\n"
                                           "space origin: (10,-20,+30.5)\n"
                                           "spacings: nan nan nan\n"
                                           "kinds: space space space\nencoding: raw\n",
                                           data))
                             .volume;
    VolumeGeometry want;
    want.size = {2, 3, 4};
    want.spacing = {2.0f, 5.0f, 0.5f};
    want.origin = {10.0f, -20.0f, 30.5f};
    want.axes[0] = {0.0f, 0.0f, 1.0f};
    want.axes[1] = {0.6f, 0.8f, 0.0f};
    want.axes[2] = {-1.0f, 0.0f, 0.0f};
    CheckGeometry(v.geometry, want);
    CHECK(AsString(v.data) == data);

    // A 2-D image in a 2-D space: the missing third axis is perpendicular to the other two.
    const HostVolume image = ReadNrrd(MakeNrrd(dir, "plane.nrrd",
                                               "type: uchar\ndimension: 2\nsizes: 3 2\n"
                                               "space dimension: 2\n"
                                               "space directions: (0,2) (3,0)\n"
                                               "space origin: (1,2)\nencoding: raw\n",
                                               "abcdef"))
                                 .volume;
    want.size = {3, 2, 1};
    want.spacing = {2.0f, 3.0f, 1.0f};
    want.origin = {1.0f, 2.0f, 0.0f};
    want.axes[0] = {0.0f, 1.0f, 0.0f};
    want.axes[1] = {1.0f, 0.0f, 0.0f};
    want.axes[2] = {0.0f, 0.0f, -1.0f};
    CheckGeometry(image.geometry, want);

    // A 1-D line in 3-D space gets two perpendicular unit axes.
    const VolumeGeometry g = ReadNrrd(MakeNrrd(dir, "ray.nrrd",
                                               "type: uchar\ndimension: 1\nsizes: 2\n"
                                               "space: LPS\nspace directions: (0,0,4)\n"
                                               "encoding: raw\n",
                                               "ab"))
                                 .volume.geometry;
    CHECK(g.spacing == glm::vec3(4.0f, 1.0f, 1.0f));
    CHECK(std::abs(glm::determinant(g.axes)) == Approx(1.0f));
    CHECK(g.axes[0] == glm::vec3(0.0f, 0.0f, 1.0f));
}

// NrrdReadOptions::confine_data_files, for headers from others: data files in the header's folder
// or below it only, symbolic links resolved; by default anything NRRD allows.
TEST_CASE("Detached headers confined to their folder", "[io][nrrd][error]") {
    TempDir dir;
    fs::create_directories(dir / "headers" / "data");
    const std::string data = ShortData();
    test::WriteFile(dir / "headers" / "data" / "in.raw", data);
    test::WriteFile(dir / "out.raw", data);
    fs::create_symlink(dir / "out.raw", dir / "headers" / "link.raw");
    const NrrdReadOptions confined{true};
    const auto header = [&](const std::string& name, const std::string& file) {
        return MakeNrrd(dir, "headers/" + name, kShortHeader + "data file: " + file + "\n", "");
    };
    // Inside: relative, through "..", and absolute.
    for (const std::string& inside :
         {std::string("data/in.raw"), std::string("data/../data/in.raw"),
          (dir / "headers" / "data" / "in.raw").string()}) {
        INFO(inside);
        CHECK(AsString(ReadNrrd(header("in.nhdr", inside), confined).volume.data) == data);
    }
    // Outside: climbing out, absolute elsewhere, a link inside that points out.
    for (const std::string& outside :
         {std::string("../out.raw"), (dir / "out.raw").string(), std::string("link.raw")}) {
        INFO(outside);
        const fs::path path = header("out.nhdr", outside);
        CHECK(AsString(ReadNrrd(path).volume.data) == data);
        REQUIRE_THROWS_MATCHES(
            ReadNrrd(path, confined), IoError,
            MessageContains({"out.nhdr", "field 'data file'", outside,
                             "outside the header's folder", "confine_data_files"}));
        REQUIRE_THROWS_MATCHES(ReadNrrdChannels(path, nullptr, confined), IoError,
                               MessageContains({"outside the header's folder"}));
    }
}

TEST_CASE("Detached headers: data file, line skip, byte skip, gzip", "[io][nrrd]") {
    TempDir dir;
    fs::create_directories(dir / "data");
    const std::string data = ShortData();
    test::WriteFile(dir / "data" / "plain.raw", data);
    const fs::path a = MakeNrrd(dir, "a.nhdr", kShortHeader + "data file: ./data/plain.raw\n",
                                "data after a detached header is ignored");
    const NrrdFile file = ReadNrrd(a);
    CHECK(AsString(file.volume.data) == data);
    CHECK(file.header.data_file == dir / "data" / "plain.raw");

    // Line skip, then byte skip, in the data file; the header may end at the end of its file.
    test::WriteFile(dir / "data" / "skip.raw", "line one\nline two\r\n12345" + data);
    const fs::path b = dir / "b.nhdr";
    test::WriteFile(b, "NRRD0004\n" + kShortHeader +
                           "datafile: data/skip.raw\nlineskip: 2\n"
                           "byteskip: 5");
    CHECK(AsString(ReadNrrd(b).volume.data) == data);

    // byte skip -1: the data is the end of the file, after a header of any length.
    test::WriteFile(dir / "data" / "tail.raw", "some binary header" + data);
    const fs::path c = MakeNrrd(
        dir, "c.nhdr",
        kShortHeader + "data file: " + (dir / "data" / "tail.raw").string() + "\nbyte skip: -1\n");
    CHECK(AsString(ReadNrrd(c).volume.data) == data);

    // Attached headers take line and byte skips after the empty line too.
    const fs::path d = MakeNrrd(dir, "d.nrrd", kShortHeader + "line skip: 1\nbyte skip: 3\n",
                                "skipped line\nxyz" + data);
    CHECK(AsString(ReadNrrd(d).volume.data) == data);

    // gzip: the byte skip applies to the decompressed data.
    HostVolume volume = test::RandomVolume(VoxelType::kUInt16, {2, 3, 4}, 77);
    WriteNrrd(dir / "z.nrrd", volume, NrrdEncoding::kGzip, Endian::kBig);
    const std::string z = test::ReadFile(dir / "z.nrrd");
    test::WriteFile(dir / "data" / "z.gz", z.substr(z.find("\n\n") + 2));
    const fs::path e = MakeNrrd(dir, "e.nhdr",
                                "type: ushort\ndimension: 3\nsizes: 2 3 3\nendian: big\n"
                                "encoding: gzip\ndata file: data/z.gz\nbyte skip: 12\n");
    const HostVolume tail = ReadNrrd(e).volume;
    CHECK(AsString(tail.data) == AsString(volume.data).substr(12));
}

TEST_CASE("ASCII encoding", "[io][nrrd]") {
    TempDir dir;
    const HostVolume shorts = ReadNrrd(MakeNrrd(dir, "a.nrrd",
                                                "type: short\ndimension: 2\nsizes: 3 2\n"
                                                "encoding: ascii\n",
                                                "1 -2, 3\n+4\t5\n  32767\n"))
                                  .volume;
    CHECK(shorts.ToFloat() == std::vector<float>{1, -2, 3, 4, 5, 32767});
    const HostVolume floats = ReadNrrd(MakeNrrd(dir, "b.nrrd",
                                                "type: float\ndimension: 1\nsizes: 4\n"
                                                "encoding: text\n",
                                                "nan inf -1.5e3 0.1\n"))
                                  .volume;
    const std::vector<float> values = floats.ToFloat();
    CHECK(std::isnan(values[0]));
    CHECK(values[1] == std::numeric_limits<float>::infinity());
    CHECK(values[2] == -1500.0f);
    CHECK(values[3] == 0.1f);

    const std::string header = "type: uchar\ndimension: 1\nsizes: 3\nencoding: ascii\n";
    RequireReadError<IoError>(MakeNrrd(dir, "c.nrrd", header, "1 2\n"), {"truncated", "sizes"});
    RequireReadError<IoError>(MakeNrrd(dir, "d.nrrd", header, "1 2 3 4"), {"more", "sizes"});
    RequireReadError<IoError>(MakeNrrd(dir, "e.nrrd", header, "1 256 3"),
                              {"value 1", "unsigned char", "256"});
    RequireReadError<IoError>(MakeNrrd(dir, "f.nrrd", header, "1 x 3"), {"value 1", "'x'"});
}

TEST_CASE("ReadRaw and ReadVolumeFile", "[io][raw]") {
    TempDir dir;
    const HostVolume volume = test::RandomVolume(VoxelType::kInt32, {3, 4, 5}, 99);
    const std::string native = AsString(volume.data);
    test::WriteFile(dir / "v.raw", "HDR" + test::Swapped(native, 4));
    RawLayout layout;
    layout.type = VoxelType::kInt32;
    layout.size = {3, 4, 5};
    layout.spacing = {0.5f, 1.0f, 2.0f};
    layout.endian = Endian::kBig;
    layout.byte_skip = 3;
    const HostVolume raw = ReadRaw(dir / "v.raw", layout);
    CHECK(raw.data == volume.data);
    CHECK(raw.geometry.spacing == layout.spacing);
    CHECK(raw.geometry.size == layout.size);

    layout.byte_skip = 2;
    REQUIRE_THROWS_MATCHES(ReadRaw(dir / "v.raw", layout), IoError,
                           MessageContains({"v.raw", "243 bytes", "242"}));
    layout.byte_skip = 4;
    CHECK_THROWS_AS(ReadRaw(dir / "v.raw", layout), IoError);
    layout.byte_skip = 1000;
    CHECK_THROWS_AS(ReadRaw(dir / "v.raw", layout), IoError);
    layout.byte_skip = 3;
    layout.size.z = 0;
    CHECK_THROWS_AS(ReadRaw(dir / "v.raw", layout), InvalidArgument);
    layout.size = {100000, 100000, 100000};
    CHECK_THROWS_AS(ReadRaw(dir / "v.raw", layout), InvalidArgument);
    layout.size = {3, 4, 5};
    REQUIRE_THROWS_MATCHES(ReadRaw(dir / "missing.raw", layout), IoError,
                           MessageContains({"missing.raw"}));

    WriteNrrd(dir / "v.NRRD", volume);
    CHECK(ReadVolumeFile(dir / "v.NRRD").data == volume.data);
    REQUIRE_THROWS_MATCHES(ReadVolumeFile(dir / "v.raw"), IoError,
                           MessageContains({"v.raw", ".nrrd", ".nhdr", "ReadRaw"}));
}

TEST_CASE("Truncated, overlong and mismatched raw data", "[io][nrrd][error]") {
    TempDir dir;
    const std::string data = ShortData();
    RequireReadError<IoError>(MakeNrrd(dir, "short.nrrd", kShortHeader, data.substr(0, 47)),
                              {"truncated", "47 bytes", "sizes", "48"});
    RequireReadError<IoError>(MakeNrrd(dir, "long.nrrd", kShortHeader, data + "x"),
                              {"too long", "49 bytes", "sizes", "needs 48"});
    RequireReadError<IoError>(WithField(dir, "sizes: 2 3 4", "sizes: 2 3 5"),
                              {"truncated", "sizes", "60"});
    RequireReadError<IoError>(WithField(dir, "sizes: 2 3 4", "sizes: 2 3 3"),
                              {"too long", "sizes"});
    RequireReadError<IoError>(WithField(dir, "type: short", "type: int"),
                              {"truncated", "sizes", "'int'"});
    RequireReadError<IoError>(WithField(dir, "", "byte skip: 49"), {"field 'byte skip'", "49"});
    RequireReadError<IoError>(WithField(dir, "", "byte skip: -1", data.substr(1)),
                              {"truncated", "sizes"});
    RequireReadError<IoError>(WithField(dir, "", "line skip: 3", "one line\n"),
                              {"field 'line skip'", "1 of the 3"});
}

// The volume's data compressed by bzip2 (libbz2, which volart_io reads it with), as an attached
// NRRD.
std::string Bzip2Nrrd(const HostVolume& volume) {
    std::string data = AsString(volume.data);
    std::string packed(data.size() + data.size() / 100 + 600, '\0');
    unsigned packed_size = unsigned(packed.size());
    REQUIRE(BZ2_bzBuffToBuffCompress(packed.data(), &packed_size, data.data(),
                                     unsigned(data.size()), 9, 0, 0) == BZ_OK);
    const glm::ivec3 s = volume.geometry.size;
    return "NRRD0004\ntype: short\ndimension: 3\nsizes: " + std::to_string(s.x) + " " +
           std::to_string(s.y) + " " + std::to_string(s.z) +
           "\nendian: little\nencoding: bzip2\n\n" + packed.substr(0, packed_size);
}

TEST_CASE("Truncated, corrupt and overlong gzip and bzip2 data", "[io][nrrd][error]") {
    TempDir dir;
    const HostVolume volume = test::RandomVolume(VoxelType::kInt16, {2, 3, 4}, 3);
    WriteNrrd(dir / "gzip.nrrd", volume, NrrdEncoding::kGzip);
    test::WriteFile(dir / "bzip2.nrrd", Bzip2Nrrd(volume));
    for (const std::string codec : {"gzip", "bzip2"}) {
        INFO(codec);
        const std::string good = test::ReadFile(dir / (codec + ".nrrd"));
        const std::size_t data_at = good.find("\n\n") + 2;
        REQUIRE(AsString(ReadNrrd(dir / (codec + ".nrrd")).volume.data) == AsString(volume.data));

        for (std::size_t cut : {std::size_t(0), std::size_t(1), std::size_t(10),
                                good.size() - data_at - 4, good.size() - data_at - 1}) {
            INFO(codec << " bytes kept: " << cut);
            test::WriteFile(dir / "cut.nrrd", good.substr(0, data_at + cut));
            RequireReadError<IoError>(dir / "cut.nrrd", {codec, "truncated"});
        }
        std::string corrupt = good;
        corrupt[data_at] = 'X';  // the magic
        test::WriteFile(dir / "magic.nrrd", corrupt);
        RequireReadError<IoError>(dir / "magic.nrrd", {codec, "corrupt"});
        corrupt = good;
        // gzip's CRC, bzip2's stream CRC (a flip in the middle of bzip2 may hit bits that do not
        // change the output, such as the code lengths of symbols that never occur).
        corrupt[good.size() - (codec == "gzip" ? 6 : 3)] ^= 0x55;
        test::WriteFile(dir / "crc.nrrd", corrupt);
        RequireReadError<IoError>(dir / "crc.nrrd", {codec, "corrupt"});

        test::WriteFile(dir / "more.nrrd", Replace(good, "sizes: 2 3 4", "sizes: 2 3 3"));
        RequireReadError<IoError>(dir / "more.nrrd",
                                  {codec, "too long", "more than 36 bytes", "sizes"});
        test::WriteFile(dir / "less.nrrd", Replace(good, "sizes: 2 3 4", "sizes: 2 3 5"));
        RequireReadError<IoError>(dir / "less.nrrd", {codec, "truncated", "48 bytes", "sizes"});

        // Concatenated members or streams are one stream; junk after the last is ignored, as
        // gzip and bzip2 do.
        const std::string member = good.substr(data_at);
        const std::string header = Replace(good.substr(0, data_at), "sizes: 2 3 4", "sizes: 2 3 8");
        test::WriteFile(dir / "twice.nrrd", header + member + member + "junk");
        CHECK(AsString(ReadNrrd(dir / "twice.nrrd").volume.data) ==
              AsString(volume.data) + AsString(volume.data));
    }
}

TEST_CASE("Huge sizes fail before anything is allocated", "[io][nrrd][error]") {
    TempDir dir;
    const auto start = std::chrono::steady_clock::now();
    RequireReadError<IoError>(WithField(dir, "sizes: 2 3 4", "sizes: 100000 100000 100000"),
                              {"field 'sizes'", "64 GiB"});
    RequireReadError<IoError>(
        WithField(dir, "sizes: 2 3 4", "sizes: 2147483647 2147483647 2147483647"),
        {"field 'sizes'", "64 GiB"});
    RequireReadError<IoError>(WithField(dir, "sizes: 2 3 4", "sizes: 2 3 4294967296"),
                              {"field 'sizes'", "2147483647"});
    RequireReadError<IoError>(WithField(dir, "sizes: 2 3 4", "sizes: 2 3 99999999999999999999"),
                              {"field 'sizes'"});
    // Just below the limit: only the data check stands between this header and a 60 GB buffer.
    const std::string huge = "type: uchar\ndimension: 3\nsizes: 4000 4000 4000\nencoding: ";
    RequireReadError<IoError>(MakeNrrd(dir, "raw.nrrd", huge + "raw\n", "tiny"),
                              {"truncated", "sizes", "64000000000"});
    RequireReadError<IoError>(MakeNrrd(dir, "gz.nrrd", huge + "gzip\n", std::string(1000, 'z')),
                              {"truncated", "gzip", "sizes"});
    RequireReadError<IoError>(MakeNrrd(dir, "txt.nrrd", huge + "ascii\n", "1 2 3"),
                              {"truncated", "sizes"});
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
}

TEST_CASE("Malformed header fields name the file and the field", "[io][nrrd][error]") {
    TempDir dir;
    struct Case {
        const char* from;
        const char* to;
        std::vector<std::string> parts;
    };
    const Case cases[] = {
        {"type: short", "type: quaternion", {"field 'type'", "unknown type", "quaternion"}},
        {"type: short\n", "", {"field 'type'", "missing"}},
        {"sizes: 2 3 4\n", "", {"field 'sizes'", "missing"}},
        {"encoding: raw\n", "", {"field 'encoding'", "missing"}},
        {"dimension: 3\n", "", {"field 'dimension'", "missing"}},
        {"endian: little\n", "", {"field 'endian'", "missing", "short"}},
        {"endian: little", "endian: middle", {"field 'endian'", "middle"}},
        {"sizes: 2 3 4",
         "sizes: 2 0 4",
         {"field 'sizes'", "expected 3 positive integers", "'2 0 4'"}},
        {"sizes: 2 3 4", "sizes: 2 -3 4", {"field 'sizes'", "'2 -3 4'"}},
        {"sizes: 2 3 4", "sizes: 2 3", {"field 'sizes'", "expected 3"}},
        {"sizes: 2 3 4", "sizes: 2 3 4 1", {"field 'sizes'", "expected 3"}},
        {"sizes: 2 3 4", "sizes: 2 3 four", {"field 'sizes'", "four"}},
        {"dimension: 3", "dimension: 0", {"field 'dimension'", "'0'"}},
        {"dimension: 3", "dimension: three", {"field 'dimension'", "three"}},
        {"encoding: raw", "encoding: zip", {"field 'encoding'", "unknown encoding 'zip'"}},
        {"", "spacings: 1 abc 1", {"field 'spacings'", "abc"}},
        {"", "spacings: 1 1", {"field 'spacings'", "expected 3"}},
        {"", "spacings: 1 0 1", {"field 'spacings'"}},
        {"", "spacings: 1 inf 1", {"field 'spacings'"}},
        {"", "space origin: (0,0,0)", {"field 'space origin'", "space dimension"}},
        {"", "space: LPS\nspace origin: (0,nan,0)", {"field 'space origin'", "nan"}},
        {"", "space: LPS\nspace origin: (0,0)", {"field 'space origin'", "3 finite"}},
        {"",
         "space: LPS\nspace directions: (1,0,0) (0,inf,0) (0,0,1)",
         {"field 'space directions'", "axis 1"}},
        {"",
         "space: LPS\nspace directions: (1,0,0) (0,0,0) (0,0,1)",
         {"field 'space directions'", "non-zero"}},
        {"",
         "space: LPS\nspace directions: (1,0,0) (0,1,0)",
         {"field 'space directions'", "3 vectors"}},
        {"",
         "space: LPS\nspace directions: (1,0,0) (0,1,0) (1,1,0)",
         {"field 'space directions'", "linearly dependent"}},
        {"",
         "space directions: (1,0,0) (0,1,0) (0,0,1)",
         {"field 'space directions'", "needs field 'space'"}},
        {"",
         "space: LPS\nspace directions: (1,0,0) (0,1,0) (0,0,1)\nspacings: 1 nan nan",
         {"field 'spacings'", "axis 0"}},
        {"", "space: up-down-sideways", {"field 'space'", "up-down-sideways"}},
        {"", "space: RAS\nspace dimension: 2", {"field 'space dimension'", "contradicts"}},
        {"", "byte skip: -2", {"field 'byte skip'", "-2"}},
        {"", "line skip: x", {"field 'line skip'"}},
        {"", "min: low", {"field 'min'", "low"}},
        {"", "labels: \"x\" \"y\"", {"field 'labels'", "3 quoted"}},
        {"", "units: mm mm mm", {"field 'units'"}},
        {"", "centers: cell cell middle", {"field 'centers'", "middle"}},
        {"", "thicknesses: 1 2", {"field 'thicknesses'"}},
        {"", "kinds: domain domain", {"field 'kinds'", "expected 3"}},
        {"", "type: float", {"field 'type'", "given twice", "lines 2 and 7"}},
        {"", "data file:", {"field 'data file'", "empty"}},
        {"", "this line has no colon", {"line 7", "expected '<field>: <value>'"}},
        {"", ":=value", {"line 7", "no key"}},
    };
    for (const Case& c : cases) {
        INFO("replacing '" << c.from << "' by '" << c.to << "'");
        RequireReadError<IoError>(WithField(dir, c.from, c.to), c.parts);
    }
}

TEST_CASE("Valid NRRD features this reader does not support are Unsupported", "[io][nrrd][error]") {
    TempDir dir;
    struct Case {
        const char* from;
        const char* to;
        std::vector<std::string> parts;
    };
    const Case cases[] = {
        {"type: short", "type: int64", {"field 'type'", "int64"}},
        {"type: short", "type: unsigned long long int", {"field 'type'"}},
        {"type: short", "type: block", {"field 'type'", "block"}},
        {"dimension: 3\nsizes: 2 3 4",
         "dimension: 4\nsizes: 2 3 4 1",
         {"field 'dimension'", "4-D"}},
        {"encoding: raw", "encoding: hex", {"field 'encoding'", "hex"}},
        {"encoding: raw", "encoding: ascii\nbyte skip: -1", {"field 'byte skip'", "ascii"}},
        {"", "kinds: RGB-color domain domain", {"field 'kinds'", "axis 0", "RGB-color"}},
        {"",
         "space: RAS\nspace directions: none (0,1,0) (0,0,1)",
         {"field 'space directions'", "none"}},
        {"", "space: RAST", {"field 'space'", "4-D"}},
        {"", "space dimension: 5", {"field 'space dimension'", "5-D"}},
        {"", "data file: LIST", {"field 'data file'", "LIST"}},
        {"", "data file: slice%03d.raw 1 4 1 2", {"field 'data file'", "numbered"}},
    };
    for (const Case& c : cases) {
        INFO("replacing '" << c.from << "' by '" << c.to << "'");
        RequireReadError<Unsupported>(WithField(dir, c.from, c.to), c.parts);
    }
    RequireReadError<Unsupported>(MakeNrrd(dir, "v9.nrrd", kShortHeader, ShortData(), "NRRD0009"),
                                  {"magic", "NRRD0009"});
}

TEST_CASE("Broken files: empty, bad magic, unterminated header, missing data file",
          "[io][nrrd][error]") {
    TempDir dir;
    test::WriteFile(dir / "empty.nrrd", "");
    RequireReadError<IoError>(dir / "empty.nrrd", {"empty"});
    test::WriteFile(dir / "png.nrrd", "\x89PNG\r\n\x1a\n" + std::string(100, '\0'));
    RequireReadError<IoError>(dir / "png.nrrd", {"magic", "not a NRRD file"});
    test::WriteFile(dir / "blob.nrrd", std::string(100000, 'N'));
    RequireReadError<IoError>(dir / "blob.nrrd", {"magic", "not a NRRD file"});
    RequireReadError<IoError>(MakeNrrd(dir, "nrrx.nrrd", kShortHeader, ShortData(), "NRRX0004"),
                              {"magic", "NRRX0004"});
    test::WriteFile(dir / "open.nrrd", "NRRD0004\n" + kShortHeader);
    RequireReadError<IoError>(dir / "open.nrrd", {"header", "empty line"});
    test::WriteFile(dir / "glued.nrrd", "NRRD0004\n" + kShortHeader + ShortData());
    RequireReadError<IoError>(dir / "glued.nrrd", {"line 7"});
    RequireReadError<IoError>(
        MakeNrrd(dir, "lost.nhdr", kShortHeader + "data file: gone/missing.raw\n"),
        {"field 'data file'", "missing.raw", "no such file"});
    RequireReadError<IoError>(MakeNrrd(dir, "dir.nhdr", kShortHeader + "data file: .\n"),
                              {"field 'data file'", "directory"});
    RequireReadError<IoError>(dir / "nothing.nrrd", {"cannot open"});
}

}  // namespace
}  // namespace volart
