// The volart command line: a thin layer over the library. Its commands: render (a scene, or the
// default one), animate (a scene's frames, host/cli/animate.cpp), image (an image stage over an EXR
// written earlier), model (a scene's modelling part, written as a multi-channel NRRD or OpenVDB),
// info (describe a volume file, per channel for multi-channel files), generate (materialise an
// expression or a procedure), distance (the distance volume of a file) and devices (list the OpenCL
// platforms and devices); kUsage below gives their arguments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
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
#include "volart/vdb.hpp"

namespace {

constexpr const char* kUsage = R"(usage:
  volart render [SCENE.json] [-o OUTDIR] [--device SELECTOR]
      Render a scene file (paths in it are relative to the file), or the built-in default scene
      when no file is given. Writes OUTDIR/<name>.png and OUTDIR/<name>.exr (OUTDIR defaults to
      the current folder) and prints their paths and the device used.
  volart image PASSES.json IN.exr [-o OUTDIR] [--device SELECTOR]
      Run an image stage alone over the buffers of an EXR written earlier by volart render
      (restyle without rendering again): PASSES.json holds the passes as a scene's "image" key
      does, and optionally its "output" key (docs/scene-format.md). Writes OUTDIR/<name>.png and
      OUTDIR/<name>.exr, <name> the output's or IN_PASSES (the two files' names without their
      extensions).
  volart animate SCENE.json -o DIR [--frames RANGE] [--video OUT.mp4|OUT.gif] [--overwrite]
                 [--quiet] [--device SELECTOR]
      Render the frames of a scene's "animation" (a turntable, camera keys, keyframed parameters:
      docs/animation.md) as DIR/<name>_0000.png, .exr, ... Frames already written whole are
      skipped, so an interrupted run resumes (--overwrite renders them again). --frames renders
      part of the sequence: A, A-B, A-B:S (every S-th) or A-:S (to the end), so that several
      processes or machines share it. --video encodes every frame of the sequence with ffmpeg
      (which must be installed) once they are all written. Progress goes to the terminal (a bar),
      or one line a frame when the output is not a terminal; --quiet prints only errors.
  volart render --print-default
      Print the default scene's JSON (a starting point for your own scenes).
  volart model [SCENE.json] -o OUT.nrrd|OUT.vdb [--object NAME] [--raw] [--device SELECTOR]
      Run the modelling part of a scene (sources, control volumes, filter chains, CVG) and write
      the resulting volume object, the rendered one unless --object names another, with all its
      channels as one gzip-compressed 4-D NRRD (--raw: uncompressed, faster to write; channel
      axis first, names in the "volart channels" key; the object's transform is baked into the
      grid). Read it back with volart info, or unu slice -a 0 -p K for channel K.
      OUT.vdb writes OpenVDB grids instead (for Blender, Houdini): opacity as the fog volume
      "density", red, green and blue as the vec3 grid "color", other channels by their names;
      voxels equal to 0 are not stored.
  volart info FILE
      Print a volume's sizes, type, spacing, encoding, value range and mean (for a multi-channel
      file, its channel names and the range and mean of each channel). NRRD (.nrrd, .nhdr),
      NIfTI (.nii, .nii.gz; then also its scaling and whether sform, qform or pixdim placed it)
      or OpenVDB (.vdb: every grid, then the one volart reads: "density", else the first float
      grid).
  volart devices
      List the OpenCL platforms and devices.
  volart generate (--expr EXPR | --procedure PROCEDURE) --size X Y Z [--spacing SX SY SZ]
                  [--origin OX OY OZ] [--param NAME=VALUE]... -o OUT.nrrd [--device SELECTOR]
      Evaluate an expression (docs/expressions.md) or a procedure (docs/control-volumes.md) at
      every voxel centre, x y z = origin + index * spacing (spacing 1 1 1 and origin 0 0 0 by
      default), u v w = (index + 0.5) / size, and write it as a float NRRD. Each --param names a
      parameter the expression may use. A procedure is written as in scene files, or by name alone
      for its defaults. Examples:
        volart generate --expr 'turbulence(x/8, y/8, z/8, 6)' --size 64 64 64 -o t.nrrd
        volart generate --procedure '{"procedure": "torus", "major": 20, "minor": 6}'
                        --size 64 64 64 --origin -32 -32 -32 -o torus.nrrd
  volart distance IN.nrrd|IN.nii[.gz] --iso A [--signed] [--mode voxel|surface] -o OUT.nrrd
                  [--device SELECTOR]
      Write the distance volume of IN (docs/distance.md) as a float NRRD with IN's geometry, in
      world units. Inside is X >= A. --mode surface (the default) measures to the iso-surface
      X = A with sub-voxel accuracy, --mode voxel to the nearest inside voxel centre (0 inside,
      as scipy.ndimage.distance_transform_edt). --signed makes inside negative.

Device choice: --device or the VOLART_DEVICE environment variable: "cpu", "gpu", or part of a
device name. The default is the first GPU, else the CPU.
--verbose (any command; or VOLART_VERBOSE=1) shows the OpenCL compiler's warnings.
)";

using volart::cli::UsageError;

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
        std::printf(", %llu active voxels", static_cast<unsigned long long>(g.active_voxels));
        if (g.active_voxels) {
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

int Info(const std::vector<std::string>& args) {
    if (args.size() != 1) throw UsageError("info takes exactly one FILE");
    if (volart::IsNiftiPath(args[0])) return InfoNifti(args[0]);
    if (volart::IsVdbPath(args[0])) return InfoVdb(args[0]);
    volart::NrrdHeader header;
    const auto channels = volart::ReadNrrdChannels(args[0], &header);
    const volart::HostVolume& first = channels.front().second;
    const bool multi_channel = header.dimension == 4;
    std::printf("file:      %s\n", args[0].c_str());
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

int Image(const std::vector<std::string>& args) {
    std::vector<std::string> inputs;
    std::string out_dir = ".", device;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "-o" || a == "--output" || a == "--device") {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            (a == "--device" ? device : out_dir) = args[++i];
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option '" + a + "'");
        } else {
            inputs.push_back(a);
        }
    }
    if (inputs.size() != 2) throw UsageError("image takes a passes file and an EXR");
    const std::filesystem::path passes_path = inputs[0], exr_path = inputs[1];
    volart::ImageStage stage = volart::LoadImageStage(passes_path);
    if (stage.output.name.empty())
        stage.output.name = exr_path.stem().string() + "_" + passes_path.stem().string();
    volart::Context context(device);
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
    for (const auto& p : volart::WriteOutputs(stage.output, image, out_dir))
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

int Model(const std::vector<std::string>& args) {
    std::string scene_path, out_path, object, device;
    bool raw = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--raw") {
            raw = true;
        } else if (a == "-o" || a == "--output" || a == "--object" || a == "--device") {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            (a == "--device" ? device : a == "--object" ? object : out_path) = args[++i];
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option '" + a + "'");
        } else if (scene_path.empty()) {
            scene_path = a;
        } else {
            throw UsageError("model takes one scene file");
        }
    }
    if (out_path.empty()) throw UsageError("model needs -o OUT.nrrd or -o OUT.vdb");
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
    volart::Context context(device);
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

int Generate(const std::vector<std::string>& args) {
    std::string text, procedure_text, out_path, device;
    bool have_expr = false, have_size = false;
    volart::VolumeGeometry geometry;
    std::vector<std::string> names;
    std::vector<float> values;
    std::vector<std::string> param_texts;  // NAME=VALUE as given, for the file's comments
    auto number = [](const std::string& option, const std::string& s) {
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
    auto three = [&](std::size_t& i, const std::string& option) {
        if (i + 3 >= args.size()) throw UsageError(option + " needs 3 values");
        glm::vec3 v;
        for (int k = 0; k < 3; ++k) v[k] = number(option, args[++i]);
        return v;
    };
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--size") {
            const glm::vec3 v = three(i, a);
            for (int k = 0; k < 3; ++k) {
                if (v[k] != std::floor(v[k]) || v[k] < 1.0f || v[k] > 65536.0f)
                    throw UsageError("--size needs 3 integers from 1 to 65536");
                geometry.size[k] = int(v[k]);
            }
            have_size = true;
        } else if (a == "--spacing") {
            geometry.spacing = three(i, a);
        } else if (a == "--origin") {
            geometry.origin = three(i, a);
        } else if (a == "--expr" || a == "--procedure" || a == "-o" || a == "--output" ||
                   a == "--device" || a == "--param") {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            const std::string& value = args[++i];
            if (a == "--expr") {
                text = value;
                have_expr = true;
            } else if (a == "--procedure") {
                procedure_text = value;
            } else if (a == "--device") {
                device = value;
            } else if (a == "--param") {
                const std::size_t eq = value.find('=');
                if (eq == std::string::npos || eq == 0)
                    throw UsageError("--param needs NAME=VALUE, got '" + value + "'");
                names.push_back(value.substr(0, eq));
                param_texts.push_back(value);
                values.push_back(number("--param " + names.back(), value.substr(eq + 1)));
            } else {
                out_path = value;
            }
        } else {
            throw UsageError("generate: unknown argument '" + a + "'");
        }
    }
    if (have_expr == !procedure_text.empty())
        throw UsageError("generate needs one of --expr EXPR and --procedure PROCEDURE");
    if (!have_size) throw UsageError("generate needs --size X Y Z");
    if (out_path.empty()) throw UsageError("generate needs -o OUT.nrrd");
    if (!procedure_text.empty() && !names.empty())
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
    volart::Context context(device);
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

int Distance(const std::vector<std::string>& args) {
    std::string in_path, out_path, device, mode = "surface";
    std::optional<float> iso;
    bool signed_distance = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        const auto value = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            return args[++i];
        };
        if (a == "--iso") {
            const std::string& text = value();
            std::size_t used = 0;
            try {
                iso = std::stof(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size()) {
                throw UsageError("--iso wants a number, got '" + text + "'");
            }
        } else if (a == "--mode") {
            mode = value();
        } else if (a == "--signed") {
            signed_distance = true;
        } else if (a == "-o" || a == "--output") {
            out_path = value();
        } else if (a == "--device") {
            device = value();
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option '" + a + "'");
        } else if (in_path.empty()) {
            in_path = a;
        } else {
            throw UsageError("distance takes one input file");
        }
    }
    if (in_path.empty()) throw UsageError("distance needs an input file");
    if (!iso) throw UsageError("distance needs --iso A");
    if (out_path.empty()) throw UsageError("distance needs -o OUT.nrrd");
    volart::DistanceOptions options;
    options.iso = *iso;
    options.signed_distance = signed_distance;
    try {
        options.mode = volart::ParseDistanceMode(mode);
    } catch (const volart::InvalidArgument& e) {
        throw UsageError(e.what());
    }
    const volart::HostVolume input = volart::ReadVolumeFile(in_path);  // NRRD or NIfTI
    WarnIfNoSurface(input.Stats(), input.geometry.VoxelCount(), *iso, options);
    volart::Context context(device);
    volart::Volume volume = volart::Volume::FromHost(context, input);
    volart::DistanceVolume(volume, options, "geo", "distance");
    std::ostringstream command;
    command << "volart distance " << in_path << " --iso " << *iso << " --mode " << mode
            << (signed_distance ? " --signed" : "");
    const std::vector<std::string> comments{
        command.str(), "distances in world units (docs/distance.md); inside is X >= iso"};
    volart::WriteNrrd(out_path, volume.DownloadHost("distance"), volart::NrrdEncoding::kRaw,
                      volart::Endian::kLittle, comments);
    std::cout << "device: " << context.device().name << " (" << context.device().platform << ")\n";
    std::cout << "wrote " << out_path << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (const auto v = std::find(args.begin(), args.end(), "--verbose"); v != args.end()) {
        args.erase(v);
        setenv("VOLART_VERBOSE", "1", 1);
    }
    try {
        if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
            std::cout << kUsage;
            return args.empty() ? 2 : 0;
        }
        const std::string command = args[0];
        args.erase(args.begin());
        if (command == "render") return Render(args);
        if (command == "image") return Image(args);
        if (command == "animate") return volart::cli::Animate(args);
        if (command == "info") return Info(args);
        if (command == "devices") return Devices();
        if (command == "distance") return Distance(args);
        if (command == "generate") return Generate(args);
        if (command == "model") return Model(args);
        throw UsageError("unknown command '" + command + "'");
    } catch (const UsageError& e) {
        std::cerr << "volart: " << e.what() << "\n\n" << kUsage;
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "volart: error: " << e.what() << "\n";
        return 1;
    }
}
