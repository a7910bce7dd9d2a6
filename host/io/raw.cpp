// Headerless raw volumes (ReadRaw) and the by-extension entry point ReadVolumeFile.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <system_error>

#include "file_util.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"
#include "volart/vdb.hpp"

namespace volart {

HostVolume ReadRaw(const std::filesystem::path& path, const RawLayout& layout) {
    using io_detail::ThrowIoError;
    const auto invalid = [&](const std::string& what) {
        throw InvalidArgument("ReadRaw " + path.string() + ": " + what);
    };
    for (int i = 0; i < 3; ++i) {
        if (layout.size[i] < 1) invalid("layout sizes must be positive");
        if (!std::isfinite(layout.spacing[i]) || layout.spacing[i] <= 0.0f) {
            invalid("layout spacing must be positive and finite");
        }
    }
    const std::size_t type_size = VoxelTypeSize(layout.type);
    const std::uint64_t sizes[] = {std::uint64_t(layout.size.x), std::uint64_t(layout.size.y),
                                   std::uint64_t(layout.size.z)};
    const std::optional<std::uint64_t> bytes = io_detail::VolumeBytes(sizes, type_size);
    if (!bytes)
        invalid("the layout exceeds the " + io_detail::MaxVolumeText() + " a volume may have");

    std::error_code error;
    const std::uint64_t file_size = std::filesystem::file_size(path, error);
    if (error) ThrowIoError(path, "cannot open: " + error.message());
    const std::string layout_text =
        std::to_string(layout.size.x) + " x " + std::to_string(layout.size.y) + " x " +
        std::to_string(layout.size.z) + " voxels of type '" + VoxelTypeName(layout.type) + "'" +
        (layout.byte_skip ? " after " + std::to_string(layout.byte_skip) + " skipped bytes" : "");
    if (layout.byte_skip > file_size || file_size - layout.byte_skip != *bytes) {
        ThrowIoError(path, "the raw file has " + std::to_string(file_size) + " bytes, but " +
                               layout_text + " need exactly " +
                               std::to_string(*bytes + layout.byte_skip));
    }

    std::ifstream in(path, std::ios::binary);
    if (!in) ThrowIoError(path, "cannot open: " + io_detail::ErrnoText());
    in.seekg(std::streamoff(layout.byte_skip));
    HostVolume volume;
    volume.type = layout.type;
    volume.geometry.size = layout.size;
    volume.geometry.spacing = layout.spacing;
    volume.data.resize(*bytes);
    in.read(reinterpret_cast<char*>(volume.data.data()), std::streamsize(*bytes));
    if (std::uint64_t(in.gcount()) != *bytes) {
        ThrowIoError(path, "read failed after " + std::to_string(in.gcount()) + " of " +
                               std::to_string(*bytes) + " bytes");
    }
    if (!io_detail::IsNative(layout.endian)) {
        io_detail::SwapBytes(volume.data.data(), volume.data.size(), type_size);
    }
    return volume;
}

HostVolume ReadVolumeFile(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (extension == ".nrrd" || extension == ".nhdr") return ReadNrrd(path).volume;
    if (IsNiftiPath(path)) return ReadNifti(path).volume;
    if (IsVdbPath(path)) return ReadVdb(path).volume;
    io_detail::ThrowIoError(path, "unknown volume format '" + extension +
                                      "': supported are .nrrd and .nhdr (NRRD), .nii and .nii.gz "
                                      "(NIfTI), .vdb (OpenVDB: \"density\", else the first float "
                                      "grid); a folder or a TIFF of 2-D slices is a scene's "
                                      "\"slices\" source; raw files need a layout, use ReadRaw");
}

}  // namespace volart
