// The volart command line: a thin layer over the library.
//   volart render [SCENE.json] [-o OUTDIR] [--device SEL]   render a scene (the default one if none)
//   volart info FILE                                         describe a volume file
//   volart devices                                           list OpenCL platforms and devices
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "volart/context.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"
#include "volart/scene.hpp"

namespace {

constexpr const char* kUsage = R"(usage:
  volart render [SCENE.json] [-o OUTDIR] [--device SELECTOR]
      Render a scene file (paths in it are relative to the file), or the built-in default scene
      when no file is given. Writes OUTDIR/<name>.png and OUTDIR/<name>.exr (OUTDIR defaults to
      the current folder) and prints their paths and the device used.
  volart render --print-default
      Print the default scene's JSON (a starting point for your own scenes).
  volart info FILE
      Print a volume's sizes, type, spacing, encoding, value range and mean.
  volart devices
      List the OpenCL platforms and devices.

Device choice: --device or the VOLART_DEVICE environment variable: "cpu", "gpu", or part of a
device name. The default is the first GPU, else the CPU.
)";

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::string Gib(std::uint64_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(1ull << 30));
    return buf;
}

int Devices() {
    for (const auto& d : volart::ListDevices()) {
        std::cout << d.platform << " | [" << d.type << "] " << d.name << " | " << d.version
                  << " | " << d.compute_units << " compute units, " << Gib(d.global_memory)
                  << "\n";
    }
    return 0;
}

int Info(const std::vector<std::string>& args) {
    if (args.size() != 1) throw UsageError("info takes exactly one FILE");
    const volart::NrrdFile f = volart::ReadNrrd(args[0]);
    const auto& g = f.volume.geometry;
    const volart::ValueStats st = f.volume.Stats();
    std::printf("file:      %s\n", args[0].c_str());
    std::printf("format:    %s%s\n", f.header.magic.c_str(),
                f.header.data_file.empty() ? " (attached header)" : " (detached header)");
    if (!f.header.data_file.empty()) std::printf("data file: %s\n", f.header.data_file.c_str());
    std::printf("sizes:     %d %d %d (%zu voxels)\n", g.size.x, g.size.y, g.size.z, g.VoxelCount());
    std::printf("type:      %s\n", volart::VoxelTypeName(f.volume.type));
    std::printf("spacing:   %g %g %g\n", g.spacing.x, g.spacing.y, g.spacing.z);
    std::printf("origin:    %g %g %g\n", g.origin.x, g.origin.y, g.origin.z);
    if (g.axes != glm::mat3(1.0f)) {
        for (int a = 0; a < 3; ++a)
            std::printf("axis %d:    %g %g %g\n", a, g.axes[a].x, g.axes[a].y, g.axes[a].z);
    }
    std::printf("encoding:  %s\n", f.header.encoding.c_str());
    std::printf("endian:    %s\n", f.header.endian == volart::Endian::kLittle ? "little" : "big");
    std::printf("range:     %.9g .. %.9g\n", st.min, st.max);
    std::printf("mean:      %.9g\n", st.mean);
    if (st.nan_count) std::printf("NaN:       %zu voxels\n", st.nan_count);
    for (const auto& c : f.header.comments) std::printf("comment:   %s\n", c.c_str());
    return 0;
}

int Render(const std::vector<std::string>& args) {
    std::string scene_path, out_dir = ".", device;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "-o" || a == "--output" || a == "--device") {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            (a == "--device" ? device : out_dir) = args[++i];
        } else if (a == "--print-default") {
            std::cout << volart::DefaultSceneJson();
            return 0;
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option '" + a + "'");
        } else if (scene_path.empty()) {
            scene_path = a;
        } else {
            throw UsageError("render takes one scene file");
        }
    }
    const volart::Scene scene =
        scene_path.empty() ? volart::DefaultScene() : volart::LoadScene(scene_path);
    volart::Context context(device);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    const volart::ImageBuffers images = volart::RenderScene(context, scene);
    for (const auto& p : volart::WriteSceneOutputs(scene, images, out_dir))
        std::cout << "wrote " << p.string() << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    try {
        if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
            std::cout << kUsage;
            return args.empty() ? 2 : 0;
        }
        const std::string command = args[0];
        args.erase(args.begin());
        if (command == "render") return Render(args);
        if (command == "info") return Info(args);
        if (command == "devices") return Devices();
        throw UsageError("unknown command '" + command + "'");
    } catch (const UsageError& e) {
        std::cerr << "volart: " << e.what() << "\n\n" << kUsage;
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "volart: error: " << e.what() << "\n";
        return 1;
    }
}
