// Helpers of the io tests: a fresh temporary folder per test, whole-file reads and writes,
// hand-made NRRD files, random volumes, geometry checks, shell commands (for the Teem cross-checks)
// and a matcher for error messages.
#pragma once

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "compare.hpp"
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

// Writes "NRRD0004\n" + header + "\n" + data to dir/name and returns the path.
inline std::filesystem::path MakeNrrd(const TempDir& dir, const std::string& name,
                                      const std::string& header, const std::string& data = {},
                                      const std::string& magic = "NRRD0004") {
    const std::filesystem::path path = dir / name;
    WriteFile(path, magic + "\n" + header + "\n" + data);
    return path;
}

inline std::vector<float> Flatten(const glm::mat3& m) {
    std::vector<float> out;
    for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) out.push_back(m[c][r]);
    }
    return out;
}

inline std::vector<float> Flatten(const glm::vec3& v) { return {v.x, v.y, v.z}; }

// Sizes exactly, the rest within the rounding of a header's decimal text.
inline void CheckGeometry(const VolumeGeometry& got, const VolumeGeometry& want) {
    CHECK(got.size == want.size);
    VOLART_CHECK_CLOSE(Flatten(got.spacing), Flatten(want.spacing), (Tolerance{1e-6, 1e-6}));
    VOLART_CHECK_CLOSE(Flatten(got.origin), Flatten(want.origin), (Tolerance{1e-6, 1e-6}));
    VOLART_CHECK_CLOSE(Flatten(got.axes), Flatten(want.axes), (Tolerance{1e-6, 0.0}));
}

// `text` with its first `from` replaced by `to` (which must be there).
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

// Round-trip geometries (sizes left at 1): spacing only, rotated axes with an origin far out, and
// an origin only.
inline std::vector<VolumeGeometry> RoundTripGeometries() {
    VolumeGeometry spaced;
    spaced.spacing = {0.7f, 1.0f, 2.5f};
    VolumeGeometry rotated;
    rotated.spacing = {0.5f, 1.25f, 3.0f};
    rotated.origin = {-12.5f, 3.0e-3f, 1234.5678f};
    rotated.axes =
        glm::mat3(glm::rotate(glm::mat4(1.0f), 0.3f, glm::normalize(glm::vec3(1, -2, 0.5f))));
    VolumeGeometry shifted;
    shifted.origin = {1.0f, 2.0f, 3.0f};
    return {spaced, rotated, shifted};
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

// A new seed on every run unless VOLART_TEST_SEED is set (as tests/support/fixtures.hpp does,
// without the OpenCL context that header brings).
inline std::uint32_t FreshSeed() {
    if (const char* s = std::getenv("VOLART_TEST_SEED")) return std::uint32_t(std::stoul(s));
    return std::random_device{}();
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
