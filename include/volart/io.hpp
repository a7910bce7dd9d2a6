// Volume file formats: NRRD (reader and writer, of single volumes and of multi-channel volume
// objects), NIfTI-1 and NIfTI-2 (reader) and headerless raw files (OpenVDB: vdb.hpp). Every reader
// validates the header against the data before it allocates the voxel array, and throws IoError
// naming the file and the field that is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "volart/host_volume.hpp"

namespace volart {

enum class Endian { kLittle, kBig };

enum class NrrdEncoding { kRaw, kGzip };

// What a NRRD header said besides the voxels, for `volart info` and for round trips.
struct NrrdHeader {
    std::string magic;                  // "NRRD0004", ...
    int dimension = 0;                  // the "dimension" field: 1 to 3, or 4 for channels
    std::string encoding;               // "raw", "gzip", "ascii", ..., as written in the file
    Endian endian = Endian::kLittle;    // byte order of the stored data (little if not given)
    std::filesystem::path data_file;    // detached data, resolved against the header's folder;
                                        // empty for an attached header
    std::string content;                // the "content" field; empty if absent
    std::vector<std::string> comments;  // "#" lines, without the "#" and leading blanks
    std::vector<std::pair<std::string, std::string>> key_values;  // "key:=value" lines, in order
    std::vector<std::string> ignored_fields;  // lines with fields unknown to NRRD, verbatim
};

struct NrrdFile {
    HostVolume volume;
    NrrdHeader header;
};

// Reads a NRRD volume (attached or detached header, raw, gzip, bzip2 or ascii, either endianness,
// 1 to 3 dimensions; 1-D and 2-D data get size 1 on the missing axes). The byte skip of
// compressed data counts decompressed bytes, and `byte skip: -1` takes the data from the end of
// the file or, compressed, of the decompressed stream (as Teem does for gzip). Spacing and axes
// come from `space directions` (column lengths and directions) or else from `spacings` (nan means
// 1; a negative spacing flips its axis); the origin from `space origin`. Throws IoError on anything
// malformed, inconsistent or truncated (including data longer than the header describes, unless
// `byte skip: -1`), and Unsupported on valid NRRD features this reader does not handle (hex
// encoding, 64-bit and block types, more than 3 dimensions, non-scalar axis kinds, 4-D spaces,
// multi-file data, byte skip -1 with ascii); a 4-D file is Unsupported here and is read by
// ReadNrrdChannels.
// How the NRRD readers treat what a header points to.
struct NrrdReadOptions {
    // A detached header's `data file` may be any path: absolute, or climbing out of the header's
    // folder with "..", as NRRD allows. Set this where headers come from others (a service, a
    // batch job over uploads): the data file, with symbolic links resolved, must then lie in the
    // header's folder or below it, else IoError names the field and both paths.
    bool confine_data_files = false;
};

NrrdFile ReadNrrd(const std::filesystem::path& path, const NrrdReadOptions& options = {});

// The most channels a multi-channel NRRD file may have.
inline constexpr int kMaxNrrdChannels = 64;

// Reads a volume object: named channels of one type on one grid. A 1- to 3-D file gives one
// channel named "geo" (read as ReadNrrd reads it). A 4-D file must hold the channels on its first
// (fastest) axis, marked as non-spatial by its kind (any kind but domain, space, time and unknown;
// WriteNrrdChannels writes "list") or by the space direction "none"; the other three axes give the
// grid as in ReadNrrd. The names come from the key/value "volart channels" (one quoted name per
// channel, as WriteNrrdChannels writes it); without it they are "channel0", "channel1", ...
// A 4-D file whose first axis is not so marked but whose last axis is, with one sample (a scalar
// volume with a time or component axis, as pynrrd and ITK write), is the first three axes'
// channel "geo".
// If `header` is not null it receives the header fields.
// Throws what ReadNrrd throws, and also IoError for a channel name list that is malformed, has
// the wrong count, or repeats or has an invalid name, or a non-spatial first axis with a space
// direction; Unsupported for a 4-D file whose first axis is not marked non-spatial (unless its
// last is, with one sample) or that has more than kMaxNrrdChannels channels.
std::vector<std::pair<std::string, HostVolume>> ReadNrrdChannels(
    const std::filesystem::path& path, NrrdHeader* header = nullptr,
    const NrrdReadOptions& options = {});

// Writes `volume` as NRRD0004 with an attached header. Geometry is written as `spacings` when
// origin and axes are the defaults, else as `space dimension: 3`, `space directions` and `space
// origin`. Each comment becomes a "# " line (one per line of a multi-line comment). The file is
// written to a temporary name and renamed, so a failure never leaves a partial file. Throws
// InvalidArgument if the volume's data does not match its geometry or the geometry is not finite,
// IoError if writing fails.
void WriteNrrd(const std::filesystem::path& path, const HostVolume& volume,
               NrrdEncoding encoding = NrrdEncoding::kRaw, Endian endian = Endian::kLittle,
               const std::vector<std::string>& comments = {});

// Writes a volume object, `channels` (name, volume) of one type on one grid, as one 4-D NRRD0004
// file for ReadNrrdChannels and other NRRD readers (Teem's unu is checked by the tests; 3D Slicer
// uses the same conventions but is not tested): the channel axis first (the channels of a voxel
// are adjacent), `kinds: list domain domain domain`, `labels: "channel" "" "" ""`, the grid
// geometry as WriteNrrd writes it (with "nan" spacing or the space direction "none" for the
// channel axis), and the names in the key/value `volart channels:="geo" "opacity" ...` (NRRD
// labels name axes, one per axis, not the samples along one). Even one channel makes a 4-D file.
// Atomic like WriteNrrd.
// A name must be non-empty and free of quotes, backslashes and control characters (so it can be
// quoted in the header as it is). Throws InvalidArgument for no channels, more than
// kMaxNrrdChannels, an invalid or repeated name, a channel whose type or geometry differs from
// the first one's (naming that channel), or what WriteNrrd rejects; IoError if writing fails.
void WriteNrrdChannels(const std::filesystem::path& path,
                       const std::vector<std::pair<std::string, HostVolume>>& channels,
                       NrrdEncoding encoding = NrrdEncoding::kRaw, Endian endian = Endian::kLittle,
                       const std::vector<std::string>& comments = {});

// What a NIfTI header said besides the voxels, for `volart info`.
struct NiftiHeader {
    int version = 1;                  // 1 (348-byte header) or 2 (540-byte header)
    bool compressed = false;          // gzip-compressed (.nii.gz)
    Endian endian = Endian::kLittle;  // byte order of the header and the data
    int dimension = 0;                // dim[0]: 1 to 7 (the sizes past 3 are all 1)
    int datatype = 0;                 // the datatype code as stored
    std::string datatype_name;        // its name as libnifti gives it: "INT16", "FLOAT32", ...
    double scl_slope = 0.0;           // as stored (0 or NaN: no scaling)
    double scl_inter = 0.0;           // as stored
    bool scaled = false;              // the voxels are value * scl_slope + scl_inter
    int qform_code = 0;               // as stored
    int sform_code = 0;               // as stored
    std::string placement;            // where the geometry came from: "sform", "qform" or
                                      // "pixdim" (no transform: spacing only, origin 0)
    std::string spatial_units;        // of xyzt_units, as libnifti names it ("mm", "Unknown")
    std::int64_t vox_offset = 0;      // where the voxels start in the (decompressed) file
    std::string description;          // the "descrip" field; empty if blank
};

struct NiftiFile {
    HostVolume volume;
    NiftiHeader header;
};

// True for names ending in ".nii" or ".nii.gz" (any case): what ReadVolumeFile reads as NIfTI.
bool IsNiftiPath(const std::filesystem::path& path);

// Reads a single-file NIfTI-1 or NIfTI-2 volume (magic "n+1" or "n+2"), uncompressed or gzip
// (by content, whatever the name), either byte order, with 1 to 3 dimensions (higher ones must
// have size 1; 1-D and 2-D data get size 1 on the missing axes). Types: UINT8, INT8, UINT16,
// INT16, UINT32, INT32, FLOAT32, FLOAT64, read as the VoxelType of the same name; NaN and
// infinite floats are kept (libnifti's own loader would zero them). With scl_slope neither 0 nor
// NaN and (slope, inter) not (1, 0) the voxels become value * slope + inter, computed in double
// and stored as float (as double for FLOAT64 data).
// Placement (NIfTI's world is RAS+, in xyzt_units, usually mm; it is kept as is, like NRRD's
// space, without any flip): the sform if sform_code > 0, else the qform if qform_code > 0, else
// (NIfTI's method 1) spacing pixdim[1..3] with origin 0 and unit axes. The 4x4 maps to the
// geometry as origin = its last column, spacing = the lengths of the first three columns, axes =
// those columns normalised.
// Throws IoError naming the file and the field for anything malformed, inconsistent or truncated:
// not NIfTI (sizeof_hdr neither 348 nor 540, either byte order), a bad magic, dim[0] outside 1..7,
// a size below 1, bitpix that contradicts the datatype, vox_offset inside the header, more than
// the 64 GiB a volume may have, non-finite or non-positive pixdim where the placement needs it, a
// bad quaternion, a non-finite or singular sform, an intercept that is not finite, data shorter
// or longer than the header describes, corrupt gzip data. Throws Unsupported (naming the type or
// field) for other datatypes (RGB24, RGBA32, complex, INT64, UINT64, FLOAT128, binary), more than
// one volume (dim[4] > 1: a time series) or more than one value per voxel (dim[5..7] > 1), and
// two-file headers (magic "ni1"/"ni2", with a separate .img).
NiftiFile ReadNifti(const std::filesystem::path& path);

// Layout of a headerless raw file.
struct RawLayout {
    VoxelType type = VoxelType::kUInt8;
    glm::ivec3 size{0, 0, 0};
    glm::vec3 spacing{1.0f, 1.0f, 1.0f};
    Endian endian = Endian::kLittle;
    std::uint64_t byte_skip = 0;  // header bytes to skip before the voxels
};

// Reads a raw file; its size must be byte_skip + the voxel bytes exactly (else IoError). Throws
// InvalidArgument for a layout with non-positive sizes, a bad spacing or more than 64 GiB of
// voxels.
HostVolume ReadRaw(const std::filesystem::path& path, const RawLayout& layout);

// Reads a volume by extension: ".nrrd" and ".nhdr" are NRRD, ".nii" and ".nii.gz" NIfTI
// (ReadNifti), ".vdb" OpenVDB (ReadVdb's first float grid, vdb.hpp); anything else is an IoError
// that names the supported formats (raw files need a layout: use ReadRaw).
HostVolume ReadVolumeFile(const std::filesystem::path& path);

}  // namespace volart
