// Generate: procedural fields written into a channel by the device.
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>

#include "host/core/cl.hpp"
#include "volart/model.hpp"

namespace volart {
namespace {

// Must match ProcedureParams in kernels/model/procedural.cl.
struct ProcedureParams {
    cl_float4 i2w[3];
    cl_float4 center;
    cl_float4 axis;
    cl_float4 shape;
    cl_float4 blobs[Procedure::kMaxBlobs];
    cl_int4 size;
    cl_int blob_count, octaves, pad1, pad2;
    cl_float4 noise;  // frequency, lacunarity, gain
    cl_float4 offset;
};
static_assert(sizeof(ProcedureParams) == 16 * (3 + 3 + Procedure::kMaxBlobs + 1 + 1 + 2));
static_assert(offsetof(ProcedureParams, noise) == 16 * (3 + 3 + Procedure::kMaxBlobs + 2));

bool Finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string Str(float v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

// The noise kinds: frequency and offset always, the octave parameters for the sums.
void CheckNoise(const Procedure& p, const char* name, bool sums) {
    const std::string what = std::string(name) + " procedure: ";
    if (!std::isfinite(p.frequency) || !(p.frequency > 0.0f))
        throw InvalidArgument(what + "frequency must be finite and > 0, got " + Str(p.frequency));
    if (!Finite(p.offset)) throw InvalidArgument(what + "offset must be finite");
    if (!sums) return;
    if (p.octaves < 1 || p.octaves > Procedure::kMaxOctaves) {
        throw InvalidArgument(what + "octaves must be 1 to " +
                              std::to_string(Procedure::kMaxOctaves) + ", got " +
                              std::to_string(p.octaves));
    }
    if (!std::isfinite(p.lacunarity) || !(p.lacunarity > 0.0f))
        throw InvalidArgument(what + "lacunarity must be finite and > 0, got " + Str(p.lacunarity));
    if (!std::isfinite(p.gain) || !(p.gain > 0.0f))
        throw InvalidArgument(what + "gain must be finite and > 0, got " + Str(p.gain));
}

int ProcedureId(const Procedure& p) {
    switch (p.kind) {
        case Procedure::Kind::kSphere:
            if (!(p.radius > 0.0f) || !std::isfinite(p.radius))
                throw InvalidArgument("sphere procedure: radius must be positive");
            return 0;
        case Procedure::Kind::kTorus:
            if (!(p.major > 0.0f) || !(p.minor > 0.0f) || !std::isfinite(p.major + p.minor))
                throw InvalidArgument("torus procedure: major and minor radii must be positive");
            if (!Finite(p.axis) || glm::length(p.axis) < 1e-12f)
                throw InvalidArgument("torus procedure: axis must be a non-zero vector");
            return 1;
        case Procedure::Kind::kBlobs:
            if (p.blobs.empty()) throw InvalidArgument("blobs procedure: no blobs");
            if (p.blobs.size() > std::size_t(Procedure::kMaxBlobs)) {
                throw InvalidArgument("blobs procedure: " + std::to_string(p.blobs.size()) +
                                      " blobs, at most " + std::to_string(Procedure::kMaxBlobs));
            }
            for (std::size_t i = 0; i < p.blobs.size(); ++i) {
                if (!Finite(glm::vec3(p.blobs[i])) || !(p.blobs[i].w > 0.0f) ||
                    !std::isfinite(p.blobs[i].w)) {
                    throw InvalidArgument("blobs procedure: blob " + std::to_string(i) +
                                          " needs a finite centre and a positive radius");
                }
            }
            return 2;
        case Procedure::Kind::kNoise:
            CheckNoise(p, "noise", false);
            return 3;
        case Procedure::Kind::kFbm:
            CheckNoise(p, "fbm", true);
            return 4;
        case Procedure::Kind::kTurbulence:
            CheckNoise(p, "turbulence", true);
            return 5;
    }
    throw InvalidArgument("unknown procedure kind");
}

}  // namespace

void Generate(Volume& volume, const Procedure& procedure, const std::string& channel) {
    const int id = ProcedureId(procedure);
    if (!Finite(procedure.center)) throw InvalidArgument("procedure centre is not finite");
    ProcedureParams params{};
    const auto rows = detail::AffineRows(volume.geometry().IndexToSpace());
    for (int r = 0; r < 3; ++r) params.i2w[r] = rows[r];
    params.center = detail::Float4(procedure.center);
    params.axis = detail::Float4(id == 1 ? glm::normalize(procedure.axis) : procedure.axis);
    params.shape = cl_float4{{procedure.radius, procedure.major, procedure.minor, 0.0f}};
    for (std::size_t i = 0; i < procedure.blobs.size() && id == 2; ++i)
        params.blobs[i] = detail::Float4(procedure.blobs[i]);
    params.size = detail::Int4(volume.geometry().size);
    params.blob_count = cl_int(procedure.blobs.size());
    params.octaves = procedure.octaves;
    params.noise = cl_float4{{procedure.frequency, procedure.lacunarity, procedure.gain, 0.0f}};
    params.offset = detail::Float4(procedure.offset);
    if (!volume.HasChannel(channel)) volume.AddChannel(channel);
    const glm::ivec3 size = volume.geometry().size;
    const std::string options = "-DPROCEDURE=" + std::to_string(id);
    if (id >= 3 && volume.context().device().type == "cpu") {
        // 16 voxels of a row per work-item: explicit float16 code (noise.clh explains why).
        detail::Kernel(volume.context(), "model/procedural", "procedural_noise_rows", options)
            .Args(volume.channel(channel), params)
            .Launch3D({(size.x + 15) / 16, size.y, size.z}, {4, 4, 1});
        return;
    }
    detail::Kernel(volume.context(), "model/procedural", "procedural_field", options)
        .Args(volume.channel(channel), params)
        .Launch3D(size);
}

}  // namespace volart
