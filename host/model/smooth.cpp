// f_smooth: a separable Gaussian blur of a channel, x then y then z (kernels/model/smooth.cl).
#include <cmath>

#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/filters.hpp"

namespace volart {

void Smooth(Volume& volume, const std::string& channel, float sigma, const std::string& output) {
    volume.channel(channel);  // throws, naming the channels there are
    const glm::vec3 spacing = volume.geometry().spacing;
    if (!(std::isfinite(sigma) && sigma > 0.0f))
        throw InvalidArgument("smooth: sigma must be positive and finite, got " +
                              std::to_string(sigma));
    for (int a = 0; a < 3; ++a) {
        if (!(sigma / spacing[a] <= 64.0f)) {
            throw InvalidArgument("smooth: sigma " + std::to_string(sigma) + " is " +
                                  std::to_string(sigma / spacing[a]) +
                                  " voxels along an axis, more than 64");
        }
    }
    Context& context = volume.context();
    const glm::ivec3 n = volume.geometry().size;
    const std::string into = output.empty() ? channel : output;
    if (!volume.HasChannel(into)) volume.AddChannel(into);
    const std::size_t bytes = volume.channel(channel).bytes();
    Buffer ping = context.Scratch(bytes), pong = context.Scratch(bytes);
    // x: the channel -> ping, y: ping -> pong, z: pong -> the output (which may be the channel).
    const Buffer* sources[3] = {&volume.channel(channel), &ping, &pong};
    for (int axis = 0; axis < 3; ++axis) {
        // Weights exp(-k^2 / (2 s^2)) within 3 s voxels, normalised (s = sigma in voxels).
        const float s = sigma / spacing[axis];
        const int radius = int(std::ceil(3.0f * s));
        std::vector<float> w(std::size_t(2 * radius + 1));
        double total = 0;
        for (int k = -radius; k <= radius; ++k)
            total += w[std::size_t(k + radius)] = std::exp(-0.5f * float(k * k) / (s * s));
        for (float& v : w) v = float(v / total);
        const Buffer weights = context.Upload(w.data(), w.size() * sizeof(float));
        const Buffer& dst = axis == 0 ? ping : axis == 1 ? pong : volume.channel(into);
        detail::Kernel(context, "model/smooth", "smooth_axis")
            .Args(*sources[axis], dst, detail::Int4(n), cl_int(axis), cl_int(radius), weights)
            .Launch3D(n);
    }
}

}  // namespace volart
