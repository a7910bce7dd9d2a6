// NaN voxels filled before rendering (host/render/nan_fill.hpp).
#include "host/render/nan_fill.hpp"

#include "host/core/cl.hpp"

namespace volart::detail {
namespace {

constexpr int kChunk = 4096;  // voxels a work-item of chunk_lowest scans
const std::string kOptions = " -DCHUNK=" + std::to_string(kChunk);

// The channel's smallest non-NaN value, a device float cached with the volume: the fill reads it
// there.
const Buffer& Lowest(const Volume& volume, const std::string& channel) {
    if (const Buffer* cached = volume.FindDerived(channel, "lowest")) return *cached;
    Context& context = volume.context();
    const std::size_t count = volume.voxel_count();
    const std::size_t chunks = (count + kChunk - 1) / kChunk;
    const Buffer partial = context.Allocate(chunks * sizeof(float));
    Kernel(context, "render/nan_fill", "chunk_lowest", kOptions)
        .Args(volume.channel(channel), cl_ulong(count), partial)
        .Launch1D(chunks);
    Buffer lowest = context.Allocate(sizeof(float));
    Kernel(context, "render/nan_fill", "lowest", kOptions)
        .Args(partial, cl_int(chunks), lowest)
        .Launch1D(1, 1);
    return volume.StoreDerived(channel, "lowest", std::move(lowest));
}

}  // namespace

std::optional<Volume> NanFilled(const Volume& volume) {
    std::vector<std::string> filled_names, copied_names;
    for (const std::string& name : volume.ChannelNames())
        (volume.holds_nan(name) ? filled_names : copied_names).push_back(name);
    if (filled_names.empty()) return std::nullopt;
    Context& context = volume.context();
    Volume filled(context, volume.geometry());
    filled.set_transform(volume.transform());
    for (const std::string& name : copied_names)
        filled.AddChannel(name) = context.Clone(volume.channel(name));
    for (const std::string& name : filled_names) {
        Kernel(context, "render/nan_fill", "nan_fill", kOptions)
            .Args(volume.channel(name), filled.AddChannel(name), Int4(volume.geometry().size),
                  Lowest(volume, name))
            .Launch3D(volume.geometry().size);
    }
    return filled;
}

}  // namespace volart::detail
