// f_stroke: the settings checked and packed, then kernels/model/stroke.cl's two passes (candidate
// records per lattice cell, then a gather per voxel) or its count of accepted candidates.
#include "volart/stroke.hpp"

#include <cmath>
#include <sstream>
#include <utility>

#include "host/model/control_access.hpp"
#include "volart/error.hpp"

namespace volart {
namespace {

// Must match StrokeParams in kernels/model/stroke.cl.
struct StrokeParams {
    cl_float4 origin;
    cl_int4 cells;
    cl_float4 shape, direction, accept;
    cl_int shape_kind, orientation, blend, value_from_source;
    cl_float value;
    cl_uint seed;
    cl_int attractor_count, pad0;
    cl_float4 attractor[StrokeSettings::kMaxAttractors];
    cl_float attractor_radius[StrokeSettings::kMaxAttractors];
};
static_assert(sizeof(StrokeParams) == 432, "StrokeParams must match its OpenCL C layout");

// Candidate positions and accept decisions must not depend on the device's division and sqrt.
constexpr const char* kOptions = "-cl-fp32-correctly-rounded-divide-sqrt";

std::string Str(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

[[noreturn]] void Fail(const std::string& message) { throw InvalidArgument("stroke: " + message); }

void Positive(float v, const char* name) {
    if (!std::isfinite(v) || !(v > 0.0f))
        Fail(std::string(name) + " must be finite and > 0, got " + Str(v));
}

void Finite(float v, const char* name) {
    if (!std::isfinite(v)) Fail(std::string(name) + " must be finite, got " + Str(v));
}

bool Finite3(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The world distance beyond which a stroke covers nothing.
float Reach(const StrokeSettings& s) {
    switch (s.shape) {
        case StrokeSettings::Shape::kSphere:
            return s.radius;
        case StrokeSettings::Shape::kEllipsoid:
            return std::max(0.5f * s.length, s.radius);
        case StrokeSettings::Shape::kCapsule:
            return 0.5f * s.length + s.radius;
    }
    return s.radius;
}

void CheckAttractors(const std::vector<Attractor>& attractors) {
    if (attractors.size() > std::size_t(StrokeSettings::kMaxAttractors)) {
        Fail(std::to_string(attractors.size()) + " attractors, at most " +
             std::to_string(StrokeSettings::kMaxAttractors));
    }
    for (std::size_t i = 0; i < attractors.size(); ++i) {
        const Attractor& a = attractors[i];
        const std::string what = "attractor " + std::to_string(i) + ": ";
        if (!Finite3(a.position) || !std::isfinite(a.strength))
            Fail(what + "position and strength must be finite");
        if (!std::isfinite(a.radius) || !(a.radius > 0.0f))
            Fail(what + "radius must be finite and > 0, got " + Str(a.radius));
    }
}

void CheckSettings(const StrokeSettings& s) {
    Positive(s.radius, "radius");
    Positive(s.length, "length");
    Positive(s.spacing, "spacing");
    if (!(s.jitter >= 0.0f && s.jitter <= 1.0f))
        Fail("jitter must be in [0, 1], got " + Str(s.jitter));
    if (!std::isfinite(s.density) || !(s.density >= 0.0f))
        Fail("density must be finite and >= 0, got " + Str(s.density));
    if (!(s.softness >= 0.0f && s.softness <= 1.0f))
        Fail("softness must be in [0, 1], got " + Str(s.softness));
    if (!Finite3(s.direction) || glm::length(s.direction) < 1e-12f)
        Fail("direction must be a finite non-zero vector");
    CheckAttractors(s.attractors);
    if (std::isnan(s.min_value) || std::isnan(s.max_value) || s.min_value > s.max_value) {
        Fail("min_value (" + Str(s.min_value) + ") must not exceed max_value (" + Str(s.max_value) +
             ")");
    }
    Finite(s.value, "value");
}

// Everything both passes need: the checked settings packed for the device.
StrokeParams Pack(const Volume& volume, const std::string& channel, const StrokeSettings& s) {
    volume.channel(channel);  // throws, naming the channels there are
    CheckSettings(s);
    if (s.density_control) detail::CheckControl(*s.density_control, 1, volume, "stroke");
    const Bounds bounds = volume.WorldBounds();
    glm::dvec3 cells;
    for (int a = 0; a < 3; ++a)
        cells[a] = std::max(1.0, std::ceil(double(bounds.Extent()[a]) / double(s.spacing)));
    const double total = cells.x * cells.y * cells.z;
    if (total > double(StrokeSettings::kMaxCells)) {
        Fail("spacing " + Str(s.spacing) + " gives " + Str(cells.x) + " x " + Str(cells.y) + " x " +
             Str(cells.z) + " candidate cells, more than 2^26; use a spacing of at least " +
             Str(s.spacing * std::cbrt(total / double(StrokeSettings::kMaxCells)) * 1.01));
    }
    const float reach = Reach(s);
    if (reach > float(StrokeSettings::kMaxReachCells) * s.spacing) {
        Fail("a stroke reaches " + Str(reach) + " (radius and length), more than " +
             std::to_string(StrokeSettings::kMaxReachCells) + " cells of spacing " +
             Str(s.spacing) + "; use a spacing of at least " +
             Str(reach / StrokeSettings::kMaxReachCells) + " or a radius and length within " +
             Str(StrokeSettings::kMaxReachCells * s.spacing));
    }
    StrokeParams p{};
    p.origin = detail::Float4(bounds.min, s.spacing);
    p.cells = cl_int4{{cl_int(cells.x), cl_int(cells.y), cl_int(cells.z), cl_int(total)}};
    // The gather's reach in cells, with a margin for the rounding of a voxel's cell coordinate.
    p.shape = cl_float4{{s.radius, 0.5f * s.length, s.softness, reach / s.spacing + 1e-3f}};
    p.direction = detail::Float4(glm::normalize(s.direction));
    p.accept = cl_float4{{s.density, s.jitter, s.min_value, s.max_value}};
    p.shape_kind = cl_int(s.shape);
    p.orientation = cl_int(s.orientation);
    p.blend = cl_int(s.blend);
    p.value_from_source = s.value_from_source;
    p.value = s.value;
    p.seed = s.seed;
    p.attractor_count = cl_int(s.attractors.size());
    for (std::size_t i = 0; i < s.attractors.size(); ++i) {
        p.attractor[i] = detail::Float4(s.attractors[i].position, s.attractors[i].strength);
        p.attractor_radius[i] = s.attractors[i].radius;
    }
    return p;
}

// The density control's code, or a constant 1 when there is none.
std::string DensityCode(const StrokeSettings& s) {
    return s.density_control ? detail::ControlCode(*s.density_control, "density", nullptr, {})
                             : detail::UnitControlCode("density");
}

// Pass 1: two float4 per cell (centre and value or NaN; axis).
Buffer Candidates(const Volume& volume, const std::string& channel, const StrokeSettings& s,
                  const StrokeParams& p) {
    Context& context = volume.context();
    const std::size_t cells = std::size_t(p.cells.s[3]);
    Buffer records = context.Allocate(cells * 2 * sizeof(cl_float4));
    const glm::mat4 world_to_index = volume.WorldToIndex();
    const auto w2i = detail::AffineRows(world_to_index);
    const auto g2w = detail::GradientToWorldRows(world_to_index);
    const Buffer& x = volume.channel(channel);
    detail::Kernel kernel(context, "model/stroke", "stroke_candidates", kOptions, DensityCode(s));
    kernel.Args(x, detail::Int4(volume.geometry().size), w2i[0], w2i[1], w2i[2], g2w[0], g2w[1],
                g2w[2], p, records);
    if (s.density_control) {
        detail::BindControl(kernel, *s.density_control);
    } else {
        detail::BindUnitControl(kernel, x);
    }
    kernel.Launch1D(cells);
    return records;
}

}  // namespace

void Stroke(Volume& volume, const std::string& channel, const StrokeSettings& settings,
            const std::string& output) {
    const StrokeParams p = Pack(volume, channel, settings);
    const Buffer records = Candidates(volume, channel, settings, p);
    const std::string& target = output.empty() ? channel : output;
    if (!volume.HasChannel(target)) volume.AddChannel(target);
    // In place when target == channel: each voxel reads only its own value before writing it.
    const Buffer& source = std::as_const(volume).channel(channel);
    detail::Kernel kernel(volume.context(), "model/stroke", "stroke_apply", kOptions,
                          DensityCode(settings));
    kernel.Args(source, volume.channel(target), detail::MakeTargetGrid(volume), p, records);
    kernel.Launch3D(volume.geometry().size);
}

std::size_t CountStrokes(const Volume& volume, const std::string& channel,
                         const StrokeSettings& settings) {
    const StrokeParams p = Pack(volume, channel, settings);
    const Buffer records = Candidates(volume, channel, settings, p);
    Context& context = volume.context();
    Buffer count = context.Allocate(sizeof(cl_uint));
    context.FillFloat(count, 0.0f);  // all bits zero: an unsigned 0
    detail::Kernel(context, "model/stroke", "stroke_count", kOptions, DensityCode(settings))
        .Args(records, p.cells.s[3], count)
        .Launch1D(std::size_t(p.cells.s[3]));
    cl_uint n = 0;
    context.Download(count, &n, sizeof n);
    return n;
}

}  // namespace volart
