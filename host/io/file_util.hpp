// Internal helpers shared by the volume readers and writers: errors that name the file, the size
// guard every reader applies before it allocates voxels, byte-order conversion, and an output file
// that reports every failed write.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "volart/error.hpp"
#include "volart/io.hpp"

namespace volart::io_detail {

// Largest voxel array a reader accepts; a header asking for more is treated as corrupt rather than
// left to fail in the allocator (or worse, to succeed and swap).
inline constexpr std::uint64_t kMaxVolumeBytes = std::uint64_t(64) << 30;

// Throws IoError "<file>: <what>".
[[noreturn]] void ThrowIoError(const std::filesystem::path& file, const std::string& what);

// The text of the current errno, for messages about failed system calls.
std::string ErrnoText();

// sizes[0] * sizes[1] * ... * type_size, or nullopt when that overflows or exceeds kMaxVolumeBytes.
std::optional<std::uint64_t> VolumeBytes(std::span<const std::uint64_t> sizes,
                                         std::size_t type_size);

// `s` made safe to quote in a message: non-printable bytes become '?', long text is cut.
std::string Printable(std::string_view s);

// "64 GiB" style text for kMaxVolumeBytes in messages.
std::string MaxVolumeText();

// `value` as "%.9g" text, for numbers in messages.
std::string NumberText(double value);

// True when the file name of `path` is longer than `suffix` and ends with it, in any case
// (`suffix` in lower case: ".nii.gz").
bool HasSuffix(const std::filesystem::path& path, std::string_view suffix);

// Calls f(T{}) with T the C++ type of `type`, so loops over voxels are typed once, not per voxel.
template <class F>
decltype(auto) VisitVoxelType(VoxelType type, F&& f) {
    switch (type) {
        case VoxelType::kInt8:
            return f(std::int8_t{});
        case VoxelType::kUInt8:
            return f(std::uint8_t{});
        case VoxelType::kInt16:
            return f(std::int16_t{});
        case VoxelType::kUInt16:
            return f(std::uint16_t{});
        case VoxelType::kInt32:
            return f(std::int32_t{});
        case VoxelType::kUInt32:
            return f(std::uint32_t{});
        case VoxelType::kFloat:
            return f(float{});
        case VoxelType::kDouble:
            return f(double{});
    }
    throw InvalidArgument("invalid VoxelType " + std::to_string(int(type)));
}

bool IsNative(Endian endian);

// Reverses the bytes of each `element_size`-byte element of data[0, bytes).
void SwapBytes(std::byte* data, std::size_t bytes, std::size_t element_size);

// A file opened for writing whose every write and the final close are checked, so a full disk is an
// IoError and not a silently short file. Errors name `display_path` (the file the caller asked for,
// not the temporary it may be writing).
class OutputFile {
  public:
    OutputFile(const std::filesystem::path& path, const std::filesystem::path& display_path);
    ~OutputFile();
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    void Write(const void* data, std::size_t bytes);
    void Write(std::string_view text) { Write(text.data(), text.size()); }
    // Flushes and closes; throws if either fails. The destructor closes without checking.
    void Close();

  private:
    std::FILE* file_ = nullptr;
    std::filesystem::path display_path_;
};

}  // namespace volart::io_detail
