// The NIfTI-1 and NIfTI-2 reader. The header is read with zlib (which reads plain and gzip files
// alike) into libnifti's header structs, byte-swapped by libnifti when needed, and checked field
// by field against NIfTI's rules before any voxel memory is allocated; libnifti also names the
// types and units and turns the qform's quaternion into a matrix. The voxels are read here, not by
// nifti_image_load, which replaces NaN and infinite floats by 0 and reports problems only on
// stderr (and only at a debug level).
#include <nifti2_io.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "file_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart {
namespace {

namespace fs = std::filesystem;
using io_detail::Printable;
constexpr auto Number = io_detail::NumberText;
using io_detail::ThrowIoError;

static_assert(sizeof(nifti_1_header) == 348 && sizeof(nifti_2_header) == 540);

// The header fields the reader uses, widened to NIfTI-2's types.
struct Fields {
    std::string magic;
    std::int64_t dim[8];
    int datatype;
    int bitpix;
    double pixdim[8];
    double vox_offset;
    double scl_slope;
    double scl_inter;
    int qform_code;
    int sform_code;
    double quatern[3];  // b, c, d
    double qoffset[3];  // x, y, z
    double srow[3][4];
    int xyzt_units;
    std::string description;
};

template <class Header>
Fields FieldsOf(const Header& h) {
    Fields f;
    f.magic.assign(h.magic, sizeof h.magic);
    for (int i = 0; i < 8; ++i) {
        f.dim[i] = h.dim[i];
        f.pixdim[i] = h.pixdim[i];
    }
    f.datatype = h.datatype;
    f.bitpix = h.bitpix;
    f.vox_offset = double(h.vox_offset);
    f.scl_slope = h.scl_slope;
    f.scl_inter = h.scl_inter;
    f.qform_code = h.qform_code;
    f.sform_code = h.sform_code;
    f.quatern[0] = h.quatern_b;
    f.quatern[1] = h.quatern_c;
    f.quatern[2] = h.quatern_d;
    f.qoffset[0] = h.qoffset_x;
    f.qoffset[1] = h.qoffset_y;
    f.qoffset[2] = h.qoffset_z;
    for (int c = 0; c < 4; ++c) {
        f.srow[0][c] = h.srow_x[c];
        f.srow[1][c] = h.srow_y[c];
        f.srow[2][c] = h.srow_z[c];
    }
    f.xyzt_units = h.xyzt_units;
    const std::size_t length = strnlen(h.descrip, sizeof h.descrip);
    f.description.assign(h.descrip, length);
    f.description.erase(f.description.find_last_not_of(' ') + 1);
    return f;
}

struct NiftiType {
    int code;
    VoxelType type;
};

constexpr NiftiType kNiftiTypes[] = {
    {NIFTI_TYPE_UINT8, VoxelType::kUInt8},   {NIFTI_TYPE_INT8, VoxelType::kInt8},
    {NIFTI_TYPE_UINT16, VoxelType::kUInt16}, {NIFTI_TYPE_INT16, VoxelType::kInt16},
    {NIFTI_TYPE_UINT32, VoxelType::kUInt32}, {NIFTI_TYPE_INT32, VoxelType::kInt32},
    {NIFTI_TYPE_FLOAT32, VoxelType::kFloat}, {NIFTI_TYPE_FLOAT64, VoxelType::kDouble},
};

std::string TypeName(int code) {
    return nifti_datatype_string(code) + std::string(" (code ") + std::to_string(code) + ")";
}

// A file read through zlib, plain or gzip; closed on every path out.
class GzInput {
  public:
    explicit GzInput(const fs::path& path) : path_(path) {
        errno = 0;
        file_ = gzopen(path.c_str(), "rb");
        if (!file_) ThrowIoError(path, "cannot open: " + io_detail::ErrnoText());
    }
    ~GzInput() { gzclose(file_); }
    GzInput(const GzInput&) = delete;
    GzInput& operator=(const GzInput&) = delete;

    // Reads up to `bytes`; returns how many came (fewer only at the end of the data).
    std::uint64_t Read(void* data, std::uint64_t bytes) {
        std::uint64_t done = 0;
        while (done < bytes) {
            const unsigned chunk = unsigned(std::min<std::uint64_t>(bytes - done, 1u << 30));
            const int got = gzread(file_, static_cast<char*>(data) + done, chunk);
            if (got < 0) {
                int code = 0;
                const char* message = gzerror(file_, &code);
                ThrowIoError(path_, "corrupt gzip data after " + std::to_string(Offset()) +
                                        " bytes: " + (message ? message : "unknown error"));
            }
            if (got == 0) break;
            done += unsigned(got);
        }
        return done;
    }
    void Skip(std::uint64_t bytes) {
        char buffer[4096];
        while (bytes > 0) {
            const std::uint64_t got = Read(buffer, std::min<std::uint64_t>(bytes, sizeof buffer));
            if (got == 0) return;
            bytes -= got;
        }
    }
    bool Compressed() const { return gzdirect(file_) == 0; }
    std::uint64_t Offset() const { return std::uint64_t(std::max<z_off_t>(gztell(file_), 0)); }

  private:
    fs::path path_;
    gzFile file_ = nullptr;
};

class NiftiReader {
  public:
    explicit NiftiReader(const fs::path& path) : path_(path), input_(path) {}

    NiftiFile Read() {
        ReadHeader();
        CheckMagic();
        CheckDimensions();
        CheckType();
        CheckOffset();
        CheckScaling();
        Place();
        ReadVoxels();
        Scale();
        return std::move(result_);
    }

  private:
    [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
        ThrowIoError(path_, "field '" + field + "': " + what);
    }
    [[noreturn]] void FailUnsupported(const std::string& field, const std::string& what) const {
        throw Unsupported(path_.string() + ": field '" + field + "': " + what);
    }
    std::string Version() const { return "NIfTI-" + std::to_string(header().version); }
    NiftiHeader& header() { return result_.header; }
    const NiftiHeader& header() const { return result_.header; }
    VolumeGeometry& geometry() { return result_.volume.geometry; }

    // sizeof_hdr tells the version and the byte order (NIFTI2_NEEDS_SWAP's test).
    void ReadHeader() {
        std::array<char, sizeof(nifti_2_header)> bytes{};
        const std::uint64_t got = input_.Read(bytes.data(), sizeof(std::int32_t));
        std::int32_t size = 0;
        std::memcpy(&size, bytes.data(), sizeof size);
        const std::int32_t swapped = std::int32_t(__builtin_bswap32(std::uint32_t(size)));
        if (got < sizeof size || (size != 348 && size != 540 && swapped != 348 && swapped != 540)) {
            ThrowIoError(path_,
                         "not a NIfTI file: " +
                             (got < sizeof size ? "it has only " + std::to_string(got) + " bytes"
                                                : "field 'sizeof_hdr' is " + std::to_string(size)) +
                             ", expected 348 (NIfTI-1) or 540 (NIfTI-2)");
        }
        const bool native = size == 348 || size == 540;
        header().version = (native ? size : swapped) == 348 ? 1 : 2;
        header().compressed = input_.Compressed();
        const bool little = std::endian::native == std::endian::little;
        header().endian = native == little ? Endian::kLittle : Endian::kBig;
        swapped_ = !native;
        const std::uint64_t header_bytes =
            header().version == 1 ? sizeof(nifti_1_header) : sizeof(nifti_2_header);
        const std::uint64_t rest = input_.Read(bytes.data() + 4, header_bytes - 4);
        if (4 + rest < header_bytes) {
            ThrowIoError(path_, "truncated " + Version() + " header: " + std::to_string(4 + rest) +
                                    " of " + std::to_string(header_bytes) + " bytes");
        }
        if (header().version == 1) {
            nifti_1_header h;
            std::memcpy(&h, bytes.data(), sizeof h);
            if (swapped_) nifti_swap_as_nifti1(&h);
            fields_ = FieldsOf(h);
        } else {
            nifti_2_header h;
            std::memcpy(&h, bytes.data(), sizeof h);
            if (swapped_) nifti_swap_as_nifti2(&h);
            fields_ = FieldsOf(h);
        }
        header().datatype = fields_.datatype;
        header().datatype_name = nifti_datatype_string(fields_.datatype);
        header().scl_slope = fields_.scl_slope;
        header().scl_inter = fields_.scl_inter;
        header().qform_code = fields_.qform_code;
        header().sform_code = fields_.sform_code;
        header().spatial_units = nifti_units_string(XYZT_TO_SPACE(fields_.xyzt_units));
        header().description = fields_.description;
    }

    void CheckMagic() const {
        const bool one = header().version == 1;
        const std::string single =
            one ? std::string("n+1\0", 4) : std::string("n+2\0\r\n\032\n", 8);
        const std::string pair = one ? std::string("ni1\0", 4) : std::string("ni2\0\r\n\032\n", 8);
        const std::string& magic = fields_.magic;
        if (magic == single) return;
        const std::string shown = Printable(magic.substr(0, magic.find('\0')));
        if (magic == pair) {
            FailUnsupported("magic", "'" + shown +
                                         "' is a header whose voxels are in a separate .img "
                                         "file; only single-file .nii is read");
        }
        Fail("magic", "'" + shown + "' is not the " + Version() + " magic '" +
                          (one ? "n+1" : "n+2") + "'" +
                          (one ? " (an ANALYZE 7.5 header has none and is not read)" : ""));
    }

    void CheckDimensions() {
        const std::int64_t* dim = fields_.dim;
        if (dim[0] < 1 || dim[0] > 7) {
            Fail("dim", "dim[0] is " + std::to_string(dim[0]) + ", must be 1 to 7");
        }
        header().dimension = int(dim[0]);
        for (int i = 1; i <= dim[0]; ++i) {
            if (dim[i] < 1) {
                Fail("dim", "dim[" + std::to_string(i) + "] is " + std::to_string(dim[i]) +
                                ", sizes must be at least 1");
            }
        }
        if (dim[0] >= 4 && dim[4] > 1) {
            FailUnsupported("dim", "dim[4] is " + std::to_string(dim[4]) + ": a series of " +
                                       std::to_string(dim[4]) +
                                       " volumes (time); only single 3-D volumes are read");
        }
        for (int i = 5; i <= dim[0]; ++i) {
            if (dim[i] > 1) {
                FailUnsupported("dim", "dim[" + std::to_string(i) + "] is " +
                                           std::to_string(dim[i]) + ": " + std::to_string(dim[i]) +
                                           " values per voxel; only scalar volumes are read");
            }
        }
        for (int i = 1; i <= 3; ++i) {
            const std::int64_t size = i <= dim[0] ? dim[i] : 1;
            if (size > INT_MAX) {
                Fail("dim", "dim[" + std::to_string(i) + "] is " + std::to_string(size) +
                                ", more than " + std::to_string(INT_MAX) + " voxels on one axis");
            }
            geometry().size[i - 1] = int(size);
        }
    }

    void CheckType() {
        const auto known =
            std::find_if(std::begin(kNiftiTypes), std::end(kNiftiTypes),
                         [&](const NiftiType& t) { return t.code == fields_.datatype; });
        if (known == std::end(kNiftiTypes)) {
            std::string supported;
            for (const NiftiType& t : kNiftiTypes) {
                supported +=
                    std::string(supported.empty() ? "" : ", ") + nifti_datatype_string(t.code);
            }
            FailUnsupported("datatype", TypeName(fields_.datatype) +
                                            " is not supported; volart reads " + supported);
        }
        stored_type_ = known->type;
        const int bits = int(VoxelTypeSize(stored_type_) * 8);
        if (fields_.bitpix != bits) {
            Fail("bitpix", std::to_string(fields_.bitpix) + " contradicts datatype " +
                               TypeName(fields_.datatype) + ", which has " + std::to_string(bits) +
                               " bits");
        }
        const glm::ivec3 size = geometry().size;
        const std::uint64_t sizes[] = {std::uint64_t(size.x), std::uint64_t(size.y),
                                       std::uint64_t(size.z)};
        const auto bytes = io_detail::VolumeBytes(sizes, VoxelTypeSize(stored_type_));
        if (!bytes) {
            Fail("dim", std::to_string(size.x) + " x " + std::to_string(size.y) + " x " +
                            std::to_string(size.z) + " voxels of " + TypeName(fields_.datatype) +
                            " exceed the " + io_detail::MaxVolumeText() + " a volume may have");
        }
        data_bytes_ = *bytes;
    }

    // The voxels start after the header and its 4-byte extension flag.
    void CheckOffset() {
        const double offset = fields_.vox_offset;
        const double least = header().version == 1 ? 352 : 544;
        if (!std::isfinite(offset) || offset != std::floor(offset) || offset < least ||
            offset > 1e15) {
            Fail("vox_offset", Number(offset) + " is not a whole number of bytes at or after " +
                                   Number(least) +
                                   " (the end of the header and its extension flag)");
        }
        header().vox_offset = std::int64_t(offset);
    }

    // As NIfTI says and nibabel does: a slope of 0 or NaN means no scaling.
    void CheckScaling() {
        const double slope = fields_.scl_slope, inter = fields_.scl_inter;
        if (slope == 0.0 || std::isnan(slope)) return;
        if (std::isinf(slope)) Fail("scl_slope", "is infinite");
        if (!std::isfinite(inter)) {
            Fail("scl_inter", Number(inter) + " is not finite, with scl_slope " + Number(slope));
        }
        header().scaled = !(slope == 1.0 && inter == 0.0);
    }

    // pixdim[1..3], which the qform and method 1 scale the axes by; axes past dim[0] have one
    // sample, and a spacing that is not positive there means 1.
    glm::dvec3 PixelSpacing(const char* placement) const {
        glm::dvec3 spacing;
        for (int i = 1; i <= 3; ++i) {
            const double p = fields_.pixdim[i];
            const bool good = std::isfinite(p) && p > 0.0;
            if (!good && i <= header().dimension) {
                Fail("pixdim", "pixdim[" + std::to_string(i) + "] is " + Number(p) + "; the " +
                                   placement + " placement needs a positive finite spacing");
            }
            spacing[i - 1] = good ? p : 1.0;
        }
        return spacing;
    }

    void Place() {
        glm::dmat4 m(1.0);  // index -> world, column-major
        std::string field;
        if (fields_.sform_code > 0) {
            header().placement = field = "sform";
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 4; ++c) {
                    if (!std::isfinite(fields_.srow[r][c])) {
                        Fail(std::string("srow_") + "xyz"[r],
                             "element " + std::to_string(c) + " is " + Number(fields_.srow[r][c]));
                    }
                    m[c][r] = fields_.srow[r][c];
                }
            }
        } else if (fields_.qform_code > 0) {
            header().placement = field = "qform";
            const double* q = fields_.quatern;
            for (int i = 0; i < 3; ++i) {
                if (!std::isfinite(q[i]) || !std::isfinite(fields_.qoffset[i])) {
                    Fail(std::string(i == 0   ? "quatern_b"
                                     : i == 1 ? "quatern_c"
                                              : "quatern_d") +
                             "/qoffset",
                         "not finite");
                }
            }
            // b, c, d must leave a non-negative a = sqrt(1 - b^2 - c^2 - d^2) (float rounding
            // allowed, as nibabel allows it).
            if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] > 1.0 + 1e-6) {
                Fail("quatern_b", "quatern_b, _c, _d (" + Number(q[0]) + ", " + Number(q[1]) +
                                      ", " + Number(q[2]) + ") are not part of a unit quaternion");
            }
            const double qfac = fields_.pixdim[0];
            if (qfac != 0.0 && qfac != 1.0 && qfac != -1.0) {
                Fail("pixdim", "pixdim[0] (qfac) is " + Number(qfac) + ", must be -1 or 1 (or 0)");
            }
            const glm::dvec3 d = PixelSpacing("qform");
            const nifti_dmat44 a =
                nifti_quatern_to_dmat44(q[0], q[1], q[2], fields_.qoffset[0], fields_.qoffset[1],
                                        fields_.qoffset[2], d.x, d.y, d.z, qfac < 0 ? -1.0 : 1.0);
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 4; ++c) m[c][r] = a.m[r][c];
            }
        } else {
            header().placement = "pixdim";
            field = "pixdim";
            const glm::dvec3 d = PixelSpacing("pixdim (no qform or sform)");
            for (int i = 0; i < 3; ++i) m[i][i] = d[i];
        }
        for (int i = 0; i < 3; ++i) {
            const double length = glm::length(glm::dvec3(m[i]));
            if (!(length > 0.0) || !std::isfinite(float(length))) {
                Fail(field, "axis " + std::to_string(i) + " has length " + Number(length));
            }
            geometry().spacing[i] = float(length);
            geometry().axes[i] = glm::vec3(glm::dvec3(m[i]) / length);
            geometry().origin[i] = float(m[3][i]);
        }
        if (std::abs(glm::determinant(glm::dmat3(geometry().axes))) < 1e-6) {
            Fail(field, "the axis directions are (nearly) linearly dependent");
        }
    }

    // Exactly vox_offset + the voxel bytes. A plain file's size is checked before allocating; a
    // compressed one grows its buffer as data arrives, so a short file never costs the memory its
    // header claims.
    void ReadVoxels() {
        const std::uint64_t offset = std::uint64_t(header().vox_offset);
        const std::uint64_t header_bytes = header().version == 1 ? 348 : 540;
        const std::string wanted = std::to_string(data_bytes_) + " bytes of voxels at vox_offset " +
                                   std::to_string(offset);
        if (!header().compressed) {
            std::error_code error;
            const std::uint64_t file_size = fs::file_size(path_, error);
            if (error) ThrowIoError(path_, "cannot read its size: " + error.message());
            if (file_size != offset + data_bytes_) {
                ThrowIoError(
                    path_,
                    std::string(file_size < offset + data_bytes_ ? "truncated" : "too long") +
                        ": the file has " + std::to_string(file_size) + " bytes, but " + wanted +
                        " need exactly " + std::to_string(offset + data_bytes_));
            }
        }
        input_.Skip(offset - header_bytes);
        if (input_.Offset() != offset) {
            ThrowIoError(path_, "truncated: the data ends at byte " +
                                    std::to_string(input_.Offset()) + ", before " + wanted);
        }
        std::vector<std::byte>& data = result_.volume.data;
        constexpr std::uint64_t kStep = std::uint64_t(64) << 20;
        std::uint64_t done = 0;
        while (done < data_bytes_) {
            data.resize(std::min(data_bytes_, std::max(done * 2, done + kStep)));
            const std::uint64_t got = input_.Read(data.data() + done, data.size() - done);
            done += got;
            if (done < data.size()) {
                ThrowIoError(path_, "truncated: the data ends after " + std::to_string(done) +
                                        " of " + wanted);
            }
        }
        char extra;
        if (input_.Read(&extra, 1) != 0) {
            ThrowIoError(path_, "too long: the data goes on after the " + wanted);
        }
        if (swapped_) {
            io_detail::SwapBytes(data.data(), data.size(), VoxelTypeSize(stored_type_));
        }
        result_.volume.type = stored_type_;
    }

    template <class From, class To>
    static void ScaleInto(const HostVolume& from, HostVolume& to, double slope, double inter) {
        const std::size_t n = from.geometry.VoxelCount();
        const From* in = reinterpret_cast<const From*>(from.data.data());
        To* out = reinterpret_cast<To*>(to.data.data());
        for (std::size_t i = 0; i < n; ++i) out[i] = To(double(in[i]) * slope + inter);
    }

    void Scale() {
        if (!header().scaled) return;
        const HostVolume& stored = result_.volume;
        const double slope = fields_.scl_slope, inter = fields_.scl_inter;
        HostVolume scaled;
        scaled.geometry = stored.geometry;
        scaled.type = stored.type == VoxelType::kDouble ? VoxelType::kDouble : VoxelType::kFloat;
        scaled.data.resize(stored.geometry.VoxelCount() * VoxelTypeSize(scaled.type));
        io_detail::VisitVoxelType(stored.type, [&](auto value) {
            using From = decltype(value);
            if (scaled.type == VoxelType::kDouble) {
                ScaleInto<From, double>(stored, scaled, slope, inter);
            } else {
                ScaleInto<From, float>(stored, scaled, slope, inter);
            }
        });
        result_.volume = std::move(scaled);
    }

    fs::path path_;
    GzInput input_;
    Fields fields_{};
    bool swapped_ = false;
    VoxelType stored_type_ = VoxelType::kUInt8;
    std::uint64_t data_bytes_ = 0;
    NiftiFile result_;
};

}  // namespace

bool IsNiftiPath(const fs::path& path) {
    return io_detail::HasSuffix(path, ".nii") || io_detail::HasSuffix(path, ".nii.gz");
}

NiftiFile ReadNifti(const fs::path& path) { return NiftiReader(path).Read(); }

}  // namespace volart
