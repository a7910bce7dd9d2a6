// Temporary-file-and-rename writes (see atomic_file.hpp).
#include "atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <system_error>

#include "volart/error.hpp"

namespace volart {

namespace {

std::filesystem::path FolderOf(const std::filesystem::path& path) {
    return path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
}

// The temporary name's prefix: ".NAME.partial-".
std::string PartialPrefix(const std::filesystem::path& path) {
    return "." + path.filename().string() + ".partial-";
}

// This boot of this machine and this process's PID namespace, as 16 hex digits: process ids mean
// something only within them (a folder may be shared by containers or hosts). Random where /proc
// says nothing, so that no other writer's files look like ours.
const std::string& MachineTag() {
    static const std::string tag = [] {
        std::string boot;
        std::ifstream("/proc/sys/kernel/random/boot_id") >> boot;
        std::error_code error;
        const std::string pid_ns = std::filesystem::read_symlink("/proc/self/ns/pid", error);
        std::uint64_t h = 1469598103934665603ull;  // FNV-1a
        if (boot.empty() || error) {
            std::random_device device;
            h = (std::uint64_t(device()) << 32) ^ device();
        } else {
            for (unsigned char c : boot + "\n" + pid_ns) h = (h ^ c) * 1099511628211ull;
        }
        char hex[17];
        std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
        return std::string(hex);
    }();
    return tag;
}

}  // namespace

std::filesystem::path AtomicTempPath(const std::filesystem::path& path) {
    static std::atomic<std::uint64_t> counter{0};
    const std::string tag = MachineTag() + "-" + std::to_string(::getpid()) + "-" +
                            std::to_string(counter.fetch_add(1));
    return path.parent_path() / (PartialPrefix(path) + tag + path.extension().string());
}

int RemoveStrayTemporaries(const std::filesystem::path& folder) {
    namespace fs = std::filesystem;
    const std::string tag = ".partial-" + MachineTag() + "-";
    std::error_code error;
    int removed = 0;
    for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
        const std::string name = it->path().filename().string();
        // ".NAME.partial-TAG-PID-N.EXT": the last tag, so that NAME may hold one too.
        const std::size_t found = name.rfind(tag);
        if (name.rfind('.', 0) != 0 || found == std::string::npos || found == 0) continue;
        const char* digits = name.c_str() + found + tag.size();
        char* after = nullptr;
        const long pid = std::strtol(digits, &after, 10);
        if (pid <= 0 || after == digits || *after != '-') continue;
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // running (or not ours)
        std::error_code ignored;
        if (fs::remove(it->path(), ignored)) ++removed;
    }
    return removed;
}

namespace {

// Each folder once a process: a sequence of frames written into one folder would otherwise list
// it once a frame (O(frames^2) entries read). Writers that die while this process runs leave
// their temporaries to the next process.
void RemoveStraysOnce(const std::filesystem::path& path) {
    static std::mutex mutex;
    static std::set<std::string> scanned;
    std::error_code error;
    const std::filesystem::path folder = std::filesystem::absolute(FolderOf(path), error);
    {
        const std::lock_guard lock(mutex);
        if (!scanned.insert((error ? FolderOf(path) : folder).string()).second) return;
    }
    RemoveStrayTemporaries(FolderOf(path));
}

}  // namespace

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
    for (const auto& p : paths) {
        RemoveStraysOnce(p);
        temps.push_back(AtomicTempPath(p));
    }
    std::error_code ignored;
    auto remove_temps = [&](std::size_t from) {
        for (std::size_t i = from; i < temps.size(); ++i) std::filesystem::remove(temps[i], ignored);
    };
    try {
        write(temps);
    } catch (const IoError& e) {
        remove_temps(0);
        // Name the files the caller asked for, not their temporaries.
        std::string message = e.what();
        for (std::size_t i = 0; i < paths.size(); ++i) {
            const std::string temp = temps[i].string();
            for (std::size_t at; (at = message.find(temp)) != std::string::npos;)
                message.replace(at, temp.size(), paths[i].string());
        }
        throw IoError(message);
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
