// Scenes: a pipeline of passes described in data (a JSON scene file, docs/scene-format.md, or built
// in C++): volume sources (files or procedures), transfer functions, objects made from a source by
// a chain of modelling filters and placed by a transform, and the render of one object with a
// camera, lights and the image buffers to write.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "volart/control.hpp"
#include "volart/cvg.hpp"
#include "volart/distance.hpp"
#include "volart/filters.hpp"
#include "volart/image.hpp"
#include "volart/image_passes.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"
#include "volart/stroke.hpp"

namespace volart {

struct VolumeSource {
    std::filesystem::path file;          // a volume file (absolute, or relative to the scene), or
    std::optional<Procedure> procedure;  // a procedure evaluated on `geometry`
    VolumeGeometry geometry;
    // `file` is a stack of 2-D slices (include/volart/slices.hpp), placed by geometry's spacing
    // and origin, with `channel` of each image read.
    bool slices = false;
    int channel = 0;
    std::string grid;  // for a .vdb `file`: the grid to read ("": "density", else the first float
                       // grid)
};

// A named control volume of the scene (control.hpp): expressions, procedures, or channels of
// one of the scene's objects (after that object's filters; an object's own filters read its
// channels as they are when the filter runs).
struct ControlSpec {
    ControlVolume::Kind kind = ControlVolume::Kind::kExpression;
    std::vector<Expression> expressions;  // kExpression, with `parameters` values in order
    std::vector<float> parameters;
    std::vector<Procedure> procedures;  // kProcedure
    std::string object;                 // kStored: name in Scene::objects
    std::vector<std::string> channels;  // kStored
    ControlVolume::Boundary boundary = ControlVolume::Boundary::kClamp;
};

// One modelling filter of an object's chain (docs/scene-format.md):
//   kLookup       f_lookup: `transfer_function` applied to channel `source` or to `control`,
//                 into the channels `into` (all four classified channels when empty);
//   kDistance     f_distvol: the distance volume of channel `source` into `output`;
//   kScale        f_scale: `channel` times `control`;
//   kDistort      f_distort: `channel` resampled at p + `control`(p), into `output` (in place
//                 when empty);
//   kMaterialise  `control` stored into `channels`;
//   kStroke       f_stroke on `channel` into `output` (in place when empty), with `stroke`'s
//                 settings and `control`, if named, as its density control.
struct FilterSpec {
    enum class Kind { kLookup, kDistance, kScale, kDistort, kMaterialise, kStroke, kSmooth };
    Kind kind = Kind::kLookup;
    std::string transfer_function;
    std::string source = "geo";
    std::string control;  // name in Scene::controls
    std::vector<LookupTarget> into;
    std::string channel = "geo";
    std::vector<std::string> channels;
    ControlVolume::Boundary boundary = ControlVolume::Boundary::kClamp;
    DistanceOptions distance;
    StrokeSettings stroke;  // its density_control comes from `control`
    std::string output;
    float sigma = 1.0f;  // kSmooth
};

// A CVG term over the scene's objects: a leaf names an object (one with the five channels geo,
// opacity, red, green, blue, or another CVG object), an operator has two operands.
struct CvgTermSpec {
    std::string object;  // leaf
    CvgOp op = CvgOp::kUnion;
    std::vector<CvgTermSpec> operands;  // operator: two
};

// An object is made from a volume source, or combined from other objects by a CVG term. A CVG
// object's grid is `grid`, else cubic voxels of edge `grid_spacing` covering the term's bounds,
// else the term's default grid (CvgTree::DefaultGrid). It is materialised onto that grid and may
// then have filters, or deferred: the ray caster evaluates the term at each sample (no filters;
// `volart model` materialises it).
struct ObjectSpec {
    std::string volume;  // name in Scene::volumes, when cvg is absent
    std::optional<CvgTermSpec> cvg;
    bool deferred = false;
    std::optional<VolumeGeometry> grid;
    std::optional<float> grid_spacing;
    glm::mat4 transform{1.0f};
    std::vector<FilterSpec> filters;
    // Channels its filters make only for later filters: removed once they have run, and never
    // stored when only the run of point-wise filters (scale, lookup, materialise) that writes one
    // reads it (FilterChain, chain.hpp).
    std::vector<std::string> temporary;
};

// A render filter of the scene (render.filters): made when the scene renders, with the named
// control volumes of Scene::controls it reads (`controls`, resolved by `make`'s argument).
struct RenderFilterSpec {
    std::string kind;  // as scene files name it: "depth_cue", "clip_plane", ...
    std::vector<std::string> controls;
    std::function<RenderFilter(const std::function<ControlVolume(const std::string&)>&)> make;
};

struct CameraSpec {
    Camera camera;        // used as is when `framing` is false
    bool framing = true;  // frame the rendered object's bounds from azimuth / elevation
    float azimuth = 0.0f;
    float elevation = 0.0f;
    float fill = 0.9f;
    // A turntable's frame (include/volart/animation.hpp): the camera turns by `turn` degrees about
    // the vertical axis through its target (+z when framing, else camera.up) and, when
    // `lights_turn`, the lights with it, as if the object turned in front of a camera and lights
    // fixed together. A framing camera keeps one distance over the sequence's `turns` (the
    // nearest from which the bounds fit at every one of them), so the object keeps its size.
    float turn = 0.0f;
    std::vector<float> turns;
    bool lights_turn = true;

    // The camera for an object with world bounds `bounds`, in a view of `aspect` = width / height.
    Camera View(const Bounds& bounds, float aspect) const;
    // `lights` as this frame sees them: turned with the camera about `view`'s target.
    std::vector<Light> TurnLights(const std::vector<Light>& lights, const Camera& view) const;
};

struct OutputSpec {
    std::string name = "volart";  // files are <name>.png and <name>.exr
    bool png = true;
    bool exr = true;
    BufferKind png_buffer =
        BufferKind::kColor;  // what the PNG shows: colour, or one channel as grey
};

// One pass of the image stage (include/volart/image_passes.hpp).
using ImagePass = std::variant<Outline, Blur, Posterize, Composite, DepthCurvature, Repaint, Sobel,
                               Unsharp, Adjust>;

struct Scene {
    std::map<std::string, VolumeSource> volumes;
    std::map<std::string, TransferFunction> transfer_functions;
    std::map<std::string, ControlSpec> controls;
    std::map<std::string, ObjectSpec> objects;
    std::string render_object;             // the object rendered
    std::string render_transfer_function;  // per-sample lookup (empty: none)
    std::vector<RenderFilterSpec> render_filters;
    CameraSpec camera;
    RenderSettings settings;
    std::vector<ImagePass> image;  // image passes over the render's buffers, in order
    OutputSpec output;
};

// Parses a scene from JSON text. Relative paths are resolved against `base_dir`. Throws
// InvalidArgument whose message starts with `origin` and the key path of the problem, e.g.
// "head.json: lights[1].direction: expected 3 numbers"; unknown keys are errors too.
Scene ParseScene(const std::string& json_text, const std::filesystem::path& base_dir,
                 const std::string& origin);
// A procedure written as in scene files, {"procedure": "torus", "major": 20, "minor": 5}, or a
// bare kind name ("noise") for its defaults. Errors start with `origin`.
Procedure ParseProcedureJson(const std::string& text, const std::string& origin);

// Reads and parses a scene file (IoError if it cannot be read).
Scene LoadScene(const std::filesystem::path& path);

// The built-in default scene (a procedural volume made on the device; no data file), and its JSON.
const std::string& DefaultSceneJson();
Scene DefaultScene();

// Runs the modelling part of the scene on the device: builds object `object` (load or generate,
// then its filter chain, after the objects its control volumes read) and returns it. Throws
// InvalidArgument naming the objects of a cycle (a control volume reading an object that needs
// the first one).
Volume ModelScene(Context& context, const Scene& scene, const std::string& object);

// Runs the scene's pipeline on the device: builds the rendered object and ray casts it. Nothing
// returns to the host until the caller downloads or writes.
ImageBuffers RenderScene(Context& context, const Scene& scene);

// Renders scenes that share one modelling part, such as an animation's frames: the objects of
// `modelling` (its volumes, controls, objects and the transfer functions of their filters) are
// built on the first Render and kept. Each Render ray casts scene.render_object, built from
// `modelling`, with `scene`'s camera, lights, render settings, render transfer function, render
// filters (their control volumes as `scene` defines them) and image passes.
class SceneRenderer {
  public:
    SceneRenderer(Context& context, Scene modelling);
    ~SceneRenderer();
    SceneRenderer(const SceneRenderer&) = delete;
    SceneRenderer& operator=(const SceneRenderer&) = delete;
    ImageBuffers Render(const Scene& scene);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Writes the scene's outputs into `directory` (created if missing); returns the paths written.
std::vector<std::filesystem::path> WriteSceneOutputs(const Scene& scene, const ImageBuffers& images,
                                                     const std::filesystem::path& directory);
std::vector<std::filesystem::path> WriteOutputs(const OutputSpec& output,
                                                const ImageBuffers& images,
                                                const std::filesystem::path& directory);

// Runs image passes in order over `image` on the device. A pass's error is an InvalidArgument
// that names it by its place, "image[1]: repaint: needs the 'shade' buffer".
void ApplyImagePasses(ImageBuffers& image, const std::vector<ImagePass>& passes);

// An image stage on its own, as `volart image` runs it over an EXR written earlier: a JSON object
// with the scene's "image" (the passes, at least one) and, optionally, "output" keys
// (docs/scene-format.md); output.name is empty unless the file names it. Errors start with
// `origin` and the key path, as ParseScene's.
struct ImageStage {
    std::vector<ImagePass> passes;
    OutputSpec output;
};
ImageStage ParseImageStage(const std::string& json_text, const std::string& origin);
ImageStage LoadImageStage(const std::filesystem::path& path);

}  // namespace volart
