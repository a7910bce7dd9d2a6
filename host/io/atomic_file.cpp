// Temporary-file-and-rename writes (see atomic_file.hpp).
#include "atomic_file.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <system_error>

#include "volart/error.hpp"

namespace volart {

std::filesystem::path AtomicTempPath(const std::filesystem::path& path) {
    // A per-process random tag plus a counter: unique across processes without needing a pid.
    static const std::uint64_t process_tag = [] {
        std::random_device device;
        return (std::uint64_t(device()) << 32) ^ device();
    }();
    static std::atomic<std::uint64_t> counter{0};
    char tag[40];
    std::snprintf(tag, sizeof tag, "%llx-%llx", static_cast<unsigned long long>(process_tag),
                  static_cast<unsigned long long>(counter.fetch_add(1)));
    std::string name = ".";
    name += path.filename().string();
    name += ".partial-";
    name += tag;
    name += path.extension().string();
    return path.parent_path() / name;
}

void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& temp_path)>& write) {
    WriteFilesAtomically({path}, [&](const std::vector<std::filesystem::path>& temps) {
        write(temps[0]);
    });
}

void WriteFilesAtomically(
    const std::vector<std::filesystem::path>& paths,
    const std::function<void(const std::vector<std::filesystem::path>& temp_paths)>& write) {
    std::vector<std::filesystem::path> temps;
    for (const auto& p : paths) temps.push_back(AtomicTempPath(p));
    std::error_code ignored;
    auto remove_temps = [&](std::size_t from) {
        for (std::size_t i = from; i < temps.size(); ++i) std::filesystem::remove(temps[i], ignored);
    };
    try {
        write(temps);
    } catch (...) {
        remove_temps(0);
        throw;
    }
    for (std::size_t i = 0; i < paths.size(); ++i) {
        std::error_code error;
        std::filesystem::rename(temps[i], paths[i], error);
        if (error) {
            remove_temps(i);
            throw IoError(paths[i].string() +
                          ": cannot move the finished file into place: " + error.message());
        }
    }
}

}  // namespace volart
