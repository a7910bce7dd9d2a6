// Render and RenderCvg: validate the settings, plan the ray caster's program (the build options
// from one table, the filter hooks and the write stage generated for this render), and launch it
// over the ray set. The stages are described in kernels/render/raycast.cl; RenderCvg marches a
// virtual grid and samples a CVG term (include/volart/cvg.hpp) in place of a volume.
#include <algorithm>
#include <cmath>
#include <functional>
#include <glm/gtc/matrix_access.hpp>
#include <limits>
#include <optional>
#include <sstream>

#include "host/core/cl.hpp"
#include "host/model/cvg.hpp"
#include "host/render/buffer_registry.hpp"
#include "host/render/gradient.hpp"
#include "host/render/image_plane.hpp"
#include "host/render/nan_fill.hpp"
#include "host/render/npr.hpp"
#include "host/render/occupancy.hpp"
#include "host/render/render_filters.hpp"
#include "kernels/render/render_layout.h"
#include "volart/render.hpp"

namespace volart {
namespace {

static_assert(sizeof(RenderParams) == 16 * (2 * VOLART_MAX_LIGHTS + 23) + 4 * 20,
              "RenderParams: C++ and OpenCL C layouts must agree");
static_assert(RenderSettings::kMaxLights == VOLART_MAX_LIGHTS);

bool Finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void Require(bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("render settings: " + what);
}

// The checks that concern neither the volume nor the transfer function.
void ValidateSettings(const Camera& camera, const RenderSettings& s) {
    Require(s.width >= 1 && s.height >= 1 && s.width <= 16384 && s.height <= 16384,
            "width and height must be 1 to 16384");
    Require(std::isfinite(s.step) && s.step >= 0.01f && s.step <= 64.0f,
            "step must be 0.01 to 64 voxels");
    Require(std::isfinite(s.iso), "iso is not finite");
    Require(s.early_termination > 0.0f && s.early_termination <= 1.0f,
            "early_termination must be in (0, 1]");
    Require(s.depth_threshold > 0.0f && s.depth_threshold <= 1.0f,
            "depth_threshold must be in (0, 1]");
    Require(Finite(s.background) && Finite(s.surface_color) && Finite(s.ambient_light),
            "colours must be finite");
    const Material& m = s.material;
    Require(m.ambient >= 0 && m.diffuse >= 0 && m.specular >= 0 && m.shininess >= 1 &&
                std::isfinite(m.ambient + m.diffuse + m.specular + m.shininess),
            "material terms must be finite, non-negative, shininess >= 1");
    Require(s.lights.size() <= std::size_t(RenderSettings::kMaxLights),
            "at most " + std::to_string(RenderSettings::kMaxLights) + " lights");
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
        const Light& l = s.lights[i];
        const std::string where = "lights[" + std::to_string(i) + "]";
        Require(Finite(l.color) && std::isfinite(l.intensity) && l.intensity >= 0,
                where + ": colour and intensity must be finite, intensity >= 0");
        if (l.type == Light::Type::kDirectional)
            Require(Finite(l.direction) && glm::length(l.direction) > 1e-12f,
                    where + ".direction must be a non-zero vector");
        else
            Require(Finite(l.position), where + ".position must be finite");
    }
    Require(Finite(camera.eye) && Finite(camera.target) && Finite(camera.up),
            "camera eye, target and up must be finite");
    Require(glm::length(camera.target - camera.eye) > 1e-12f, "camera eye equals its target");
    Require(glm::length(glm::cross(camera.target - camera.eye, camera.up)) >
                1e-12f * glm::length(camera.target - camera.eye),
            "camera up is parallel to the viewing direction");
    if (camera.projection == Camera::Projection::kPerspective)
        Require(camera.fov_y > 0.0f && camera.fov_y < 180.0f, "camera fov must be in (0, 180)");
    else
        Require(camera.ortho_height > 0.0f && std::isfinite(camera.ortho_height),
                "camera height must be positive");
    const RaySet& r = s.rays;
    if (r.kind == RaySet::Kind::kRandomPixels)
        Require(r.fraction > 0.0f && r.fraction <= 1.0f, "rays.fraction must be in (0, 1]");
    if (r.kind == RaySet::Kind::kRandomPoints) {
        Require(r.count >= 1 && r.count <= RaySet::kMaxPoints,
                "rays.count must be 1 to " + std::to_string(RaySet::kMaxPoints));
        Require(std::isfinite(r.footprint) && r.footprint >= 0.0f && r.footprint <= 256.0f,
                "rays.footprint must be 0 (automatic) to 256 pixels");
    }
    for (int r0 = 0; r0 < 4; ++r0)
        for (int c = 0; c < 4; ++c)
            Require(std::isfinite(s.object_transform[c][r0]), "object_transform is not finite");
    Require(std::abs(glm::determinant(glm::mat3(s.object_transform))) > 1e-12f,
            "object_transform is singular");
    for (BufferKind k : s.buffers)
        Require(MarchWrites(k) || (s.npr && SourceOf(k) == BufferSource::kNpr),
                std::string("buffer '") + BufferName(k) + "' comes from " + WrittenBy(k));
    if (s.npr) detail::ValidateNpr(s);
}

// The checks that concern the volume and the transfer function (after ValidateSettings).
void Validate(const Volume& volume, const DeviceTransferFunction* tf, const RenderSettings& s,
              bool classifies) {
    if (s.mode == RenderMode::kDvr && s.classification == Classification::kPost)
        Require(tf != nullptr || classifies,
                "DVR with per-sample classification needs a transfer function (or a tf2d filter)");
    volume.channel("geo");  // throws naming the channels if missing
    Require(volume.HasChannel(s.normal_channel),
            "normal_channel '" + s.normal_channel + "' is not a channel of the volume");
    if (s.mode == RenderMode::kDvr && s.classification == Classification::kPre) {
        for (const char* c : {"opacity", "red", "green", "blue"}) {
            if (!volume.HasChannel(c)) {
                throw InvalidArgument(
                    std::string("render settings: pre-classified DVR needs channel '") + c +
                    "': run Classify on the volume first");
            }
        }
    }
}


// What decides the ray caster's program; every build option is a function of it (kOptions).
struct Plan {
    RenderMode mode = RenderMode::kDvr;
    bool perspective = true;
    const ImagePlane* plane = nullptr;
    RaySet::Kind rays = RaySet::Kind::kPixels;
    bool pre = false, lut = false, table_corrected = false, shading = false;
    bool gradient_volume = false, writes_normal = false, deferred_cvg = false, opacity_normals = false;
    bool writes_curvature = false, bspline = false;
    const detail::FilterProgram* filters = nullptr;
    int packet_lanes = 0;  // raycast_packets.cl at this many rays a work-item; 0: raycast.cl
};

struct BuildOption {
    const char* name;
    std::function<int(const Plan&)> value;
};

// The ray caster's build options (kernels/render/*.clh say what each selects), one table.
const std::vector<BuildOption>& Options() {
    static const std::vector<BuildOption> kOptions = {
        {"BRICK", [](const Plan&) { return detail::kBrickSize; }},
        {"LANES", [](const Plan& p) { return std::max(p.packet_lanes, 1); }},
        {"MARCH_DVR", [](const Plan& p) { return p.mode == RenderMode::kDvr; }},
        {"MARCH_ISO", [](const Plan& p) { return p.mode == RenderMode::kIso; }},
        {"MARCH_MIP", [](const Plan& p) { return p.mode == RenderMode::kMip; }},
        {"PERSPECTIVE", [](const Plan& p) { return p.perspective; }},
        {"CURVED_PLANE",
         [](const Plan& p) {
             return p.plane->shape == ImagePlane::Shape::kCurve   ? 1
                    : p.plane->shape == ImagePlane::Shape::kPatch ? 2
                                                                  : 0;
         }},
        {"CURVE_VERTICAL", [](const Plan& p) { return p.plane->vertical; }},
        {"RAYS_ALONG_NORMAL",
         [](const Plan& p) { return p.plane->rays == ImagePlane::Rays::kAlongNormal; }},
        {"RAYS_SUBSET", [](const Plan& p) { return p.rays == RaySet::Kind::kRandomPixels; }},
        {"RAYS_POINTS", [](const Plan& p) { return p.rays == RaySet::Kind::kRandomPoints; }},
        {"PRE_CLASSIFIED", [](const Plan& p) { return p.pre; }},
        {"HAS_LUT", [](const Plan& p) { return p.lut; }},
        {"TABLE_CORRECTED", [](const Plan& p) { return p.table_corrected; }},
        {"SHADING", [](const Plan& p) { return p.shading; }},
        {"GRADIENT_VOLUME", [](const Plan& p) { return p.gradient_volume; }},
        {"WRITES_NORMAL", [](const Plan& p) { return p.writes_normal; }},
        {"WRITES_CURVATURE", [](const Plan& p) { return p.writes_curvature; }},
        {"BSPLINE_GRADIENT", [](const Plan& p) { return p.bspline; }},
        {"DEFERRED_CVG", [](const Plan& p) { return p.deferred_cvg; }},
        {"NORMAL_FIELD", [](const Plan& p) { return p.opacity_normals; }},
        {"GROWN_BOX",
         [](const Plan& p) { return p.mode == RenderMode::kDvr && !p.filters->near.empty(); }},
        {"MAKES_OPACITY", [](const Plan& p) { return p.filters->makes_opacity; }},
        {"GEOMETRY_FILTERS", [](const Plan& p) { return p.filters->geometry; }},
        {"CUTAWAY_FILTERS", [](const Plan& p) { return p.filters->cutaway; }},
        {"SAMPLE_FILTERS", [](const Plan& p) { return p.filters->sample; }},
        {"NORMAL_FILTERS", [](const Plan& p) { return p.filters->normal; }},
        {"SAMPLE_GRADIENT",
         [](const Plan& p) {
             return p.filters->sample && p.filters->gradient ? (p.filters->classifies ? 2 : 1) : 0;
         }},
        {"NO_SKIP", [](const Plan& p) { return p.filters->no_skip; }},
    };
    return kOptions;
}

std::string BuildOptions(const Plan& plan) {
    std::string options;
    for (const BuildOption& o : Options())
        options += std::string(" -D") + o.name + "=" + std::to_string(o.value(plan));
    return options;
}

// The output slots of the write stage: the march's buffers in registry order, colour first (those
// requested, and those NPR shading reads).
constexpr int kOutputSlots = 8;

// Bands of the ray packets' rows of work-groups (Launch): a run of 4 rows of work-groups (PoCL's
// 64 at 2 threads, 16 across a 512-pixel image at 16 lanes) then takes one from each quarter of
// the image.
constexpr int kPacketBands = 4;

ImageBuffers MakeImage(Context& context, const RenderSettings& s, std::vector<BufferKind>* slots) {
    ImageBuffers out(context, s.width, s.height);
    out.Add(BufferKind::kColor);
    for (BufferKind k : s.buffers)
        if (MarchWrites(k)) out.Add(k);
    if (s.npr)
        for (BufferKind k : detail::NprInputs(*s.npr)) out.Add(k);
    *slots = out.Kinds();
    return out;
}

// write_result (kernels/render/result.clh) for the buffers in `slots`.
std::string WriteCode(const std::vector<BufferKind>& slots) {
    std::string code =
        "void write_result(__constant const RenderParams* P, const RayResult* r, size_t pixel,\n"
        "                  OUTPUT_PARAMS) {\n";
    for (std::size_t i = 0; i < slots.size(); ++i) {
        const auto& info = detail::BufferInfoOf(slots[i]);
        const std::size_t n = info.device_values.size();
        for (std::size_t c = 0; c < n; ++c) {
            code += "    out" + std::to_string(i) + "[pixel * " + std::to_string(n) + " + " +
                    std::to_string(c) + "] = " + info.device_values[c] + ";\n";
        }
    }
    return code + "}\n";
}

void BindOutputs(detail::Kernel& kernel, const ImageBuffers& out,
                 const std::vector<BufferKind>& slots) {
    for (int i = 0; i < kOutputSlots; ++i)
        kernel.Args(out.Get(i < int(slots.size()) ? slots[std::size_t(i)] : BufferKind::kColor));
}

bool NeedsGradients(const RenderSettings& s) {
    return s.shading || std::any_of(s.buffers.begin(), s.buffers.end(), [](BufferKind k) {
               return k == BufferKind::kNormal || k == BufferKind::kShade;
           });
}

// The parameters for marching a grid of `size` voxels placed by `i2w` (index -> world), whose
// smallest world spacing is `voxel`, and the image plane's control points; the table's range is
// left at 0.
RenderParams MakeParams(const Camera& camera, const RenderSettings& s, const glm::mat4& i2w,
                        glm::ivec3 size, float voxel, std::vector<cl_float4>* plane_points) {
    RenderParams p{};
    const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::cross(right, forward);
    const float aspect = float(s.width) / float(s.height);
    const bool perspective = camera.projection == Camera::Projection::kPerspective;
    const float half_h = perspective ? std::tan(glm::radians(camera.fov_y) * 0.5f)
                                     : 0.5f * camera.ortho_height;
    const glm::vec2 half(half_h * aspect, half_h);
    p.eye = detail::Float4(camera.eye, glm::length(camera.target - camera.eye));
    p.forward = detail::Float4(forward);
    p.right = detail::Float4(right);
    p.up = detail::Float4(up);
    p.half_extent = cl_float4{{half.x, half.y, 0.0f, 0.0f}};
    p.light_count = cl_int(s.lights.size());
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
        const Light& l = s.lights[i];
        p.light_vec[i] = l.type == Light::Type::kDirectional
                             ? detail::Float4(-glm::normalize(l.direction), 0.0f)
                             : detail::Float4(l.position, 1.0f);
        p.light_color[i] = detail::Float4(l.color * l.intensity);
    }
    p.ambient = detail::Float4(s.ambient_light);
    p.material = cl_float4{
        {s.material.ambient, s.material.diffuse, s.material.specular, s.material.shininess}};
    const glm::mat4 w2i = glm::inverse(i2w);
    const auto rows = detail::AffineRows(w2i);
    const auto back = detail::AffineRows(i2w);
    const auto grad = detail::GradientToWorldRows(w2i);
    for (int r = 0; r < 3; ++r) {
        p.w2i[r] = rows[r];
        p.i2w[r] = back[r];
        p.grad_to_world[r] = grad[r];
    }
    // The marched box's centre and radius in the world (depth ranges of the filters).
    const glm::vec3 lo(-0.5f), hi = glm::vec3(size) - 0.5f;
    const glm::vec3 centre = glm::vec3(i2w * glm::vec4(0.5f * (lo + hi), 1.0f));
    float radius = 0.0f;
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        radius = std::max(radius, glm::length(glm::vec3(i2w * glm::vec4(corner, 1.0f)) - centre));
    }
    p.world_center = detail::Float4(centre, radius);
    p.background = detail::Float4(s.background, 1.0f);
    p.surface_color = detail::Float4(s.surface_color, 1.0f);
    p.size = detail::Int4(size);
    p.bricks = detail::Int4(detail::BrickCounts(size));
    p.width = s.width;
    p.height = s.height;
    p.step = s.step * voxel;
    p.opacity_exponent = s.step;  // the table's opacity is per voxel; a step is `step` voxels
    p.iso = s.iso;
    p.early_termination = s.early_termination;
    p.depth_threshold = s.depth_threshold;
    p.seed = s.seed;
    p.jitter = s.jitter ? 1 : 0;
    p.ray_count = s.rays.count;
    p.ray_fraction = s.rays.fraction;
    p.footprint = s.rays.footprint > 0.0f
                      ? s.rays.footprint
                      : 1.5f * std::sqrt(float(s.width) * float(s.height) /
                                         float(std::max(s.rays.count, 1)));
    *plane_points = detail::PackImagePlane(s.image_plane, half, perspective, p);
    return p;
}

// The filters' view of the render (depth range, background, step, value range).
detail::FilterContext MakeFilterContext(Context& context, const RenderSettings& s,
                                        const RenderParams& p, const Camera& camera, float voxel,
                                        const DeviceTransferFunction* tf) {
    detail::FilterContext c;
    c.context = &context;
    c.mode = s.mode;
    const glm::vec3 centre(p.world_center.s[0], p.world_center.s[1], p.world_center.s[2]);
    const float radius = p.world_center.s[3];
    const float distance = camera.projection == Camera::Projection::kPerspective
                               ? glm::length(centre - camera.eye)
                               : glm::dot(centre - camera.eye,
                                          glm::normalize(camera.target - camera.eye));
    c.near = std::max(distance - radius, 0.0f);
    c.far = std::max(distance + radius, c.near + 1e-6f);
    c.background = s.background;
    c.step = s.step * voxel;
    c.voxel = voxel;
    c.value_range = tf ? 1.0f / tf->inv_range() : 1.0f;
    return c;
}

// What one march binds besides the parameters and outputs (stand-ins where unused).
struct MarchInputs {
    const Buffer *geo, *opacity, *red, *green, *blue, *lut, *skip, *volume_skip, *minmax, *gradients,
        *normals;
    const Buffer* cvg_table;
    const std::vector<cl_float4>* plane_points;
};

// Builds the program for `plan` and launches the march over the ray set into `out` (and, for
// rays from random points, the splat passes), then NPR shading's strokes.
void Launch(Context& context, const RenderSettings& s, const detail::NprPlan* npr, const Plan& plan,
            const RenderParams& params, const MarchInputs& in, ImageBuffers& out,
            const std::vector<BufferKind>& slots, const detail::FilterProgram& filters,
            const std::string& extra_code, const std::function<void(detail::Kernel&)>& bind_more) {
    const bool packets = plan.packet_lanes > 0;
    const std::string options = BuildOptions(plan);
    const std::string write = WriteCode(slots);
    ImageView view;
    view.perspective = plan.perspective;
    view.pixel = 2.0f * params.half_extent.s[1] / float(params.height);
    view.right = glm::vec3(params.right.s[0], params.right.s[1], params.right.s[2]);
    view.up = glm::vec3(params.up.s[0], params.up.s[1], params.up.s[2]);
    out.set_view(view);
    const Buffer p = context.Upload(&params, sizeof params);
    const Buffer block =
        context.Upload(filters.block.data(), filters.block.size() * sizeof(cl_float4));
    const bool points = plan.rays == RaySet::Kind::kRandomPoints;
    const std::size_t count = std::size_t(params.ray_count);
    const Buffer record_store = points ? context.Allocate(count * 16 * sizeof(float)) : Buffer();
    const Buffer& records = points ? record_store : *in.geo;  // a stand-in when unused
    detail::Kernel kernel(context, packets ? "render/raycast_packets" : "render/raycast",
                          packets ? "raycast_packets" : "raycast", options,
                          extra_code + filters.code + write);
    kernel.Args(*in.geo, *in.opacity, *in.red, *in.green, *in.blue, *in.lut, *in.skip,
                *in.volume_skip, *in.minmax,
                *in.gradients, *in.normals, p, block);
    detail::BindFilterControls(kernel, filters, *in.geo);
    const Buffer plane =
        context.Upload(in.plane_points->data(), in.plane_points->size() * sizeof(cl_float4));
    kernel.Args(*in.cvg_table, plane);
    BindOutputs(kernel, out, slots);
    kernel.Args(records);
    if (bind_more) bind_more(kernel);
    if (packets) {
        // The tiles of raycast_packets.cl (common/packet.clh's PK_TILE_X): 4 x 4 rays at 16
        // lanes, 4 x 2 at 8, 2 x 2 at 4; work-groups of 8 x 8 tiles. Their rows of work-groups
        // go as kPacketBands bands (the second index) of rows (the third; pk_tile_row in the
        // kernel): PoCL's pthread device deals a kernel's work-groups to its threads in runs of
        // consecutive ones (64 at 2 threads, x fastest), which then take a row from each band,
        // not a quarter of the image that may hold all of the head (one thread marched it while
        // the other sat idle: shaded DVR of the CT head at 16 lanes took 1.25x its CPU time over
        // two threads; docs/performance.md, "Ray packets: work-groups that balance").
        const int lanes = plan.packet_lanes, tile_x = lanes == 4 ? 2 : 4, tile_y = lanes / tile_x;
        const int tiles_x = (params.width + tile_x - 1) / tile_x,
                  tiles_y = (params.height + tile_y - 1) / tile_y;
        const int group_rows = (tiles_y + 7) / 8, bands = std::min(group_rows, kPacketBands);
        kernel.Launch3D({tiles_x, bands * 8, (group_rows + bands - 1) / bands}, {8, 8, 1});
    } else if (points)
        kernel.Launch1D(count, 64);
    else
        kernel.Launch2D(std::size_t(params.width), std::size_t(params.height), 8, 8);
    if (npr) {
        detail::PaintNpr(context, *npr, params, p, options, out);
        // The buffers it read go unless they were asked for.
        for (BufferKind k : detail::NprInputs(*s.npr))
            if (std::find(s.buffers.begin(), s.buffers.end(), k) == s.buffers.end()) out.Remove(k);
    }
    if (!points) return;
    // Each pixel takes the nearest ray's record (render/splat.cl).
    const int pixels = params.width * params.height;
    Buffer claims = context.Scratch(std::size_t(pixels) * sizeof(cl_int));
    detail::Kernel(context, "render/splat", "splat_clear", options, write)
        .Args(claims, cl_int(pixels))
        .Launch1D(std::size_t(pixels), 64);
    detail::Kernel(context, "render/splat", "splat_claim", options, write)
        .Args(p, claims)
        .Launch1D(count, 64);
    detail::Kernel resolve(context, "render/splat", "splat_resolve", options, write);
    resolve.Args(p, claims, records);
    BindOutputs(resolve, out, slots);
    resolve.Launch2D(std::size_t(params.width), std::size_t(params.height), 8, 8);
}

}  // namespace

ImageBuffers Render(const Volume& volume, const DeviceTransferFunction* tf, const Camera& camera,
                    const RenderSettings& s) {
    Context& context = volume.context();
    const glm::mat4 i2w = s.object_transform * volume.IndexToWorld();
    const float voxel = std::min({glm::length(glm::vec3(i2w[0])), glm::length(glm::vec3(i2w[1])),
                                  glm::length(glm::vec3(i2w[2]))});
    ValidateSettings(camera, s);
    std::vector<cl_float4> plane_points;
    RenderParams p = MakeParams(camera, s, i2w, volume.geometry().size, voxel, &plane_points);
    const bool perspective = camera.projection == Camera::Projection::kPerspective;
    const std::optional<detail::NprPlan> npr =
        s.npr ? std::optional(detail::PlanNpr(*s.npr, p, perspective)) : std::nullopt;
    detail::FilterContext filter_context = MakeFilterContext(context, s, p, camera, voxel, tf);
    filter_context.volume = &volume;
    detail::FilterProgram filters = detail::CompileFilters(s.filters, filter_context);
    Validate(volume, tf, s, filters.classifies);
    // NaN voxels are missing data, filled in a copy (host/render/nan_fill.hpp).
    if (const std::optional<Volume> filled = detail::NanFilled(volume))
        return Render(*filled, tf, camera, s);
    const glm::mat4 w2i = glm::inverse(i2w);
    const glm::mat3 lin(w2i);
    if (s.mode == RenderMode::kDvr) {
        // The box that holds the filters' regions, in index units per axis: a world margin times
        // the length of each row of world -> index, and the sweep on its side.
        const glm::vec3 rows(glm::length(glm::row(lin, 0)), glm::length(glm::row(lin, 1)),
                             glm::length(glm::row(lin, 2)));
        glm::vec3 lo(0.0f), hi(0.0f);
        for (const detail::MarchedNear& m : filters.near) {
            const glm::vec3 sweep = lin * m.sweep;
            lo = glm::max(lo, m.below * rows + glm::max(-sweep, 0.0f));
            hi = glm::max(hi, m.below * rows + glm::max(sweep, 0.0f));
        }
        p.grow_lo = detail::Float4(lo);
        p.grow_hi = detail::Float4(hi);
    }
    if (tf) {
        p.lut_size = DeviceTransferFunction::kTableSize;
        p.lut_lo = tf->lo();
        p.lut_inv_range = tf->inv_range();
    }
    std::vector<BufferKind> slots;
    ImageBuffers out = MakeImage(context, s, &slots);
    const bool pre = s.mode == RenderMode::kDvr && s.classification == Classification::kPre;
    // Which bricks can contribute: from the transfer function (DVR), the iso-value, or the
    // classified opacity (the volume's own occupancy, whose skip map is cached), and where
    // filters make opacity; MIP reads the brick maxima directly.
    std::function<Buffer()> occupancy;
    std::string occupancy_channel = "geo", occupancy_tag;
    if (filters.no_skip) {
        // nothing is skipped
    } else if (s.mode == RenderMode::kDvr && pre) {
        occupancy_channel = "opacity";
        occupancy_tag = "opacity > 0";
        occupancy = [&] {
            return detail::OccupancyFromRange(volume, "opacity", std::numeric_limits<float>::min(),
                                              std::numeric_limits<float>::infinity());
        };
    } else if (s.mode == RenderMode::kDvr) {
        occupancy_tag = "table " + tf->occupancy_key();
        occupancy = [&] { return detail::OccupancyFromTable(volume, "geo", *tf); };
    } else if (s.mode == RenderMode::kIso) {
        occupancy_tag = "iso " + std::string(reinterpret_cast<const char*>(&s.iso), sizeof(s.iso));
        occupancy = [&] { return detail::OccupancyFromRange(volume, "geo", s.iso, s.iso); };
    }
    const Buffer* own_skip =
        occupancy ? &detail::CachedSkipMap(volume, occupancy_channel, occupancy_tag, occupancy)
                  : nullptr;
    // With filters that make opacity, the march visits their regions too (`marched`); where only
    // they can contribute, the volume's own skip map (`volume_skip`) lets it leap what they say is
    // clear.
    Buffer own, marched;
    for (const detail::MarchedNear& m : filters.near) {
        if (!occupancy) break;
        if (own.empty()) own = occupancy();
        Buffer near = detail::OccupancyFromRange(
            volume, m.channel, -std::numeric_limits<float>::infinity(), m.below);
        if (m.sweep != glm::vec3(0.0f)) near = detail::SweepOccupancy(volume, near, lin * m.sweep);
        marched = detail::UniteOccupancy(volume, marched.empty() ? own : marched, near);
    }
    const bool two_maps = !marched.empty();
    const Buffer marched_skip = two_maps ? detail::SkipMap(volume, std::move(marched)) : Buffer();
    const Buffer* skip = two_maps ? &marched_skip : own_skip;
    const Buffer* volume_skip = two_maps ? own_skip : nullptr;
    const Buffer& minmax = detail::BrickMinMax(volume, "geo");

    Plan plan;
    plan.mode = s.mode;
    plan.perspective = camera.projection == Camera::Projection::kPerspective;
    plan.plane = &s.image_plane;
    plan.rays = s.rays.kind;
    plan.pre = pre;
    plan.lut = tf != nullptr;
    // DVR looks opacities up from a table corrected for this render's step, unless sample
    // filters change the opacity per voxel first.
    plan.table_corrected = tf && s.mode == RenderMode::kDvr && !pre && !filters.sample;
    plan.shading = s.shading;
    plan.writes_normal = s.npr || std::any_of(s.buffers.begin(), s.buffers.end(), [](BufferKind k) {
        return k == BufferKind::kNormal || k == BufferKind::kShade;
    });
    plan.filters = &filters;
    Buffer step_table;
    if (plan.table_corrected) {
        step_table = context.Allocate(tf->table().bytes());
        detail::Kernel(context, "render/step_table", "step_corrected_table")
            .Args(tf->table(), cl_int(DeviceTransferFunction::kTableSize), s.step, step_table)
            .Launch1D(DeviceTransferFunction::kTableSize, 64);
    }
    plan.writes_curvature =
        std::count(s.buffers.begin(), s.buffers.end(), BufferKind::kCurvature) > 0 ||
        (s.npr && s.npr->direction == NprShading::Direction::kCurvature);
    plan.bspline = s.gradients == Gradients::kBSpline;
    const bool wants_gradients = NeedsGradients(s) || filters.gradient || filters.normal;
    plan.gradient_volume = wants_gradients && s.gradient_volume && !plan.bspline &&
                           detail::GradientVolumeFits(volume);
    const Buffer& gradients =
        plan.gradient_volume ? detail::GradientVolume(volume, s.normal_channel) : minmax;

    // Packets of Context::ray_lanes rays on CPU devices (raycast_packets.cl says why) for DVR,
    // post- or pre-classified (with filters that have a lane form), and filter-free iso, over
    // pixel ray sets, where the corner indices of the gradient volume's floats fit their 32-bit
    // gathers and x has two voxels (pairs along x are read as one element). Their hooks are then
    // generated at those lanes.
    const glm::ivec3 n = volume.geometry().size;
    const int lanes = context.ray_lanes();
    const bool packets =
        s.ray_packets && context.device().type == "cpu" && lanes > 1 &&
        ((s.mode == RenderMode::kDvr && (pre || tf) && filters.lane_form && !filters.no_skip) ||
         (s.mode == RenderMode::kIso && s.filters.empty())) &&
        s.rays.kind != RaySet::Kind::kRandomPoints && !plan.writes_curvature && !plan.bspline &&
        (plan.gradient_volume || !wants_gradients) && n.x >= 2 &&
        4.0 * double(n.x) * double(n.y) * double(n.z) < 2147483647.0;
    plan.packet_lanes = packets ? lanes : 0;
    if (packets && !s.filters.empty()) {
        filter_context.lanes = lanes;
        filters = detail::CompileFilters(s.filters, filter_context);
    }

    const Buffer& geo = volume.channel("geo");
    const Buffer& opacity = pre ? volume.channel("opacity") : geo;
    const Buffer& red = pre ? volume.channel("red") : geo;
    const Buffer& green = pre ? volume.channel("green") : geo;
    const Buffer& blue = pre ? volume.channel("blue") : geo;
    const Buffer& table = !step_table.empty() ? step_table : tf ? tf->table() : geo;
    Launch(context, s, npr ? &*npr : nullptr, plan, p,
           {&geo, &opacity, &red, &green, &blue, &table, skip ? skip : &minmax,
            volume_skip ? volume_skip : &minmax, &minmax, &gradients,
            &volume.channel(s.normal_channel), &geo, &plane_points},
           out, slots, filters, {}, {});
    return out;
}

ImageBuffers RenderCvg(const CvgTree& tree, const VolumeGeometry& grid, const Camera& camera,
                       const RenderSettings& s) {
    ValidateSettings(camera, s);
    Require(s.mode == RenderMode::kDvr, "deferred CVG renders mode DVR only");
    Require(std::count(s.buffers.begin(), s.buffers.end(), BufferKind::kCurvature) == 0,
            "deferred CVG has no curvature buffer (its Hessian would be the term's): materialise "
            "the term first");
    Require(s.gradients == Gradients::kCentral,
            "deferred CVG takes its normals by central differences (gradients 'central')");
    Require(!s.npr || s.npr->direction != NprShading::Direction::kCurvature,
            "deferred CVG has no curvature buffer for npr.direction 'curvature'");
    Require(s.normal_channel == "geo" || s.normal_channel == "opacity",
            "deferred CVG takes normals from 'geo' or 'opacity', not '" + s.normal_channel + "'");
    Context& context = detail::CheckCvg(tree, grid);
    // The virtual grid is placed in the world by its geometry alone, like a Volume with the
    // identity transform, then by the render's placement.
    const glm::mat4 i2w = s.object_transform * grid.IndexToSpace();
    const float voxel = std::min({glm::length(glm::vec3(i2w[0])), glm::length(glm::vec3(i2w[1])),
                                  glm::length(glm::vec3(i2w[2]))});
    std::vector<cl_float4> plane_points;
    const RenderParams p = MakeParams(camera, s, i2w, grid.size, voxel, &plane_points);
    const bool perspective = camera.projection == Camera::Projection::kPerspective;
    const std::optional<detail::NprPlan> npr =
        s.npr ? std::optional(detail::PlanNpr(*s.npr, p, perspective)) : std::nullopt;
    const detail::FilterProgram filters =
        detail::CompileFilters(s.filters, MakeFilterContext(context, s, p, camera, voxel, nullptr));
    Require(!filters.classifies, "deferred CVG is classified by its leaves, not by a tf2d filter");
    std::vector<BufferKind> slots;
    ImageBuffers out = MakeImage(context, s, &slots);
    const Buffer table = detail::CvgTable(context, tree, grid.IndexToSpace());

    Plan plan;
    plan.mode = RenderMode::kDvr;
    plan.perspective = camera.projection == Camera::Projection::kPerspective;
    plan.plane = &s.image_plane;
    plan.rays = s.rays.kind;
    plan.shading = s.shading;
    plan.writes_normal = s.npr || std::any_of(s.buffers.begin(), s.buffers.end(), [](BufferKind k) {
        return k == BufferKind::kNormal || k == BufferKind::kShade;
    });
    plan.deferred_cvg = true;
    plan.opacity_normals = s.normal_channel == "opacity";
    plan.filters = &filters;
    const Volume& leaf0 = *tree.objects()[0];
    const Buffer& unused = leaf0.channel("geo");
    Launch(context, s, npr ? &*npr : nullptr, plan, p,
           {&leaf0.channel("geo"), &leaf0.channel("opacity"), &leaf0.channel("red"),
            &leaf0.channel("green"), &leaf0.channel("blue"), &unused, &unused, &unused, &unused,
            &unused, &unused, &table, &plane_points},
           out, slots, filters, tree.ToOpenCL(),
           [&](detail::Kernel& kernel) { detail::BindCvgLeaves(kernel, tree, 1); });
    return out;
}

}  // namespace volart
