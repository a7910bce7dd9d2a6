// f_npr-shade's strokes (include/volart/npr.hpp): the parameters checked and packed, the seed
// lattice sized, and the three passes of render/npr_strokes.cl launched over the render's buffers.
#include "host/render/npr.hpp"

#include <cmath>
#include <string>

#include "host/core/cl.hpp"

namespace volart::detail {
namespace {

// A style: its device function in render/npr_strokes.cl, whether it draws several layers and
// whether its strokes stay within the objects (hatching fills regions; a pencil overshoots).
struct StyleInfo {
    NprShading::Style style;
    const char* function;
    bool layered, clip;
};
constexpr StyleInfo kStyles[] = {
    {NprShading::Style::kPencil, "npr_pencil", false, false},
    {NprShading::Style::kHatching, "npr_hatching", true, true},
};

const StyleInfo& Style(NprShading::Style style) {
    for (const StyleInfo& s : kStyles)
        if (s.style == style) return s;
    throw Error("NPR style " + std::to_string(int(style)) + " has no device function");
}

// More candidates than this is a spacing far below what strokes can show.
constexpr double kMaxCells = double(1 << 26);

void Require(bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("render settings: npr." + what);
}

bool In(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

std::vector<BufferKind> NprInputs(const NprShading& npr) {
    std::vector<BufferKind> kinds = {BufferKind::kDepth, BufferKind::kNormal, BufferKind::kShade,
                                     BufferKind::kId};
    if (npr.direction == NprShading::Direction::kCurvature) kinds.push_back(BufferKind::kCurvature);
    return kinds;
}

void ValidateNpr(const RenderSettings& s) {
    const NprShading& n = *s.npr;
    Require(In(n.spacing, 1.0f, 64.0f), "spacing must be 1 to 64 pixels");
    Require(In(n.length, 0.5f, 256.0f), "length must be 0.5 to 256 pixels");
    Require(In(n.width, 0.25f, 32.0f), "width must be 0.25 to 32 pixels");
    Require(In(n.darkness, 0.0f, 1.0f), "darkness must be 0 to 1");
    Require(In(n.wobble, 0.0f, 0.5f), "wobble must be 0 to 0.5 (of the stroke's length)");
    Require(In(n.angle, -3600.0f, 3600.0f), "angle must be finite degrees (-3600 to 3600)");
    Require(In(n.density, 0.0f, 4.0f), "density must be 0 to 4");
    Require(In(n.light, 0.0f, 1.0f), "light must be 0 to 1");
    Require(In(n.grain, 0.0f, 1.0f), "grain must be 0 to 1");
    Require(n.layers >= 1 && n.layers <= NprShading::kMaxLayers,
            "layers must be 1 to " + std::to_string(NprShading::kMaxLayers));
    const auto colour = [](glm::vec3 c) { return In(c.x, 0, 1) && In(c.y, 0, 1) && In(c.z, 0, 1); };
    Require(colour(n.paper) && colour(n.ink), "paper and ink must be colours in [0, 1]");
    if (n.direction == NprShading::Direction::kWorld) {
        const glm::vec3 d = n.world_direction;
        Require(std::isfinite(d.x + d.y + d.z) && glm::length(d) > 1e-12f,
                "world_direction must be a non-zero vector");
    }
    for (std::size_t i = 0; i < n.ids.size(); ++i)
        Require(n.ids[i] >= 0 && n.ids[i] < 32,
                "ids[" + std::to_string(i) + "] must be 0 to 31 (an object or CVG leaf id)");
    if (s.image_plane.shape != ImagePlane::Shape::kFlat)
        throw InvalidArgument("render settings: npr needs the flat image plane (its strokes are "
                              "placed by projecting onto it)");
    if (s.rays.kind != RaySet::Kind::kPixels)
        throw InvalidArgument("render settings: npr needs rays through every pixel (rays.set "
                              "'pixels'): its strokes read the depth at every pixel");
    if (!s.shading)
        throw InvalidArgument("render settings: npr needs shading on: its tone is the lights' "
                              "diffuse intensity");
}

NprPlan PlanNpr(const NprShading& npr, const RenderParams& params, bool perspective) {
    // A pixel's width where the camera's target lies.
    const float world_per_pixel = 2.0f * params.half_extent.s[1] / float(params.height) *
                                  (perspective ? params.eye.s[3] : 1.0f);
    NprParams S{};
    const float h = npr.spacing * world_per_pixel;
    glm::vec3 cell;
    glm::ivec3 cells;
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
        const float column = std::sqrt(params.i2w[0].s[a] * params.i2w[0].s[a] +
                                       params.i2w[1].s[a] * params.i2w[1].s[a] +
                                       params.i2w[2].s[a] * params.i2w[2].s[a]);
        cell[a] = h / column;
        const double n = std::ceil(double(params.size.s[a]) / double(cell[a]));
        cells[a] = int(std::min(n, kMaxCells));
        total *= n;
    }
    if (!(total <= kMaxCells)) {
        throw InvalidArgument("render settings: npr.spacing " + std::to_string(npr.spacing) +
                              " pixels seeds " + std::to_string(total) +
                              " lattice cells over the object, more than " +
                              std::to_string(std::int64_t(kMaxCells)) +
                              ": raise the spacing (or shrink the object in the view)");
    }
    S.cell = Float4(cell, h);
    S.cells = cl_int4{{cells.x, cells.y, cells.z, cells.x * cells.y * cells.z}};
    S.paper = Float4(npr.paper, 1.0f);
    S.ink = Float4(npr.ink, 1.0f);
    S.world_direction = Float4(glm::normalize(npr.world_direction));
    S.length = npr.length;
    S.width = npr.width;
    S.darkness = npr.darkness;
    S.wobble = npr.wobble;
    S.angle_cos = std::cos(glm::radians(npr.angle));
    S.angle_sin = std::sin(glm::radians(npr.angle));
    S.density = npr.density;
    S.light = npr.light;
    S.grain = npr.grain;
    S.hide = (npr.length + 2.0f * npr.spacing) * world_per_pixel;
    const StyleInfo& style = Style(npr.style);
    S.layers = style.layered ? npr.layers : 1;
    S.clip = style.clip;
    S.id_mask = 0xffffffffu;
    if (!npr.ids.empty()) {
        S.id_mask = 0;
        for (int id : npr.ids) S.id_mask |= 1u << unsigned(id);
    }
    const int direction = npr.direction == NprShading::Direction::kWorld       ? 1
                          : npr.direction == NprShading::Direction::kCurvature ? 2
                                                                               : 0;
    return {S, std::string(" -DSTROKE_STYLE=") + style.function +
                   " -DDIRECTION=" + std::to_string(direction)};
}

void PaintNpr(Context& context, const NprPlan& plan, const RenderParams& params,
              const Buffer& params_buffer, const std::string& options, ImageBuffers& out) {
    const NprParams& S = plan.params;
    const std::string npr_options = options + plan.options;
    const Buffer s_buffer = context.Upload(&S, sizeof S);
    const cl_float4 flat{};
    const Buffer plane = context.Upload(&flat, sizeof flat);
    const int pixels = params.width * params.height;
    Buffer ink = context.Scratch(std::size_t(pixels) * sizeof(cl_uint));
    const cl_uint zero = 0;
    Buffer count = context.Upload(&zero, sizeof zero);
    // T1 for the curvature direction, else a stand-in that the program does not read.
    const Buffer& curvature = out.Get(out.Has(BufferKind::kCurvature) ? BufferKind::kCurvature
                                                                      : BufferKind::kDepth);
    context.FillFloat(ink, 0.0f);  // the ink sums: 0.0f's bits are those of 0u
    Kernel(context, "render/npr_strokes", "npr_strokes", npr_options)
        .Args(params_buffer, s_buffer, plane, out.Get(BufferKind::kDepth),
              out.Get(BufferKind::kNormal), out.Get(BufferKind::kShade), out.Get(BufferKind::kId),
              curvature, ink, count)
        .Launch1D(std::size_t(S.cells.s[3]), 64);
    Kernel(context, "render/npr_strokes", "npr_resolve", npr_options)
        .Args(params_buffer, s_buffer, plane, ink, out.Get(BufferKind::kDepth),
              out.Get(BufferKind::kNormal), out.Get(BufferKind::kShade), out.Get(BufferKind::kId),
              curvature, out.Get(BufferKind::kColor), out.Add(BufferKind::kInk),
              out.Add(BufferKind::kTone),
              out.Add(BufferKind::kStroke))
        .Launch2D(std::size_t(params.width), std::size_t(params.height), 8, 8);
    out.SetStrokeCount(std::move(count));
}

}  // namespace volart::detail
