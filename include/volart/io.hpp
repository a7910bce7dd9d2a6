// Volume file formats: NRRD (reader and writer) and headerless raw files. Every reader validates
// the header against the data before it allocates the voxel array, and throws IoError naming the
// file and the field that is wrong.
#pragma once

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

// Reads a NRRD volume (attached or detached header, raw, gzip or ascii, either endianness, 1 to 3
// dimensions; 1-D and 2-D data get size 1 on the missing axes). Spacing and axes come from
// `space directions` (column lengths and directions) or else from `spacings` (nan means 1; a
// negative spacing flips its axis); the origin from `space origin`.
// Throws IoError on anything malformed, inconsistent or truncated (including data longer than the
// header describes, unless `byte skip: -1`), and Unsupported on valid NRRD features this reader
// does not handle (hex and bzip2 encodings, 64-bit and block types, more than 3 dimensions,
// non-scalar axis kinds, 4-D spaces, multi-file data).
NrrdFile ReadNrrd(const std::filesystem::path& path);

// Writes `volume` as NRRD0004 with an attached header. Geometry is written as `spacings` when
// origin and axes are the defaults, else as `space dimension: 3`, `space directions` and `space
// origin`. Each comment becomes a "# " line (one per line of a multi-line comment). The file is
// written to a temporary name and renamed, so a failure never leaves a partial file. Throws
// InvalidArgument if the volume's data does not match its geometry or the geometry is not finite,
// IoError if writing fails.
void WriteNrrd(const std::filesystem::path& path, const HostVolume& volume,
               NrrdEncoding encoding = NrrdEncoding::kRaw, Endian endian = Endian::kLittle,
               const std::vector<std::string>& comments = {});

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

// Reads a volume by extension: ".nrrd" and ".nhdr" are NRRD; anything else is an IoError that names
// the supported formats (raw files need a layout: use ReadRaw).
HostVolume ReadVolumeFile(const std::filesystem::path& path);

}  // namespace volart
