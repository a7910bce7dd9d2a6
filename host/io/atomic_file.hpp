// Writing a file so that readers never see it half written: the content goes to a temporary file in
// the same folder, which is renamed over the target only once it is complete. Used by every writer
// of volart (volumes now, images later).
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

namespace volart {

// The temporary name WriteFileAtomically uses for `path`: a hidden file in the same folder that
// keeps the extension, e.g. "dir/.out.png.partial-1a2b3c.png", so writers that choose the format by
// extension still see the right one. Unique within and across processes.
std::filesystem::path AtomicTempPath(const std::filesystem::path& path);

// Calls write(temp_path), then renames temp_path to `path` (replacing an existing file). If write
// throws, or the rename fails, the temporary file is removed and `path` is left as it was; the
// exception from write propagates, a failed rename throws IoError naming `path`.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& temp_path)>& write);

// Several files written as one result: write(temp_paths) fills a temporary file for each of
// `paths`, and only once all are complete are they renamed into place, in order. If write throws,
// none of `paths` changes and no temporary file stays. (A rename failing half-way, which the
// folder's own permissions decide, throws IoError naming the file; the earlier ones are in place.)
void WriteFilesAtomically(
    const std::vector<std::filesystem::path>& paths,
    const std::function<void(const std::vector<std::filesystem::path>& temp_paths)>& write);

}  // namespace volart
