// Tests of the NIfTI reader: a cross-check against nibabel (nifti_cases.py writes NIfTI-1 and
// NIfTI-2 files, plain and gzip, of every supported type, scaled, placed by sform, qform or
// pixdim, in either byte order, and what nibabel reads back from them), hand-made headers for
// scaling and placement rules, and malformed or unsupported files, each of which must fail with an
// error that names the file and the problem.
#include <nifti2_io.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compare.hpp"
#include "io_test_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using test::MessageContains;
using test::TempDir;

// ----- the nibabel cross-check -----

struct Case {
    std::string file, type;
    glm::ivec3 size;
    int version = 0;
    bool compressed = false, big_endian = false, scaled = false;
    std::string placement;
    double tol_abs = 0.0;
    std::vector<double> affine;  // 3x4, row by row
};

std::vector<Case> ReadCases(const fs::path& list) {
    std::ifstream in(list);
    REQUIRE(in.good());
    std::vector<Case> cases;
    for (std::string line; std::getline(in, line);) {
        std::istringstream s(line);
        Case c;
        int compressed, big, scaled;
        s >> c.file >> c.type >> c.size.x >> c.size.y >> c.size.z >> c.version >> compressed >>
            big >> scaled >> c.placement >> c.tol_abs;
        c.compressed = compressed, c.big_endian = big, c.scaled = scaled;
        c.affine.resize(12);
        for (double& a : c.affine) s >> a;
        REQUIRE(!s.fail());
        cases.push_back(c);
    }
    return cases;
}

std::vector<double> ReadValues(const fs::path& path) {
    const std::string bytes = test::ReadFile(path);
    std::vector<double> values(bytes.size() / sizeof(double));
    std::memcpy(values.data(), bytes.data(), values.size() * sizeof(double));
    return values;
}

VoxelType ExpectedType(const Case& c) {
    if (c.type == "float64") return VoxelType::kDouble;
    if (c.scaled || c.type == "float32") return VoxelType::kFloat;
    const std::pair<const char*, VoxelType> types[] = {
        {"uint8", VoxelType::kUInt8},   {"int8", VoxelType::kInt8},
        {"uint16", VoxelType::kUInt16}, {"int16", VoxelType::kInt16},
        {"uint32", VoxelType::kUInt32}, {"int32", VoxelType::kInt32}};
    for (const auto& [name, type] : types) {
        if (c.type == name) return type;
    }
    FAIL("unknown type " << c.type);
    return VoxelType::kFloat;
}

TEST_CASE("NIfTI: files nibabel writes read to nibabel's voxels and affine", "[io][nifti]") {
    TempDir dir;
    const std::uint32_t seed = test::FreshSeed();
    std::printf("nifti_cases.py seed %u (replay with VOLART_TEST_SEED)\n", seed);
    INFO("nifti_cases.py seed " << seed << " (replay with VOLART_TEST_SEED)");
    const std::string command = test::Quote(VOLART_PYTHON3) + " " +
                                test::Quote(VOLART_NIFTI_CASES) + " " + test::Quote(dir.path()) +
                                " " + std::to_string(seed);
    const int status = test::Run(command, dir / "python.log");
    INFO(command << "\n" << test::ReadFile(dir / "python.log"));
    REQUIRE(status == 0);
    const std::vector<Case> cases = ReadCases(dir / "cases.txt");
    REQUIRE(cases.size() == 224);
    for (const Case& c : cases) {
        INFO("case " << c.file);
        const NiftiFile file = ReadNifti(dir / c.file);
        const HostVolume& volume = file.volume;
        CHECK(file.header.version == c.version);
        CHECK(file.header.compressed == c.compressed);
        CHECK(file.header.endian == (c.big_endian ? Endian::kBig : Endian::kLittle));
        CHECK(file.header.scaled == c.scaled);
        CHECK(file.header.placement == c.placement);
        CHECK(volume.type == ExpectedType(c));
        CHECK(volume.geometry.size == c.size);
        std::vector<double> got(volume.geometry.VoxelCount());
        for (std::size_t i = 0; i < got.size(); ++i) got[i] = volume.ValueAt(i);
        // Exact unless scaled; then nibabel's float32 arithmetic against volart's double.
        VOLART_CHECK_CLOSE(got, ReadValues(dir / (c.file + ".values")),
                           (test::Tolerance{c.tol_abs, c.scaled ? 1e-6 : 0.0}));
        const glm::mat4 m = volume.geometry.IndexToSpace();
        std::vector<double> affine;
        double largest = 0.0;
        for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 4; ++k) {
                affine.push_back(m[k][r]);
                largest = std::max(largest, std::abs(c.affine[std::size_t(r * 4 + k)]));
            }
        }
        VOLART_CHECK_CLOSE(affine, c.affine, (test::Tolerance{1e-5 * largest, 1e-5}));
    }
}

// ----- hand-made headers -----

// A valid little-endian header (nifti_1_header or nifti_2_header) for a 2 x 3 x 4 INT16 volume,
// placed by pixdim.
template <class Header>
Header MakeHeader() {
    constexpr bool one = sizeof(Header) == 348;
    Header h;
    std::memset(&h, 0, sizeof h);
    h.sizeof_hdr = sizeof h;
    std::memcpy(h.magic, one ? "n+1" : "n+2\0\r\n\032\n", sizeof h.magic);
    h.dim[0] = 3;
    h.dim[1] = 2, h.dim[2] = 3, h.dim[3] = 4;
    for (int i = 4; i < 8; ++i) h.dim[i] = 1;
    h.datatype = NIFTI_TYPE_INT16;
    h.bitpix = 16;
    h.pixdim[0] = 1.0f;
    h.pixdim[1] = 0.5f, h.pixdim[2] = 1.5f, h.pixdim[3] = 2.0f;
    h.vox_offset = one ? 352 : 544;
    return h;
}

nifti_1_header Header1() { return MakeHeader<nifti_1_header>(); }
nifti_2_header Header2() { return MakeHeader<nifti_2_header>(); }

// The 24 INT16 voxels 0, -1, 2, -3, ... little-endian.
std::string Voxels(int count = 24) {
    std::string data;
    for (int i = 0; i < count; ++i) {
        const std::int16_t v = std::int16_t(i % 2 ? -i : i);
        data.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    return data;
}

// Header, extension flag (zeros up to vox_offset) and data.
template <class Header>
fs::path WriteNifti(const TempDir& dir, const std::string& name, const Header& h,
                    const std::string& data = Voxels(), std::size_t header_bytes = sizeof(Header)) {
    std::string bytes(reinterpret_cast<const char*>(&h), sizeof h);
    bytes.resize(header_bytes);
    if (header_bytes == sizeof h && std::size_t(h.vox_offset) > bytes.size()) {
        bytes.resize(std::size_t(h.vox_offset), '\0');
    }
    bytes += data;
    const fs::path path = dir / name;
    if (name.ends_with(".gz")) {
        gzFile out = gzopen(path.c_str(), "wb");
        REQUIRE(out);
        REQUIRE(gzwrite(out, bytes.data(), unsigned(bytes.size())) == int(bytes.size()));
        REQUIRE(gzclose(out) == Z_OK);
    } else {
        test::WriteFile(path, bytes);
    }
    return path;
}

template <class Error>
void RequireError(const fs::path& path, std::vector<std::string> parts) {
    parts.push_back(path.filename().string());
    REQUIRE_THROWS_MATCHES(ReadNifti(path), Error, MessageContains(parts));
}

TEST_CASE("NIfTI: a hand-made header reads to its voxels and pixdim spacing", "[io][nifti]") {
    TempDir dir;
    for (const char* name : {"a.nii", "a.nii.gz"}) {
        INFO(name);
        const NiftiFile one = ReadNifti(WriteNifti(dir, name, Header1()));
        const NiftiFile two = ReadNifti(WriteNifti(dir, std::string("2") + name, Header2()));
        for (const NiftiFile* file : {&one, &two}) {
            CHECK(file->volume.type == VoxelType::kInt16);
            CHECK(file->volume.geometry.size == glm::ivec3(2, 3, 4));
            CHECK(file->volume.geometry.spacing == glm::vec3(0.5f, 1.5f, 2.0f));
            CHECK(file->volume.geometry.origin == glm::vec3(0.0f));
            CHECK(file->header.placement == "pixdim");
            CHECK(!file->header.scaled);
            CHECK(file->volume.ValueAt(23) == -23.0);
            CHECK(file->volume.ValueAt(22) == 22.0);
        }
        CHECK(one.header.version == 1);
        CHECK(two.header.version == 2);
    }
    // ReadVolumeFile dispatches by name, in any case.
    const fs::path upper = WriteNifti(dir, "B.NII.GZ", Header1());
    CHECK(ReadVolumeFile(upper).geometry.size == glm::ivec3(2, 3, 4));
    CHECK(ReadVolumeFile(WriteNifti(dir, "c.nii", Header2())).ValueAt(1) == -1.0);
    CHECK(IsNiftiPath("x.Nii"));
    CHECK(!IsNiftiPath("x.nrrd"));
    CHECK(!IsNiftiPath(".nii"));
}

TEST_CASE("NIfTI: scaling applies unless the slope is 0 or NaN or the pair is (1, 0)",
          "[io][nifti]") {
    TempDir dir;
    nifti_1_header h = Header1();
    h.scl_slope = 0.5f, h.scl_inter = -3.0f;
    const HostVolume scaled = ReadNifti(WriteNifti(dir, "s.nii", h)).volume;
    REQUIRE(scaled.type == VoxelType::kFloat);
    for (std::size_t i = 0; i < 24; ++i) {
        const double raw = i % 2 ? -double(i) : double(i);
        CHECK(scaled.ValueAt(i) == raw * 0.5 - 3.0);
    }
    for (const auto& [slope, inter] :
         {std::pair{0.0f, 5.0f}, std::pair{std::numeric_limits<float>::quiet_NaN(), 5.0f},
          std::pair{1.0f, 0.0f}}) {
        INFO("slope " << slope << " inter " << inter);
        h.scl_slope = slope, h.scl_inter = inter;
        const NiftiFile plain = ReadNifti(WriteNifti(dir, "p.nii", h));
        CHECK(plain.volume.type == VoxelType::kInt16);
        CHECK(!plain.header.scaled);
        CHECK(plain.volume.ValueAt(3) == -3.0);
    }
    nifti_2_header d = Header2();
    d.datatype = NIFTI_TYPE_FLOAT64, d.bitpix = 64;
    std::string data;
    for (int i = 0; i < 24; ++i) {
        const double v = i * 0.25;
        data.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    d.scl_slope = 4.0, d.scl_inter = 1.0;
    const HostVolume doubles = ReadNifti(WriteNifti(dir, "d.nii", d, data)).volume;
    CHECK(doubles.type == VoxelType::kDouble);
    CHECK(doubles.ValueAt(5) == 6.0);
}

TEST_CASE("NIfTI: the sform wins over the qform, the qform over pixdim", "[io][nifti]") {
    TempDir dir;
    nifti_1_header h = Header1();
    h.qform_code = 1;
    h.quatern_b = 0.0f, h.quatern_c = 0.0f, h.quatern_d = 1.0f;  // 180 degrees about z
    h.qoffset_x = 10.0f, h.qoffset_y = 20.0f, h.qoffset_z = 30.0f;
    NiftiFile q = ReadNifti(WriteNifti(dir, "q.nii", h));
    CHECK(q.header.placement == "qform");
    CHECK(q.volume.geometry.origin == glm::vec3(10, 20, 30));
    CHECK(q.volume.geometry.spacing == glm::vec3(0.5f, 1.5f, 2.0f));
    CHECK(q.volume.geometry.axes[0] == glm::vec3(-1, 0, 0));
    CHECK(q.volume.geometry.axes[1] == glm::vec3(0, -1, 0));
    h.sform_code = 2;
    const float rows[3][4] = {{0, 3, 0, -1}, {2, 0, 0, -2}, {0, 0, 4, -3}};
    std::memcpy(h.srow_x, rows[0], sizeof rows[0]);
    std::memcpy(h.srow_y, rows[1], sizeof rows[1]);
    std::memcpy(h.srow_z, rows[2], sizeof rows[2]);
    NiftiFile s = ReadNifti(WriteNifti(dir, "s.nii", h));
    CHECK(s.header.placement == "sform");
    CHECK(s.volume.geometry.origin == glm::vec3(-1, -2, -3));
    CHECK(s.volume.geometry.spacing == glm::vec3(2, 3, 4));
    CHECK(s.volume.geometry.axes[0] == glm::vec3(0, 1, 0));
    CHECK(s.volume.geometry.axes[1] == glm::vec3(1, 0, 0));
}

// ----- malformed and unsupported files -----

TEST_CASE("NIfTI: malformed headers name the field", "[io][nifti][error]") {
    TempDir dir;
    RequireError<IoError>(WriteNifti(dir, "empty.nii", Header1(), "", 0),
                          {"not a NIfTI file", "only 0 bytes"});
    nifti_1_header h = Header1();
    h.sizeof_hdr = 349;
    RequireError<IoError>(WriteNifti(dir, "size.nii", h),
                          {"not a NIfTI file", "'sizeof_hdr' is 349", "348", "540"});
    test::WriteFile(dir / "nrrd.nii", "NRRD0004\ntype: short\n");
    RequireError<IoError>(dir / "nrrd.nii", {"not a NIfTI file", "sizeof_hdr"});
    RequireError<IoError>(WriteNifti(dir, "short.nii", Header1(), "", 200),
                          {"truncated NIfTI-1 header", "200 of 348 bytes"});
    RequireError<IoError>(WriteNifti(dir, "short2.nii.gz", Header2(), "", 300),
                          {"truncated NIfTI-2 header", "300 of 540 bytes"});
    h = Header1();
    std::memcpy(h.magic, "abc", 4);
    RequireError<IoError>(WriteNifti(dir, "magic.nii", h), {"field 'magic'", "'abc'", "n+1"});
    nifti_2_header h2 = Header2();
    h2.magic[4] = 'x';
    RequireError<IoError>(WriteNifti(dir, "magic2.nii", h2), {"field 'magic'", "n+2"});
    const auto with_dim = [&](int index, int value) {
        nifti_1_header d = Header1();
        d.dim[index] = short(value);
        return WriteNifti(dir, "dim.nii", d);
    };
    RequireError<IoError>(with_dim(0, 0), {"field 'dim'", "dim[0] is 0", "1 to 7"});
    RequireError<IoError>(with_dim(0, 8), {"field 'dim'", "dim[0] is 8"});
    RequireError<IoError>(with_dim(2, 0), {"field 'dim'", "dim[2] is 0", "at least 1"});
    RequireError<IoError>(with_dim(3, -4), {"field 'dim'", "dim[3] is -4"});
    h = Header1();
    h.bitpix = 8;
    RequireError<IoError>(WriteNifti(dir, "bitpix.nii", h),
                          {"field 'bitpix'", "8 contradicts datatype INT16", "16 bits"});
    h = Header1();
    h.vox_offset = 100.0f;
    RequireError<IoError>(WriteNifti(dir, "offset.nii", h), {"field 'vox_offset'", "100", "352"});
    h = Header1();
    h.pixdim[2] = std::numeric_limits<float>::quiet_NaN();
    RequireError<IoError>(WriteNifti(dir, "pixnan.nii", h),
                          {"field 'pixdim'", "pixdim[2] is nan", "positive finite"});
    h = Header1();
    h.pixdim[1] = 0.0f;
    h.qform_code = 1;
    RequireError<IoError>(WriteNifti(dir, "pix0.nii", h), {"field 'pixdim'", "pixdim[1] is 0"});
    h = Header1();
    h.qform_code = 1;
    h.quatern_b = 0.9f, h.quatern_c = 0.9f;
    RequireError<IoError>(WriteNifti(dir, "quat.nii", h), {"unit quaternion"});
    h = Header1();
    h.sform_code = 1;
    h.srow_x[0] = 1.0f, h.srow_y[1] = 1.0f;
    h.srow_z[2] = std::numeric_limits<float>::infinity();
    RequireError<IoError>(WriteNifti(dir, "sinf.nii", h), {"field 'srow_z'", "element 2 is inf"});
    h.srow_z[2] = 0.0f;
    RequireError<IoError>(WriteNifti(dir, "szero.nii", h),
                          {"field 'sform'", "axis 2 has length 0"});
    h.srow_x[2] = 1.0f;  // the third axis along the first
    RequireError<IoError>(WriteNifti(dir, "sdep.nii", h), {"field 'sform'", "linearly dependent"});
    h = Header1();
    h.scl_slope = 2.0f, h.scl_inter = std::numeric_limits<float>::quiet_NaN();
    RequireError<IoError>(WriteNifti(dir, "inter.nii", h), {"field 'scl_inter'", "nan"});
}

TEST_CASE("NIfTI: data that is short, long or too large is refused", "[io][nifti][error]") {
    TempDir dir;
    const std::string data = Voxels();
    RequireError<IoError>(WriteNifti(dir, "t.nii", Header1(), data.substr(0, 47)),
                          {"truncated", "has 399 bytes", "48 bytes of voxels at vox_offset 352"});
    RequireError<IoError>(WriteNifti(dir, "t.nii.gz", Header1(), data.substr(0, 47)),
                          {"truncated", "after 47 of 48 bytes of voxels"});
    RequireError<IoError>(WriteNifti(dir, "l.nii", Header2(), data + "x"), {"too long"});
    RequireError<IoError>(WriteNifti(dir, "l.nii.gz", Header2(), data + "x"), {"too long"});
    // A gzip stream cut short: zlib reports the missing end.
    const std::string whole = test::ReadFile(WriteNifti(dir, "whole.nii.gz", Header1()));
    test::WriteFile(dir / "cut.nii.gz", whole.substr(0, whole.size() - 12));
    REQUIRE_THROWS_MATCHES(ReadNifti(dir / "cut.nii.gz"), IoError, MessageContains({"cut.nii.gz"}));
    // 2^62 bytes of voxels: refused before any allocation.
    nifti_2_header h = Header2();
    h.dim[1] = std::int64_t(1) << 30, h.dim[2] = std::int64_t(1) << 30, h.dim[3] = 2;
    RequireError<IoError>(WriteNifti(dir, "huge.nii", h), {"field 'dim'", "64 GiB"});
    h.dim[1] = std::int64_t(1) << 40, h.dim[2] = 1, h.dim[3] = 1;
    RequireError<IoError>(WriteNifti(dir, "wide.nii", h),
                          {"field 'dim'", "dim[1] is 1099511627776"});
    RequireError<IoError>(dir / "missing.nii", {"cannot open"});
}

TEST_CASE("NIfTI: unsupported types, series and two-file headers name what is refused",
          "[io][nifti][error]") {
    TempDir dir;
    const std::pair<int, const char*> types[] = {{NIFTI_TYPE_RGB24, "RGB24"},
                                                 {NIFTI_TYPE_RGBA32, "RGBA32"},
                                                 {NIFTI_TYPE_COMPLEX64, "COMPLEX64"},
                                                 {NIFTI_TYPE_INT64, "INT64"},
                                                 {NIFTI_TYPE_UINT64, "UINT64"},
                                                 {NIFTI_TYPE_FLOAT128, "FLOAT128"},
                                                 {DT_BINARY, "BINARY"},
                                                 {77, "code 77"}};
    for (const auto& [code, name] : types) {
        nifti_1_header h = Header1();
        h.datatype = short(code);
        RequireError<Unsupported>(WriteNifti(dir, "type.nii", h),
                                  {"field 'datatype'", name, "not supported", "FLOAT64"});
    }
    nifti_1_header h = Header1();
    h.dim[0] = 4, h.dim[4] = 3;
    RequireError<Unsupported>(WriteNifti(dir, "series.nii", h, Voxels(72)),
                              {"field 'dim'", "dim[4] is 3", "series of 3 volumes"});
    nifti_2_header h2 = Header2();
    h2.dim[0] = 5, h2.dim[5] = 3;
    RequireError<Unsupported>(WriteNifti(dir, "vector.nii.gz", h2, Voxels(72)),
                              {"field 'dim'", "dim[5] is 3", "values per voxel"});
    h2.dim[5] = 1, h2.dim[0] = 4;  // one volume of a series: a 3-D volume
    CHECK(ReadNifti(WriteNifti(dir, "one.nii", h2)).volume.geometry.size == glm::ivec3(2, 3, 4));
    h = Header1();
    std::memcpy(h.magic, "ni1", 4);
    RequireError<Unsupported>(WriteNifti(dir, "pair.nii", h), {"field 'magic'", "separate .img"});
}

}  // namespace
}  // namespace volart
