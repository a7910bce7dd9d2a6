// ProbeSamples / ProbeGradients: the device's trilinear and gradient functions at given points.
#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

namespace volart {
namespace {

Buffer UploadPoints(Context& context, const std::vector<glm::vec3>& points) {
    std::vector<glm::vec4> padded;
    padded.reserve(points.size());
    for (const auto& p : points) padded.emplace_back(p, 0.0f);
    return context.Upload(padded.data(), padded.size() * sizeof(glm::vec4));
}

void CheckCount(const std::vector<glm::vec3>& points) {
    if (points.empty()) throw InvalidArgument("probe: no points");
    if (points.size() > std::size_t(std::numeric_limits<cl_int>::max()))
        throw InvalidArgument("probe: too many points");
}

}  // namespace

std::vector<float> ProbeSamples(const Volume& volume, const std::string& channel,
                                const std::vector<glm::vec3>& world_points) {
    CheckCount(world_points);
    Context& context = volume.context();
    const Buffer& grid = volume.channel(channel);
    Buffer points = UploadPoints(context, world_points);
    Buffer out = context.Allocate(world_points.size() * sizeof(float));
    const auto w2i = detail::AffineRows(volume.WorldToIndex());
    detail::Kernel(context, "model/probe", "probe_sample")
        .Args(grid, detail::Int4(volume.geometry().size), w2i[0], w2i[1], w2i[2], points,
              cl_int(world_points.size()), out)
        .Launch1D(world_points.size());
    std::vector<float> values(world_points.size());
    context.Download(out, values.data(), values.size() * sizeof(float));
    return values;
}

std::vector<glm::vec3> ProbeGradients(const Volume& volume, const std::string& channel,
                                      const std::vector<glm::vec3>& world_points) {
    CheckCount(world_points);
    Context& context = volume.context();
    const Buffer& grid = volume.channel(channel);
    Buffer points = UploadPoints(context, world_points);
    Buffer out = context.Allocate(world_points.size() * sizeof(glm::vec4));
    const glm::mat4 world_to_index = volume.WorldToIndex();
    const auto w2i = detail::AffineRows(world_to_index);
    const auto g2w = detail::GradientToWorldRows(world_to_index);
    detail::Kernel(context, "model/probe", "probe_gradient")
        .Args(grid, detail::Int4(volume.geometry().size), w2i[0], w2i[1], w2i[2], g2w[0], g2w[1],
              g2w[2], points, cl_int(world_points.size()), out)
        .Launch1D(world_points.size());
    std::vector<glm::vec4> values(world_points.size());
    context.Download(out, values.data(), values.size() * sizeof(glm::vec4));
    std::vector<glm::vec3> gradients;
    gradients.reserve(values.size());
    for (const auto& g : values) gradients.emplace_back(g);
    return gradients;
}

}  // namespace volart
