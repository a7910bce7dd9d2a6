// The volart command line: a thin layer over the library. Its commands: render (a scene, or the
// default one), animate (a scene's frames, host/cli/animate.cpp), image (an image stage over an EXR
// written earlier), model (a scene's modelling part, written as a multi-channel NRRD or OpenVDB),
// info (describe a volume file, per channel for multi-channel files), generate (materialise an
// expression or a procedure), distance (the distance volume of a file) and devices (list the OpenCL
// platforms and devices); main() declares their arguments (CLI11), each with --help.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "host/cli/commands.hpp"
#include "volart/context.hpp"
#include "volart/distance.hpp"
#include "volart/error.hpp"
#include "volart/expression.hpp"
#include "volart/io.hpp"
#include "volart/scene.hpp"
#include "volart/slices.hpp"
#include "volart/vdb.hpp"

namespace {

namespace cli = volart::cli;
using cli::UsageError;

std::string Gib(std::uint64_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(1ull << 30));
    return buf;
}

int Devices() {
    for (const auto& d : volart::ListDevices()) {
        std::cout << d.platform << " | [" << d.type << "] " << d.name << " | " << d.version << " | "
                  << d.compute_units << " compute units, " << Gib(d.global_memory) << "\n";
    }
    return 0;
}

void PrintGrid(const volart::VolumeGeometry& g, const std::string& type) {
    std::printf("sizes:     %d %d %d (%zu voxels)\n", g.size.x, g.size.y, g.size.z, g.VoxelCount());
    std::printf("type:      %s\n", type.c_str());
}

void PrintPlacement(const volart::VolumeGeometry& g) {
    std::printf("spacing:   %g %g %g\n", g.spacing.x, g.spacing.y, g.spacing.z);
    std::printf("origin:    %g %g %g\n", g.origin.x, g.origin.y, g.origin.z);
    if (g.axes != glm::mat3(1.0f)) {
        for (int a = 0; a < 3; ++a)
            std::printf("axis %d:    %g %g %g\n", a, g.axes[a].x, g.axes[a].y, g.axes[a].z);
    }
}

void PrintStats(const volart::HostVolume& volume) {
    const volart::ValueStats st = volume.Stats();
    std::printf("range:     %.9g .. %.9g\n", st.min, st.max);
    std::printf("mean:      %.9g\n", st.mean);
    if (st.nan_count) std::printf("NaN:       %zu voxels\n", st.nan_count);
}

const char* EndianName(volart::Endian endian) {
    return endian == volart::Endian::kLittle ? "little" : "big";
}

int InfoNifti(const std::string& path) {
    const volart::NiftiFile file = volart::ReadNifti(path);
    const volart::NiftiHeader& h = file.header;
    const volart::HostVolume& volume = file.volume;
    std::printf("file:      %s\n", path.c_str());
    std::printf("format:    NIfTI-%d (%s)\n", h.version, h.compressed ? "gzip" : "uncompressed");
    std::string type = volart::VoxelTypeName(volume.type);
    type += " (stored as " + h.datatype_name + (h.scaled ? ", scaled)" : ")");
    PrintGrid(volume.geometry, type);
    if (h.scaled) {
        std::printf("scaling:   value * %.9g + %.9g\n", h.scl_slope, h.scl_inter);
    } else {
        std::printf("scaling:   none (scl_slope %.9g, scl_inter %.9g)\n", h.scl_slope, h.scl_inter);
    }
    PrintPlacement(volume.geometry);
    std::printf("placement: %s (sform_code %d, qform_code %d); world RAS+, units %s\n",
                h.placement.c_str(), h.sform_code, h.qform_code, h.spatial_units.c_str());
    std::printf("endian:    %s\n", EndianName(h.endian));
    PrintStats(volume);
    if (!h.description.empty()) std::printf("descrip:   %s\n", h.description.c_str());
    return 0;
}

// Every grid, then the grid volart reads by default (ReadVolumeFile), if there is a float grid.
int InfoVdb(const std::string& path) {
    const std::vector<volart::VdbGridInfo> grids = volart::ReadVdbGrids(path);
    std::printf("file:      %s\n", path.c_str());
    std::printf("format:    OpenVDB, %zu grid%s\n", grids.size(), grids.size() == 1 ? "" : "s");
    bool any_float = false;
    for (const volart::VdbGridInfo& g : grids) {
        std::printf("grid %s:  %s, class %s", g.name.c_str(), g.type.c_str(), g.grid_class.c_str());
        if (!g.volart_channel.empty()) std::printf(", channel %s", g.volart_channel.c_str());
        if (!g.counted) {
            std::printf(", active voxels not stored in the file");
        } else {
            std::printf(", %llu active voxels", static_cast<unsigned long long>(g.active_voxels));
        }
        if (g.counted && g.active_voxels) {
            std::printf(", index box %d %d %d .. %d %d %d", g.bbox_min.x, g.bbox_min.y,
                        g.bbox_min.z, g.bbox_max.x, g.bbox_max.y, g.bbox_max.z);
        }
        std::printf(", voxel size %g %g %g%s\n", g.voxel_size.x, g.voxel_size.y, g.voxel_size.z,
                    g.linear ? "" : " (not linear)");
        any_float = any_float || g.type == "float";
    }
    if (!any_float) {
        std::printf("read:      nothing (volart reads float grids)\n");
        return 0;
    }
    const volart::VdbFile file = volart::ReadVdb(path);
    for (const auto& [key, value] : file.metadata)
        std::printf("metadata:  %s = %s\n", key.c_str(), value.c_str());
    std::printf("read:      grid %s (the default one), from index %d %d %d\n", file.grid.c_str(),
                file.index_min.x, file.index_min.y, file.index_min.z);
    PrintGrid(file.volume.geometry, volart::VoxelTypeName(file.volume.type));
    PrintPlacement(file.volume.geometry);
    PrintStats(file.volume);
    return 0;
}

// A folder of slices, or a TIFF's pages (include/volart/slices.hpp).
int InfoSlices(const std::string& path) {
    const bool folder = std::filesystem::is_directory(path);
    const volart::HostVolume volume = volart::ReadSliceStack(path);
    std::printf("file:      %s\n", path.c_str());
    if (folder) {
        const auto files = volart::SliceFiles(path);
        std::printf("format:    slice stack, %zu files (%s ... %s)\n", files.size(),
                    files.front().filename().c_str(), files.back().filename().c_str());
    } else {
        std::printf("format:    image pages as slices\n");
    }
    PrintGrid(volume.geometry, volart::VoxelTypeName(volume.type));
    std::printf("spacing:   none in the files: a scene gives it (\"slices\" sources)\n");
    PrintStats(volume);
    return 0;
}

int Info(const std::string& path) {
    if (volart::IsNiftiPath(path)) return InfoNifti(path);
    if (volart::IsVdbPath(path)) return InfoVdb(path);
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (std::filesystem::is_directory(path) || ext == ".tif" || ext == ".tiff")
        return InfoSlices(path);
    volart::NrrdHeader header;
    const auto channels = volart::ReadNrrdChannels(path, &header);
    const volart::HostVolume& first = channels.front().second;
    const bool multi_channel = header.dimension == 4;
    std::printf("file:      %s\n", path.c_str());
    std::printf("format:    %s%s\n", header.magic.c_str(),
                header.data_file.empty() ? " (attached header)" : " (detached header)");
    if (!header.data_file.empty()) std::printf("data file: %s\n", header.data_file.c_str());
    if (multi_channel) {
        std::string names;
        for (const auto& [name, volume] : channels) names += " " + name;
        std::printf("channels: %s\n", names.c_str());
    }
    PrintGrid(first.geometry, volart::VoxelTypeName(first.type));
    PrintPlacement(first.geometry);
    std::printf("encoding:  %s\n", header.encoding.c_str());
    std::printf("endian:    %s\n", EndianName(header.endian));
    if (multi_channel) {
        // One line per channel, led by its name in the label column.
        for (const auto& [name, volume] : channels) {
            const volart::ValueStats st = volume.Stats();
            std::printf("%-10s range %.9g .. %.9g, mean %.9g", (name + ":").c_str(), st.min, st.max,
                        st.mean);
            if (st.nan_count) std::printf(", %zu NaN voxels", st.nan_count);
            std::printf("\n");
        }
    } else {
        PrintStats(first);
    }
    for (const auto& c : header.comments) std::printf("comment:   %s\n", c.c_str());
    return 0;
}

int Render(const cli::RenderOptions& o) {
    if (o.print_default) {
        std::cout << volart::DefaultSceneJson();
        return 0;
    }
    const std::string& scene_path = o.scene;
    const volart::Scene scene =
        scene_path.empty() ? volart::DefaultScene() : volart::LoadScene(scene_path);
    volart::Context context(o.device);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    const volart::ImageBuffers images = volart::RenderScene(context, scene);
    for (const auto& p : volart::WriteSceneOutputs(scene, images, o.out_dir))
        std::cout << "wrote " << p.string() << "\n";
    return 0;
}

int Image(const cli::ImageOptions& o) {
    const std::filesystem::path passes_path = o.passes, exr_path = o.exr;
    volart::ImageStage stage = volart::LoadImageStage(passes_path);
    if (stage.output.name.empty())
        stage.output.name = exr_path.stem().string() + "_" + passes_path.stem().string();
    volart::Context context(o.device);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    volart::ImageBuffers image = volart::ReadExr(context, exr_path);
    try {
        volart::ApplyImagePasses(image, stage.passes);
    } catch (const volart::InvalidArgument& e) {
        std::string present;
        for (volart::BufferKind k : image.Kinds())
            present += std::string(" ") + volart::BufferName(k);
        throw volart::InvalidArgument(exr_path.string() + ": " + e.what() + " (it has:" + present +
                                      ")");
    }
    for (const auto& p : volart::WriteOutputs(stage.output, image, o.out_dir))
        std::cout << "wrote " << p.string() << "\n";
    return 0;
}

// The object's channels in the order of the paper's volume object (geo, opacity, red, green, blue),
// then the others by name.
std::vector<std::string> ObjectChannelOrder(const volart::Volume& volume) {
    std::vector<std::string> order;
    for (const char* name : {"geo", "opacity", "red", "green", "blue"})
        if (volume.HasChannel(name)) order.push_back(name);
    for (const auto& name : volume.ChannelNames())
        if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    return order;
}

int Model(const cli::ModelOptions& o) {
    const std::string& scene_path = o.scene;
    const std::string& out_path = o.out_path;
    std::string object = o.object;
    const bool raw = o.raw;
    const bool vdb = volart::IsVdbPath(out_path);
    if (vdb && raw) throw UsageError("--raw is for NRRD output, not .vdb");
    const volart::Scene scene =
        scene_path.empty() ? volart::DefaultScene() : volart::LoadScene(scene_path);
    if (object.empty()) object = scene.render_object;
    if (!scene.objects.count(object)) {
        std::string names;
        for (const auto& [name, o] : scene.objects) names += " " + name;
        throw UsageError("--object: no object named '" + object + "' (the scene has:" + names +
                         ")");
    }
    volart::Context context(o.device);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    const volart::Volume volume = volart::ModelScene(context, scene, object);
    // The file's grid is the object's index -> world map (its transform baked into the space
    // directions and origin, or into each VDB grid's transform), so the object keeps its place in
    // the world.
    const glm::mat4 i2w = volume.IndexToWorld();
    volart::VolumeGeometry world = volume.geometry();
    world.origin = glm::vec3(i2w[3]);
    for (int a = 0; a < 3; ++a) {
        world.spacing[a] = glm::length(glm::vec3(i2w[a]));
        world.axes[a] = glm::vec3(i2w[a]) / world.spacing[a];
    }
    std::vector<std::pair<std::string, volart::HostVolume>> channels;
    for (const auto& name : ObjectChannelOrder(volume)) {
        channels.emplace_back(name, volume.DownloadHost(name));
        channels.back().second.geometry = world;
    }
    const std::string command = "volart model " +
                                (scene_path.empty() ? std::string("(default scene)") : scene_path) +
                                ", object " + object;
    std::string names;
    if (vdb) {
        for (const auto& grid : volart::WriteVdb(
                 out_path, channels, {{"creator", "volart"}, {"volart_command", command}}))
            names += " " + grid;
    } else {
        volart::WriteNrrdChannels(out_path, channels,
                                  raw ? volart::NrrdEncoding::kRaw : volart::NrrdEncoding::kGzip,
                                  volart::Endian::kLittle, {command});
        for (const auto& [name, host] : channels) names += " " + name;
    }
    std::cout << "wrote " << out_path << " (object " << object << (vdb ? ", grids" : ", channels")
              << names << ")\n";
    return 0;
}

int Generate(const cli::GenerateOptions& o) {
    const bool have_expr = o.expr.has_value();
    const std::string text = o.expr.value_or(""), procedure_text = o.procedure.value_or("");
    const std::string& out_path = o.out_path;
    volart::VolumeGeometry geometry;
    std::vector<std::string> names;
    std::vector<float> values;
    const auto number = [](const std::string& option, const std::string& s) {
        std::size_t used = 0;
        float v = 0.0f;
        try {
            v = std::stof(s, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != s.size() || !std::isfinite(v))
            throw UsageError(option + ": '" + s + "' is not a finite number");
        return v;
    };
    const auto three = [&](const std::vector<std::string>& texts, const std::string& option) {
        glm::vec3 v;
        for (int k = 0; k < 3; ++k) v[k] = number(option, texts[std::size_t(k)]);
        return v;
    };
    const glm::vec3 size = three(o.size, "--size");
    for (int k = 0; k < 3; ++k) {
        if (size[k] != std::floor(size[k]) || size[k] < 1.0f || size[k] > 65536.0f)
            throw UsageError("--size needs 3 integers from 1 to 65536");
        geometry.size[k] = int(size[k]);
    }
    if (!o.spacing.empty()) geometry.spacing = three(o.spacing, "--spacing");
    if (!o.origin.empty()) geometry.origin = three(o.origin, "--origin");
    for (const std::string& p : o.params) {
        const std::size_t eq = p.find('=');
        if (eq == std::string::npos || eq == 0)
            throw UsageError("--param needs NAME=VALUE, got '" + p + "'");
        names.push_back(p.substr(0, eq));
        values.push_back(number("--param " + names.back(), p.substr(eq + 1)));
    }
    const std::vector<std::string>& param_texts = o.params;  // for the file's comments
    if (have_expr == o.procedure.has_value())
        throw UsageError("generate needs one of --expr EXPR and --procedure PROCEDURE");
    if (o.procedure && !names.empty())
        throw UsageError("--param is for --expr; a procedure's parameters go in its JSON");
    std::optional<volart::Expression> expression;
    std::optional<volart::Procedure> procedure;
    if (!have_expr) {
        procedure = volart::ParseProcedureJson(procedure_text, "--procedure");
    } else {
        try {
            expression = volart::Expression::Parse(text, names);
        } catch (const volart::InvalidArgument& e) {
            // Point at the column under the expression when the message names one.
            int col = 0;
            const bool at_col = std::sscanf(e.what(), "col %d:", &col) == 1;
            std::string message = std::string(at_col ? "--expr: " : "--param: ") + e.what();
            if (at_col && col >= 1 && text.find('\n') == std::string::npos) {
                message += "\n  " + text + "\n  " + std::string(std::size_t(col - 1), ' ') + "^";
            }
            throw volart::InvalidArgument(message);
        }
    }
    volart::Context context(o.device);
    volart::Volume volume(context, geometry);
    std::vector<std::string> comments;
    if (expression) {
        volart::GenerateExpression(volume, *expression, values, "geo");
        comments.push_back("volart generate: expression " + text);
    } else {
        volart::Generate(volume, *procedure, "geo");
        comments.push_back("volart generate: procedure " + procedure_text);
    }
    for (const auto& p : param_texts) comments.push_back("volart generate: parameter " + p);
    const volart::HostVolume host = volume.DownloadHost("geo");
    volart::WriteNrrd(out_path, host, volart::NrrdEncoding::kRaw, volart::Endian::kLittle,
                      comments);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    std::cout << "wrote " << out_path << "\n";
    const volart::ValueStats st = host.Stats();
    const bool noise = expression ? expression->UsesNoise()
                                  : procedure->kind == volart::Procedure::Kind::kNoise ||
                                        procedure->kind == volart::Procedure::Kind::kFbm ||
                                        procedure->kind == volart::Procedure::Kind::kTurbulence;
    if (noise && st.nan_count == 0 && st.min == 0.0 && st.max == 0.0) {
        std::cerr << "volart: note: every voxel is 0: Perlin noise is 0 at integer points, and "
                     "every voxel centre is one here; scale the coordinates (noise(x/8, y/8, z/8))"
                     " or give a fractional --spacing\n";
    }
    return 0;
}

// The no-surface cases a user should hear about: the result is then the same value everywhere.
void WarnIfNoSurface(const volart::ValueStats& st, std::size_t voxels, float iso,
                     const volart::DistanceOptions& options) {
    if (st.nan_count) {
        std::cerr << "volart: warning: " << st.nan_count << " NaN voxels count as outside\n";
    }
    const bool all_outside = st.nan_count == voxels || !(double(iso) <= st.max);
    const bool all_inside = st.nan_count == 0 && double(iso) <= st.min;
    if (!all_outside && !all_inside) return;
    const char* value = all_outside                                    ? "+inf"
                        : options.signed_distance                      ? "-inf"
                        : options.mode == volart::DistanceMode::kVoxel ? "0"
                                                                       : "+inf";
    std::cerr << "volart: warning: iso-value " << iso << " is outside the data range " << st.min
              << " .. " << st.max << ": every voxel is " << (all_outside ? "outside" : "inside")
              << ", there is no surface, and the result is " << value << " everywhere\n";
}

int Distance(const cli::DistanceOptions& o) {
    const std::string &in_path = o.in_path, &out_path = o.out_path, &mode = o.mode;
    const bool signed_distance = o.signed_distance;
    float iso = 0.0f;
    std::size_t used = 0;
    try {
        iso = std::stof(o.iso, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != o.iso.size())
        throw UsageError("--iso wants a number, got '" + o.iso + "'");
    volart::DistanceOptions options;
    options.iso = iso;
    options.signed_distance = signed_distance;
    try {
        options.mode = volart::ParseDistanceMode(mode);
    } catch (const volart::InvalidArgument& e) {
        throw UsageError(e.what());
    }
    std::optional<volart::HostVolume> input = volart::ReadVolumeFile(in_path);  // NRRD or NIfTI
    WarnIfNoSurface(input->Stats(), input->geometry.VoxelCount(), iso, options);
    volart::Context context(o.device);
    volart::Volume volume = volart::Volume::FromHost(context, *input);
    // What is no longer needed goes before the next large allocation (on a CPU device, device
    // buffers are host memory too): the host input once uploaded, the input channel once the
    // distances are made. With both kept, a 512^3 voxel-mode run peaked at 2.7 GB, 1.2 GB now.
    input.reset();
    volart::DistanceVolume(volume, options, "geo", "distance");
    volume.RemoveChannel("geo");
    std::ostringstream command;
    command << "volart distance " << in_path << " --iso " << iso << " --mode " << mode
            << (signed_distance ? " --signed" : "");
    const std::vector<std::string> comments{
        command.str(), "distances in world units (docs/distance.md); inside is X >= iso"};
    volart::WriteNrrd(out_path, volume.DownloadHost("distance"), volart::NrrdEncoding::kRaw,
                      volart::Endian::kLittle, comments);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    std::cout << "wrote " << out_path << "\n";
    return 0;
}

// Help texts of the commands, beyond what their options say.
constexpr const char* kRenderHelp =
    R"(Render a scene file (paths in it are relative to the file), or the built-in default scene
when no file is given. Writes OUTDIR/<name>.png and OUTDIR/<name>.exr and prints their paths and
the device used. Scene files: docs/scene-format.md.)";
constexpr const char* kAnimateHelp =
    R"(Render the frames of a scene's "animation" key (a turntable, camera keys, keyed parameters:
docs/animation.md) as DIR/<name>_0000.png, .exr, ... Frames already written whole are skipped, so
an interrupted run resumes; --frames renders part of the sequence, so that several processes or
machines share it; --video encodes the whole sequence with ffmpeg once all its frames are written.
Progress goes to the terminal (a bar), or one line a frame when the output is not a terminal.)";
constexpr const char* kImageHelp =
    R"(Run an image stage alone over the buffers of an EXR written earlier by volart render (restyle
without rendering again): PASSES.json holds the passes as a scene's "image" key does, and
optionally its "output" key (docs/scene-format.md). Writes OUTDIR/<name>.png and .exr, <name> the
output's or IN_PASSES (the two files' names without their extensions).)";
constexpr const char* kModelHelp =
    R"(Run the modelling part of a scene (sources, control volumes, filter chains, CVG) and write the
resulting volume object, the rendered one unless --object names another, with all its channels
as one gzip-compressed 4-D NRRD (channel axis first, names in the "volart channels" key; the
object's transform is baked into the grid). Read it back with volart info, or unu slice -a 0 -p K
for channel K. OUT.vdb writes OpenVDB grids instead (for Blender, Houdini): opacity as the fog
volume "density", red, green and blue as the vec3 grid "color", other channels by their names;
voxels equal to 0 are not stored.)";
constexpr const char* kInfoHelp =
    R"(Print a volume's sizes, type, spacing, encoding, value range and mean (for a multi-channel file,
its channel names and the range and mean of each channel). NRRD (.nrrd, .nhdr) or NIfTI (.nii,
.nii.gz; then also its scaling and whether sform, qform or pixdim placed it), OpenVDB (.vdb:
every grid, then the one volart reads: "density", else the first float grid), or a stack of 2-D
slices: a folder of .tif, .tiff or .png files, or a multi-page TIFF.)";
constexpr const char* kGenerateHelp =
    R"(Evaluate an expression (docs/expressions.md) or a procedure (docs/control-volumes.md) at every
voxel centre, x y z = origin + index * spacing, u v w = (index + 0.5) / size, and write it as a
float NRRD. A procedure is written as in scene files, or by name alone for its defaults. Examples:
  volart generate --expr 'turbulence(x/8, y/8, z/8, 6)' --size 64 64 64 -o t.nrrd
  volart generate --procedure '{"procedure": "torus", "major": 20, "minor": 6}'
                  --size 64 64 64 --origin -32 -32 -32 -o torus.nrrd)";
constexpr const char* kDistanceHelp =
    R"(Write the distance volume of IN (docs/distance.md) as a float NRRD with IN's geometry, in world
units. Inside is X >= A. --mode surface (the default) measures to the iso-surface X = A with
sub-voxel accuracy, --mode voxel to the nearest inside voxel centre (0 inside, as
scipy.ndimage.distance_transform_edt). --signed makes inside negative.)";
constexpr const char* kDeviceHelp =
    "device: \"cpu\", \"gpu\", or part of a device name (else VOLART_DEVICE; the default is the "
    "first GPU, else the CPU)";

}  // namespace

int main(int argc, char** argv) {
    // Past a file-size limit (ulimit -f, a quota set that way) a write then fails with "File too
    // large", which the writers report naming the file, instead of SIGXFSZ killing the process
    // half-way through it.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{"volart: artistic modelling and rendering of volume datasets (README.md)",
                 "volart"};
    app.set_version_flag("--version", "volart " VOLART_VERSION);
    app.require_subcommand(1);
    app.fallthrough();  // --verbose after the command too
    bool verbose = false;
    app.add_flag("--verbose", verbose,
                 "show the OpenCL compiler's warnings (or VOLART_VERBOSE=1); a kernel that fails "
                 "to build always shows its whole log");
    app.footer("Run volart COMMAND --help for a command's options.");

    cli::RenderOptions render;
    CLI::App* render_cmd = app.add_subcommand("render", "render a scene (the default one if none)");
    render_cmd->footer(kRenderHelp);
    render_cmd->add_option("scene", render.scene, "scene file (JSON)");
    render_cmd->add_option("-o,--output", render.out_dir, "output folder")->capture_default_str();
    render_cmd->add_option("--device", render.device, kDeviceHelp);
    render_cmd->add_flag("--print-default", render.print_default,
                         "print the default scene's JSON (a start for your own scenes)");

    cli::AnimateOptions animate;
    CLI::App* animate_cmd = app.add_subcommand("animate", "render an animation's frames");
    animate_cmd->footer(kAnimateHelp);
    animate_cmd->add_option("scene", animate.scene, "scene file with an \"animation\" key")
        ->required();
    animate_cmd->add_option("-o,--output", animate.out_dir, "folder for the frames")->required();
    animate_cmd->add_option("--frames", animate.frames,
                            "part of the sequence: A, A-B, A-B:S (every S-th), A-:S (to the end)");
    animate_cmd->add_option("--video", animate.video,
                            "encode the frames with ffmpeg: .mp4, .mov, .mkv, .webm or .gif");
    animate_cmd->add_flag("--overwrite", animate.overwrite, "render frames already written again");
    animate_cmd->add_flag("-q,--quiet", animate.quiet, "print only errors");
    animate_cmd->add_option("--device", animate.device, kDeviceHelp);

    cli::ImageOptions image;
    CLI::App* image_cmd =
        app.add_subcommand("image", "restyle a render's EXR: run an image stage alone");
    image_cmd->footer(kImageHelp);
    image_cmd->add_option("passes", image.passes, "the passes (JSON)")->required();
    image_cmd->add_option("exr", image.exr, "an EXR written by volart render")->required();
    image_cmd->add_option("-o,--output", image.out_dir, "output folder")->capture_default_str();
    image_cmd->add_option("--device", image.device, kDeviceHelp);

    cli::ModelOptions model;
    CLI::App* model_cmd =
        app.add_subcommand("model", "run a scene's modelling part, write the object's channels");
    model_cmd->footer(kModelHelp);
    model_cmd->add_option("scene", model.scene, "scene file (the default scene if none)");
    model_cmd->add_option("-o,--output", model.out_path, "the .nrrd or .vdb file to write")
        ->required();
    model_cmd->add_option("--object", model.object, "the object (the rendered one if none)");
    model_cmd->add_flag("--raw", model.raw, "uncompressed (faster to write)");
    model_cmd->add_option("--device", model.device, kDeviceHelp);

    std::string info_path;
    CLI::App* info_cmd = app.add_subcommand("info", "describe a volume file");
    info_cmd->footer(kInfoHelp);
    info_cmd
        ->add_option("file", info_path,
                     "NRRD, NIfTI or OpenVDB file, TIFF stack or folder of slices")
        ->required();

    CLI::App* devices_cmd = app.add_subcommand("devices", "list the OpenCL platforms and devices");

    cli::GenerateOptions generate;
    CLI::App* generate_cmd =
        app.add_subcommand("generate", "materialise an expression or a procedure");
    generate_cmd->footer(kGenerateHelp);
    CLI::Option* expr = generate_cmd->add_option("--expr", generate.expr, "an expression");
    generate_cmd->add_option("--procedure", generate.procedure, "a procedure (JSON, or a name)")
        ->excludes(expr);
    generate_cmd->add_option("--size", generate.size, "voxels along x, y and z")
        ->type_name("N")
        ->expected(3)
        ->required();
    generate_cmd->add_option("--spacing", generate.spacing, "voxel spacing (default 1 1 1)")
        ->type_name("F")
        ->expected(3);
    generate_cmd->add_option("--origin", generate.origin, "first voxel's centre (default 0 0 0)")
        ->type_name("F")
        ->expected(3);
    generate_cmd->add_option("--param", generate.params, "NAME=VALUE, a parameter of --expr")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    generate_cmd->add_option("-o,--output", generate.out_path, "the NRRD to write")->required();
    generate_cmd->add_option("--device", generate.device, kDeviceHelp);

    cli::DistanceOptions distance;
    CLI::App* distance_cmd = app.add_subcommand("distance", "a volume's distance volume");
    distance_cmd->footer(kDistanceHelp);
    distance_cmd->add_option("input", distance.in_path, "NRRD or NIfTI file")->required();
    distance_cmd->add_option("--iso", distance.iso, "the iso-value A: inside is X >= A")
        ->required();
    distance_cmd->add_flag("--signed", distance.signed_distance, "inside negative");
    distance_cmd->add_option("--mode", distance.mode, "surface or voxel")->capture_default_str();
    distance_cmd->add_option("-o,--output", distance.out_path, "the NRRD to write")->required();
    distance_cmd->add_option("--device", distance.device, kDeviceHelp);

    if (argc == 1) {
        std::cout << app.help();
        return 2;
    }
    // A word where the command goes that names none (CLI11 would only say one is required).
    const std::vector<CLI::App*> commands = app.get_subcommands({});
    if (argv[1][0] != '-' && std::none_of(commands.begin(), commands.end(),
                                          [&](CLI::App* c) { return c->get_name() == argv[1]; })) {
        std::string names;
        for (const CLI::App* c : commands) names += " " + c->get_name();
        std::cerr << "volart: unknown command '" << argv[1] << "' (commands:" << names << ")\n";
        return 2;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        std::cerr << "volart: " << e.what() << "\n(volart --help lists the commands, volart "
                  << "COMMAND --help a command's options)\n";
        return 2;
    }
    if (verbose) setenv("VOLART_VERBOSE", "1", 1);
    try {
        if (*render_cmd) return Render(render);
        if (*animate_cmd) return cli::Animate(animate);
        if (*image_cmd) return Image(image);
        if (*model_cmd) return Model(model);
        if (*info_cmd) return Info(info_path);
        if (*devices_cmd) return Devices();
        if (*generate_cmd) return Generate(generate);
        if (*distance_cmd) return Distance(distance);
        return 2;  // require_subcommand(1) lets no other case through
    } catch (const UsageError& e) {
        std::cerr << "volart: " << e.what()
                  << "\n(volart COMMAND --help lists a command's options)\n";
        return 2;
    } catch (const std::bad_alloc&) {
        std::cerr << "volart: error: out of host memory: the data asked for does not fit in this "
                     "machine's memory (std::bad_alloc)\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "volart: error: " << e.what() << "\n";
        return 1;
    }
}
