// Loading the image module (image_file.hpp) on first use, and the atomic writes around it.
#include "host/image_io/image_file.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "host/io/atomic_file.hpp"
#include "volart/error.hpp"

namespace volart::detail {
namespace {

struct ImageModule {
    WriteImageFn write = nullptr;
    ReadImageFn read = nullptr;
    SliceInfoFn slice_info = nullptr;
    ReadPagesFn read_pages = nullptr;
};

// Where the module may be, in order: VOLART_IMAGE_MODULE, beside the running executable (a
// copied tool), where an installed tool's prefix keeps it (bin/../lib/volart, so that an install
// under another prefix than the configured one still finds it), this build's own (tests and
// examples in the build tree), the configured install's library folder.
std::vector<std::string> Candidates() {
    std::vector<std::string> paths;
    if (const char* env = std::getenv("VOLART_IMAGE_MODULE")) return {env};
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        paths.push_back((exe.parent_path() / VOLART_IMAGE_MODULE_NAME).string());
        paths.push_back((exe.parent_path().parent_path() / VOLART_IMAGE_MODULE_RELATIVE).string());
    }
    paths.push_back(VOLART_IMAGE_MODULE_BUILD);
    paths.push_back(VOLART_IMAGE_MODULE_INSTALL);
    return paths;
}

const ImageModule& Module() {
    static ImageModule module;
    static std::string failure;
    static std::once_flag once;
    std::call_once(once, [] {
        std::string tried;
        for (const std::string& path : Candidates()) {
            void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                tried += "\n  " + std::string(dlerror());
                continue;
            }
            module.write = reinterpret_cast<WriteImageFn>(dlsym(handle, "volart_write_image"));
            module.read = reinterpret_cast<ReadImageFn>(dlsym(handle, "volart_read_image"));
            module.slice_info = reinterpret_cast<SliceInfoFn>(dlsym(handle, "volart_slice_info"));
            module.read_pages = reinterpret_cast<ReadPagesFn>(dlsym(handle, "volart_read_pages"));
            if (module.write && module.read && module.slice_info && module.read_pages) return;
            tried += "\n  " + path + ": not volart's image module (no volart_write_image)";
        }
        failure = "PNG and EXR files and image slices need volart's image module " +
                  std::string(VOLART_IMAGE_MODULE_NAME) +
                  " (OpenImageIO), found nowhere (set VOLART_IMAGE_MODULE to its path):" + tried;
    });
    if (!failure.empty()) throw IoError(failure);
    return module;
}

// The module's answer: nothing on success, else the reason, as InvalidArgument when the file's
// content is the problem.
void Check(const std::filesystem::path& path, const std::string& reason, bool invalid) {
    if (reason.empty()) return;
    if (invalid) throw InvalidArgument(path.string() + ": " + reason);
    throw IoError(path.string() + ": " + reason);
}

}  // namespace

void WriteImageFile(const std::filesystem::path& path, const ImageFile& image, bool png) {
    const ImageModule& m = Module();
    WriteFileAtomically(path, [&](const std::filesystem::path& temp) {
        const std::string reason = m.write(temp.string(), image, png);
        if (!reason.empty()) throw IoError(path.string() + ": " + reason);
    });
}

ImageFile ReadImageFile(const std::filesystem::path& path) {
    const ImageModule& m = Module();
    ImageFile image;
    bool invalid = false;
    Check(path, m.read(path.string(), image, invalid), invalid);
    return image;
}

SliceInfo ReadSliceInfo(const std::filesystem::path& path) {
    SliceInfo info;
    bool invalid = false;
    const std::string reason = Module().slice_info(path.string(), info, invalid);
    Check(path, reason, invalid);
    return info;
}

void ReadSlicePages(const std::filesystem::path& path, const SliceInfo& info, int channel,
                    std::byte* pixels) {
    bool invalid = false;
    const std::string reason = Module().read_pages(path.string(), info, channel, pixels, invalid);
    Check(path, reason, invalid);
}

}  // namespace volart::detail
