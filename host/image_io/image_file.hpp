// PNG and EXR files, and the 2-D slices of volume stacks, through OpenImageIO, which lives in a
// module loaded on first use (libvolart_image_io.so, host/image_io/oiio_module.cpp): Debian's
// OpenImageIO brings 261 shared libraries whose relocations took 0.36-0.45 s of every process's
// start-up, commands that write no image included (docs/performance.md, "Where a whole volart
// distance run goes").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "volart/host_volume.hpp"

namespace volart::detail {

// A flat image: `channels` floats a pixel, row by row; the EXR's channel names, alpha and depth
// channels (-1: none) and volart's view attributes (their defaults where a file has none).
struct ImageFile {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    std::vector<std::string> channel_names;
    int alpha_channel = -1, z_channel = -1;
    int perspective = 1;
    float pixel = 0.0f;
    float right[3] = {1, 0, 0}, up[3] = {0, 1, 0};
};

// Whether `bytes` of decoded pixels could come from an image file of `file_bytes`. No image format
// volart reads packs pixels more than about 1000 to 1 (deflate's limit is 1032:1, a run-length
// code's less), so a header claiming over a million times its file's size (beyond 64 MiB) is
// corrupt, and the readers refuse it before allocating (fuzz_image: a 64-byte file claimed 2.9 GB).
inline bool PlausibleImageBytes(std::uint64_t bytes, std::uint64_t file_bytes) {
    return bytes <= (std::uint64_t(64) << 20) || bytes / 1000000 <= file_bytes;
}

// Writes `image` to `path` (to a temporary name first, host/io/atomic_file.hpp): an 8-bit RGB PNG
// of its first three channels (values in [0, 1]) where `png`, else a zip-compressed float EXR
// with its names and attributes and no time stamp (the same render gives the same bytes).
// IoError naming the file and the reason.
void WriteImageFile(const std::filesystem::path& path, const ImageFile& image, bool png);

// Reads a flat image file of any format OpenImageIO reads, as floats. IoError where it cannot be
// read; InvalidArgument for a deep image or a data window that is not the display window.
ImageFile ReadImageFile(const std::filesystem::path& path);

// What a stack's image file holds (host/image_io/slice_stack.cpp): its first page's sizes,
// channel count and pixel type (as the VoxelType that holds it exactly: half as float), and its
// page count (TIFF pages are OpenImageIO's subimages).
struct SliceInfo {
    int width = 0, height = 0, channels = 0, pages = 0;
    VoxelType type = VoxelType::kUInt8;
};

// IoError where the file cannot be read; InvalidArgument for a volume (3-D) image or a pixel type
// no VoxelType holds.
SliceInfo ReadSliceInfo(const std::filesystem::path& path);

// Reads channel `channel` of every page of the file into `pixels`: page after page, rows top
// first, `info`'s type. Every page must have `info`'s sizes and type (InvalidArgument naming the
// page otherwise, or a channel it does not have).
void ReadSlicePages(const std::filesystem::path& path, const SliceInfo& info, int channel,
                    std::byte* pixels);

// The module's entry points (C linkage, so that dlsym finds them; both sides are this build's).
// Each returns an empty string on success, else the reason (no exception crosses the module's
// edge); `invalid` says the reason is the file's content, not reading or writing it.
using WriteImageFn = std::string (*)(const std::string& path, const ImageFile& image, bool png);
using ReadImageFn = std::string (*)(const std::string& path, ImageFile& image, bool& invalid);
using SliceInfoFn = std::string (*)(const std::string& path, SliceInfo& info, bool& invalid);
using ReadPagesFn = std::string (*)(const std::string& path, const SliceInfo& info, int channel,
                                    std::byte* pixels, bool& invalid);

}  // namespace volart::detail
