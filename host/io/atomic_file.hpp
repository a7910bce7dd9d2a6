// Writing a file so that readers never see it half written: the content goes to a temporary file in
// the same folder, which is renamed over the target only once it is complete. Used by every writer
// of volart (volumes now, images later).
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

namespace volart {

// The temporary name WriteFileAtomically uses for `path`: a hidden file in the same folder that
// keeps the extension, e.g. "dir/.out.png.partial-3f2a9c1e0b7d4a66-4242-0.png" (a tag of this boot
// and PID namespace, the writer's process id, a counter), so writers that choose the format by
// extension still see the right one. Unique within and across processes.
std::filesystem::path AtomicTempPath(const std::filesystem::path& path);

// Removes the temporaries in `folder` that killed writers left (SIGKILL, a crash): those of this
// boot and PID namespace whose process id names no running process. Returns how many it removed;
// never throws (what it cannot read or remove it leaves). The writes below call it the first time
// a process writes into a folder (once, so that a sequence of frames does not list its folder once
// a frame): a run that was killed leaves nothing once a later run writes into the same folder.
int RemoveStrayTemporaries(const std::filesystem::path& folder);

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
