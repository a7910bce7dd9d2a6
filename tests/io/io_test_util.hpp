// Helpers of the io tests: a fresh temporary folder per test, whole-file reads and writes, random
// volumes, shell commands (for the Teem cross-checks) and a matcher for error messages.
#pragma once

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "volart/host_volume.hpp"

namespace volart::test {

inline const VoxelType kAllVoxelTypes[] = {
    VoxelType::kInt8,  VoxelType::kUInt8,  VoxelType::kInt16, VoxelType::kUInt16,
    VoxelType::kInt32, VoxelType::kUInt32, VoxelType::kFloat, VoxelType::kDouble,
};

// A folder of its own for one test, removed with everything in it at the end.
class TempDir {
  public:
    TempDir() {
        std::random_device device;
        path_ = std::filesystem::temp_directory_path() /
                ("volart-io-test-" + std::to_string(device()) + std::to_string(device()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

inline void WriteFile(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    REQUIRE(out.good());
}

inline std::string ReadFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    REQUIRE(in.good());
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline std::string AsString(const std::vector<std::byte>& bytes) {
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

// A volume of `type` with random bytes (so float types include NaNs and infinities).
inline HostVolume RandomVolume(VoxelType type, glm::ivec3 size, std::uint32_t seed) {
    HostVolume volume;
    volume.type = type;
    volume.geometry.size = size;
    volume.data.resize(volume.geometry.VoxelCount() * VoxelTypeSize(type));
    std::mt19937 random(seed);
    for (std::byte& b : volume.data) b = std::byte(random() & 0xff);
    return volume;
}

// `bytes` with each `element`-byte group reversed (big-endian <-> little-endian).
inline std::string Swapped(std::string bytes, std::size_t element) {
    for (std::size_t i = 0; element > 1 && i + element <= bytes.size(); i += element) {
        std::reverse(bytes.begin() + std::ptrdiff_t(i),
                     bytes.begin() + std::ptrdiff_t(i + element));
    }
    return bytes;
}

inline std::string Quote(const std::filesystem::path& path) {
    std::string quoted = "'";  // appended piecewise: "'" + string trips GCC 12's -Wrestrict
    quoted += path.string();
    quoted += "'";
    return quoted;
}

// Runs `command` in the shell, with its output in `log` for the failure message; returns its
// status.
inline int Run(const std::string& command, const std::filesystem::path& log) {
    const int status = std::system((command + " >" + Quote(log) + " 2>&1").c_str());
    return status;
}

// Matches an exception whose what() contains every one of `parts`.
class MessageContains : public Catch::MatcherBase<std::exception> {
  public:
    explicit MessageContains(std::vector<std::string> parts) : parts_(std::move(parts)) {}
    bool match(const std::exception& e) const override {
        const std::string message = e.what();
        for (const std::string& part : parts_) {
            if (message.find(part) == std::string::npos) return false;
        }
        return true;
    }
    std::string describe() const override {
        std::ostringstream s;
        s << "message contains all of:";
        for (const std::string& part : parts_) s << " \"" << part << "\"";
        return s.str();
    }

  private:
    std::vector<std::string> parts_;
};

}  // namespace volart::test
