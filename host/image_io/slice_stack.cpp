// Slice stacks (include/volart/slices.hpp): the files in natural order, each file's pages read by
// the image module straight into the volume's voxels, after every size is known.
#include <algorithm>
#include <cmath>
#include <string>

#include "host/image_io/image_file.hpp"
#include "host/io/file_util.hpp"
#include "volart/error.hpp"
#include "volart/slices.hpp"

namespace volart {

namespace {

bool IsSliceFile(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return (ext == ".tif" || ext == ".tiff" || ext == ".png") &&
           p.filename().string().rfind('.', 0) != 0;
}

// Natural order: runs of digits compare by value, the rest character by character.
bool NaturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    const auto digit = [](char c) { return c >= '0' && c <= '9'; };
    while (i < a.size() && j < b.size()) {
        if (digit(a[i]) && digit(b[j])) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && digit(a[ie])) ++ie;
            while (je < b.size() && digit(b[je])) ++je;
            // By value: without leading zeros, the shorter run is the smaller number.
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            if (ie - is != je - js) return ie - is < je - js;
            if (const int c = a.compare(is, ie - is, b, js, je - js); c != 0) return c < 0;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
    return a < b;  // equal by value (img_01, img_1): still one order
}

}  // namespace

std::vector<std::filesystem::path> SliceFiles(const std::filesystem::path& folder) {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (auto it = std::filesystem::directory_iterator(folder, ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
        if (IsSliceFile(it->path()) && it->is_regular_file(ec)) files.push_back(it->path());
    }
    if (ec) throw IoError(folder.string() + ": cannot list the slices: " + ec.message());
    std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
        return NaturalLess(a.filename().string(), b.filename().string());
    });
    return files;
}

HostVolume ReadSliceStack(const std::filesystem::path& path, const SliceStackOptions& options) {
    for (int a = 0; a < 3; ++a)
        if (!(options.spacing[a] > 0.0f) || !std::isfinite(options.spacing[a]) ||
            !std::isfinite(options.origin[a]))
            throw InvalidArgument(path.string() +
                                  ": slice spacing must be positive and finite, and the origin "
                                  "finite");
    if (options.channel < 0) throw InvalidArgument(path.string() + ": the channel counts from 0");
    std::error_code ec;
    const bool folder = std::filesystem::is_directory(path, ec);
    const std::vector<std::filesystem::path> files =
        folder ? SliceFiles(path) : std::vector<std::filesystem::path>{path};
    if (files.empty())
        throw IoError(path.string() + ": no slice files (.tif, .tiff or .png) in the folder");
    // Every file's pages first, so that the voxels are allocated once, at their size.
    std::vector<detail::SliceInfo> infos;
    std::uint64_t slices = 0;
    for (const auto& f : files) {
        infos.push_back(detail::ReadSliceInfo(f));
        const detail::SliceInfo& first = infos.front();
        const detail::SliceInfo& info = infos.back();
        if (info.width != first.width || info.height != first.height)
            throw InvalidArgument(f.string() + ": is " + std::to_string(info.width) + " x " +
                                  std::to_string(info.height) + ", the first slice (" +
                                  files.front().string() + ") " + std::to_string(first.width) +
                                  " x " + std::to_string(first.height) +
                                  ": every slice must have one size");
        if (info.type != first.type)
            throw InvalidArgument(f.string() + ": has pixels of type " + VoxelTypeName(info.type) +
                                  ", the first slice (" + files.front().string() + ") of type " +
                                  VoxelTypeName(first.type) + ": every slice must have one type");
        slices += std::uint64_t(info.pages);
    }
    const detail::SliceInfo& first = infos.front();
    const std::uint64_t sizes[] = {std::uint64_t(first.width), std::uint64_t(first.height), slices};
    const auto bytes = io_detail::VolumeBytes(sizes, VoxelTypeSize(first.type));
    if (!bytes || slices > std::uint64_t(INT32_MAX))
        throw InvalidArgument(path.string() + ": " + std::to_string(first.width) + " x " +
                              std::to_string(first.height) + " x " + std::to_string(slices) +
                              " voxels are more than the " + io_detail::MaxVolumeText() +
                              " a volume may have");
    std::uint64_t file_bytes = 0;
    for (const auto& f : files) {
        std::error_code error;
        file_bytes += std::filesystem::file_size(f, error);
    }
    if (!detail::PlausibleImageBytes(*bytes, file_bytes))
        throw InvalidArgument(path.string() + ": a corrupt header: the slices claim " +
                              std::to_string(first.width) + " x " + std::to_string(first.height) +
                              " x " + std::to_string(slices) + " voxels (" +
                              std::to_string(*bytes) + " bytes) in " + std::to_string(file_bytes) +
                              " bytes of files");
    HostVolume volume;
    volume.type = first.type;
    volume.geometry.size = {first.width, first.height, int(slices)};
    volume.geometry.spacing = options.spacing;
    volume.geometry.origin = options.origin;
    volume.data.resize(std::size_t(*bytes));
    const std::size_t page_bytes =
        std::size_t(first.width) * std::size_t(first.height) * VoxelTypeSize(first.type);
    std::size_t at = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
        detail::ReadSlicePages(files[i], infos[i], options.channel, volume.data.data() + at);
        at += page_bytes * std::size_t(infos[i].pages);
    }
    return volume;
}

}  // namespace volart
