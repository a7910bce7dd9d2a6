// Generate: procedural fields written into a channel by the device; the checks and device layout
// of procedures, shared with procedure control volumes.
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>

#include "host/model/control_access.hpp"
#include "volart/model.hpp"

namespace volart {
namespace {

using K = Procedure::Kind;

constexpr std::pair<K, const char*> kKindNames[] = {
    {K::kSphere, "sphere"},         {K::kBox, "box"},
    {K::kTorus, "torus"},           {K::kBlobs, "blobs"},
    {K::kRings, "rings"},           {K::kChecker, "checker"},
    {K::kGradient, "gradient"},     {K::kConstant, "constant"},
    {K::kNoise, "noise"},           {K::kFbm, "fbm"},
    {K::kTurbulence, "turbulence"},
};

bool Finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string Str(float v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

class Checker {
  public:
    explicit Checker(const Procedure& p)
        : what_(std::string(ProcedureKindName(p.kind)) + " procedure: ") {}
    void Positive(float v, const char* name) const {
        if (!std::isfinite(v) || !(v > 0.0f))
            throw InvalidArgument(what_ + name + " must be finite and > 0, got " + Str(v));
    }
    void Finite3(glm::vec3 v, const char* name) const {
        if (!Finite(v)) throw InvalidArgument(what_ + name + " must be finite");
    }
    void Axis(glm::vec3 v) const {
        Finite3(v, "axis");
        if (glm::length(v) < 1e-12f)
            throw InvalidArgument(what_ + "axis must be a non-zero vector");
    }
    void Octaves(int octaves) const {
        if (octaves < 1 || octaves > Procedure::kMaxOctaves) {
            throw InvalidArgument(what_ + "octaves must be 1 to " +
                                  std::to_string(Procedure::kMaxOctaves) + ", got " +
                                  std::to_string(octaves));
        }
    }
    [[noreturn]] void Fail(const std::string& message) const {
        throw InvalidArgument(what_ + message);
    }

  private:
    std::string what_;
};

void Check(const Procedure& p) {
    const Checker c(p);
    c.Finite3(p.center, "center");
    switch (p.kind) {
        case K::kSphere:
            c.Positive(p.radius, "radius");
            break;
        case K::kBox:
            for (int a = 0; a < 3; ++a) c.Positive(p.half_size[a], "half_size");
            break;
        case K::kTorus:
            c.Positive(p.major, "major");
            c.Positive(p.minor, "minor");
            c.Axis(p.axis);
            break;
        case K::kBlobs:
            if (p.blobs.empty()) c.Fail("no blobs");
            if (p.blobs.size() > std::size_t(Procedure::kMaxBlobs)) {
                c.Fail(std::to_string(p.blobs.size()) + " blobs, at most " +
                       std::to_string(Procedure::kMaxBlobs));
            }
            for (std::size_t i = 0; i < p.blobs.size(); ++i) {
                if (!Finite(glm::vec3(p.blobs[i])) || !(p.blobs[i].w > 0.0f) ||
                    !std::isfinite(p.blobs[i].w)) {
                    c.Fail("blob " + std::to_string(i) +
                           " needs a finite centre and a positive radius");
                }
            }
            break;
        case K::kRings:
            c.Axis(p.axis);
            c.Positive(p.period, "period");
            break;
        case K::kChecker:
            c.Positive(p.period, "period");
            break;
        case K::kGradient:
            c.Axis(p.axis);
            break;
        case K::kConstant:
            if (!std::isfinite(p.value)) c.Fail("value must be finite");
            break;
        case K::kFbm:
        case K::kTurbulence:
            c.Octaves(p.octaves);
            c.Positive(p.lacunarity, "lacunarity");
            c.Positive(p.gain, "gain");
            [[fallthrough]];
        case K::kNoise:
            c.Positive(p.frequency, "frequency");
            c.Finite3(p.offset, "offset");
            break;
    }
}

}  // namespace

const char* ProcedureKindName(Procedure::Kind kind) {
    for (const auto& [k, name] : kKindNames)
        if (k == kind) return name;
    return "unknown";
}

std::optional<Procedure::Kind> ProcedureKindFromName(const std::string& name) {
    for (const auto& [k, n] : kKindNames)
        if (name == n) return k;
    return std::nullopt;
}

namespace detail {

ProcedureParams PackProcedure(const Procedure& p) {
    Check(p);
    const bool has_axis = p.kind == K::kTorus || p.kind == K::kRings || p.kind == K::kGradient;
    ProcedureParams params{};
    params.center = Float4(p.center);
    params.axis = Float4(has_axis ? glm::normalize(p.axis) : p.axis);
    params.shape = cl_float4{{p.radius, p.major, p.minor, p.period}};
    params.half_size = Float4(p.half_size, p.value);
    params.noise = cl_float4{{p.frequency, p.lacunarity, p.gain, 0.0f}};
    params.offset = Float4(p.offset);
    params.blob_count = cl_int(p.blobs.size());
    params.octaves = p.octaves;
    for (std::size_t i = 0; i < p.blobs.size(); ++i) params.blobs[i] = Float4(p.blobs[i]);
    return params;
}

std::string ProcedureFunction(Procedure::Kind kind) {
    return std::string("procedure_") + ProcedureKindName(kind);
}

}  // namespace detail

void Generate(Volume& volume, const Procedure& procedure, const std::string& channel) {
    const detail::ProcedureParams packed = detail::PackProcedure(procedure);
    const detail::TargetGrid grid =
        detail::MakeTargetGrid(volume, volume.geometry().IndexToSpace());
    if (!volume.HasChannel(channel)) volume.AddChannel(channel);
    const glm::ivec3 size = volume.geometry().size;
    Context& context = volume.context();
    // In a buffer, not a by-value argument: the procedures read it through a __global pointer.
    const Buffer params = context.Upload(&packed, sizeof packed);
    const detail::FilterShape shape = detail::FilterShapeOf(volume, grid, nullptr);
    const std::string options =
        "-DPROCEDURE=" + detail::ProcedureFunction(procedure.kind) + detail::LanesOption(shape);
    detail::Kernel(context, "model/procedural", "procedural_field", options)
        .Args(volume.channel(channel), grid, params)
        .LaunchRows(size, shape.lanes, shape.rows);
}

}  // namespace volart
