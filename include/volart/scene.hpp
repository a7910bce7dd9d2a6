// Scenes: a pipeline of passes described in data (a JSON scene file, docs/scene-format.md, or built
// in C++): volume sources (files or procedures), transfer functions, objects made from a source by
// a chain of modelling filters and placed by a transform, and the render of one object with a
// camera, lights and the image buffers to write.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "volart/distance.hpp"
#include "volart/image.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"

namespace volart {

struct VolumeSource {
    std::filesystem::path file;          // a volume file (absolute, or relative to the scene), or
    std::optional<Procedure> procedure;  // a procedure evaluated on `geometry`
    VolumeGeometry geometry;
};

// One modelling filter of an object's chain: f_lookup (classification) or f_distvol (a distance
// volume, e.g. for hypertextures).
struct FilterSpec {
    enum class Kind { kLookup, kDistance };
    Kind kind = Kind::kLookup;
    std::string transfer_function;    // kLookup: name in Scene::transfer_functions
    std::string source = "geo";       // the channel read
    DistanceOptions distance;         // kDistance
    std::string output = "distance";  // kDistance: the channel written
};

struct ObjectSpec {
    std::string volume;  // name in Scene::volumes
    glm::mat4 transform{1.0f};
    std::vector<FilterSpec> filters;
};

struct CameraSpec {
    Camera camera;        // used as is when `framing` is false
    bool framing = true;  // frame the rendered object's bounds from azimuth / elevation
    float azimuth = 0.0f;
    float elevation = 0.0f;
    float fill = 0.9f;
};

struct OutputSpec {
    std::string name = "volart";  // files are <name>.png and <name>.exr
    bool png = true;
    bool exr = true;
};

struct Scene {
    std::map<std::string, VolumeSource> volumes;
    std::map<std::string, TransferFunction> transfer_functions;
    std::map<std::string, ObjectSpec> objects;
    std::string render_object;             // the object rendered
    std::string render_transfer_function;  // per-sample lookup (empty: none)
    CameraSpec camera;
    RenderSettings settings;
    OutputSpec output;
};

// Parses a scene from JSON text. Relative paths are resolved against `base_dir`. Throws
// InvalidArgument whose message starts with `origin` and the key path of the problem, e.g.
// "head.json: lights[1].direction: expected 3 numbers"; unknown keys are errors too.
Scene ParseScene(const std::string& json_text, const std::filesystem::path& base_dir,
                 const std::string& origin);
// Reads and parses a scene file (IoError if it cannot be read).
Scene LoadScene(const std::filesystem::path& path);

// The built-in default scene (a procedural volume made on the device; no data file), and its JSON.
const std::string& DefaultSceneJson();
Scene DefaultScene();

// Runs the scene's pipeline on the device: builds the rendered object (load or generate, then its
// filter chain) and ray casts it. Nothing returns to the host until the caller downloads or writes.
ImageBuffers RenderScene(Context& context, const Scene& scene);

// Writes the scene's outputs into `directory` (created if missing); returns the paths written.
std::vector<std::filesystem::path> WriteSceneOutputs(const Scene& scene, const ImageBuffers& images,
                                                     const std::filesystem::path& directory);

}  // namespace volart
