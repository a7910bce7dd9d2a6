// Generate: procedural fields written into a channel by the device.
#include <cmath>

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
    cl_int blob_count, pad0, pad1, pad2;
};
static_assert(sizeof(ProcedureParams) == 16 * (3 + 3 + Procedure::kMaxBlobs + 1 + 1));

bool Finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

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
    if (!volume.HasChannel(channel)) volume.AddChannel(channel);
    detail::Kernel(volume.context(), "model/procedural", "procedural_field",
                   "-DPROCEDURE=" + std::to_string(id))
        .Args(volume.channel(channel), params)
        .Launch3D(volume.geometry().size);
}

}  // namespace volart
