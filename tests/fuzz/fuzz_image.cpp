// libFuzzer target: the image files a user's bytes reach, through volart's image module
// (OpenImageIO): slice stacks (ReadSliceStack of a folder holding one .tif or .png slice file,
// single- or multi-page) and the EXR that `volart image` restyles (ReadImageFile, which ReadExr
// reads). The first byte picks the file's name, the rest is its content. OpenImageIO's readers are
// not instrumented; volart's module and stack code around them are (sizes, page and type checks,
// the copy into the voxels).
#include <filesystem>

#include "host/image_io/image_file.hpp"
#include "tests/fuzz/fuzz_reader.hpp"
#include "volart/slices.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static const char* const names[] = {"slice.tif", "slice.png", "image.exr"};
    const int kind = data[0] % 3;
    const auto path = volart::fuzz::WriteInput(data + 1, size - 1, names[kind]);
    if (kind == 2) {
        volart::fuzz::Expect([&] { volart::detail::ReadImageFile(path); });
    } else {
        // A folder of its own, so that the stack is this one file.
        const auto folder = path.parent_path() / "stack";
        std::filesystem::create_directories(folder);
        std::filesystem::rename(path, folder / names[kind]);
        volart::fuzz::Expect([&] { volart::ReadSliceStack(folder); });
        std::filesystem::remove(folder / names[kind]);
    }
    return 0;
}
