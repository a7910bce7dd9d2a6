// The cached gradient volume of a channel.
#include "host/render/gradient.hpp"

#include "host/core/cl.hpp"

namespace volart::detail {

bool GradientVolumeFits(const Volume& volume) {
    const std::uint64_t bytes = std::uint64_t(volume.voxel_count()) * 4 * sizeof(float);
    const DeviceInfo& d = volume.context().device();
    return bytes <= d.max_allocation && bytes <= d.global_memory / 4;
}

const Buffer& GradientVolume(const Volume& volume, const std::string& channel) {
    if (const Buffer* cached = volume.FindDerived(channel, "gradient")) return *cached;
    const Buffer& grid = volume.channel(channel);
    Buffer gradients = volume.context().Allocate(volume.voxel_count() * 4 * sizeof(float));
    Kernel(volume.context(), "render/gradient", "gradient_volume")
        .Args(grid, Int4(volume.geometry().size), gradients)
        .Launch3D(volume.geometry().size);
    return volume.StoreDerived(channel, "gradient", std::move(gradients));
}

}  // namespace volart::detail
