// Shared by the file-reader fuzz targets: libFuzzer's bytes become a file in a folder of this
// process's own (the readers take paths), and the reader's documented errors are the expected
// outcome; anything else (a crash, a sanitizer report, another exception, a hang, memory beyond
// libFuzzer's limit) is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "volart/error.hpp"

namespace volart::fuzz {

// The input written as `name` in a folder of this process; a detached header in it may name a
// data file beside it (the readers confine data files to the folder, so nothing outside is read).
inline std::filesystem::path WriteInput(const std::uint8_t* data, std::size_t size,
                                        const std::string& name) {
    static const std::filesystem::path dir = [] {
        auto d =
            std::filesystem::temp_directory_path() / ("volart-fuzz-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    const auto path = dir / name;
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path;
}

// Runs `read`, letting volart's own errors pass.
template <class F>
void Expect(F read) {
    try {
        read();
    } catch (const volart::Error&) {
    }
}

}  // namespace volart::fuzz
