// Shared helpers of the volume readers and writers (see file_util.hpp).
#include "file_util.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "volart/error.hpp"

namespace volart::io_detail {

void ThrowIoError(const std::filesystem::path& file, const std::string& what) {
    throw IoError(file.string() + ": " + what);
}

std::string ErrnoText() { return errno ? std::strerror(errno) : "unknown error"; }

std::optional<std::uint64_t> VolumeBytes(std::span<const std::uint64_t> sizes,
                                         std::size_t type_size) {
    std::uint64_t bytes = type_size;
    for (std::uint64_t size : sizes) {
        if (size != 0 && bytes > kMaxVolumeBytes / size) return std::nullopt;
        bytes *= size;
    }
    if (bytes > kMaxVolumeBytes) return std::nullopt;
    return bytes;
}

std::string Printable(std::string_view s) {
    constexpr std::size_t kMax = 80;
    std::string out;
    for (char c : s.substr(0, kMax)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    if (s.size() > kMax) out += "...";
    return out;
}

std::string MaxVolumeText() { return std::to_string(kMaxVolumeBytes >> 30) + " GiB"; }

bool IsNative(Endian endian) {
    return (endian == Endian::kLittle) == (std::endian::native == std::endian::little);
}

void SwapBytes(std::byte* data, std::size_t bytes, std::size_t element_size) {
    if (element_size < 2) return;
    for (std::size_t i = 0; i + element_size <= bytes; i += element_size) {
        std::reverse(data + i, data + i + element_size);
    }
}

OutputFile::OutputFile(const std::filesystem::path& path, const std::filesystem::path& display_path)
    : display_path_(display_path) {
    errno = 0;
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) ThrowIoError(display_path_, "cannot open for writing: " + ErrnoText());
}

OutputFile::~OutputFile() {
    if (file_) std::fclose(file_);
}

void OutputFile::Write(const void* data, std::size_t bytes) {
    errno = 0;
    if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) {
        ThrowIoError(display_path_, "write failed: " + ErrnoText());
    }
}

void OutputFile::Close() {
    errno = 0;
    const bool flushed = std::fflush(file_) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!flushed || !closed) ThrowIoError(display_path_, "write failed: " + ErrnoText());
}

std::string NumberText(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", value);
    return text;
}

bool HasSuffix(const std::filesystem::path& path, std::string_view suffix) {
    std::string name = path.filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return name.size() > suffix.size() && name.ends_with(suffix);
}

}  // namespace volart::io_detail
