// Internal to the CLI: what its commands share (main.cpp dispatches; a command with much of its
// own, like animate, has its own file).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace volart::cli {

// A command line that does not parse: main prints it with the usage.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Each command's options, as main() declares them.
struct RenderOptions {
    std::string scene, out_dir = ".", device;
    bool print_default = false;
};
struct AnimateOptions {
    std::string scene, out_dir, frames, video, device;
    bool overwrite = false, quiet = false;
};
struct ImageOptions {
    std::string passes, exr, out_dir = ".", device;
};
struct ModelOptions {
    std::string scene, out_path, object, device;
    bool raw = false;
};
struct GenerateOptions {
    std::optional<std::string> expr, procedure;
    std::vector<std::string> size, spacing, origin, params;  // numbers as given, checked later
    std::string out_path, device;
};
struct DistanceOptions {
    std::string in_path, iso, out_path, device, mode = "surface";
    bool signed_distance = false;
};

int Animate(const AnimateOptions& options);

}  // namespace volart::cli
