// Classify: f_lookup over a whole channel, writing opacity and colour channels on the device.
#include "host/core/cl.hpp"
#include "volart/model.hpp"

namespace volart {

void Classify(Volume& volume, const DeviceTransferFunction& tf, const std::string& source) {
    const Buffer& src = volume.channel(source);  // throws, naming the channels, if missing
    const std::size_t count = volume.voxel_count();
    for (const char* name : {"opacity", "red", "green", "blue"}) {
        if (!volume.HasChannel(name)) volume.AddChannel(name);
    }
    detail::Kernel(volume.context(), "model/lookup", "lookup_classify")
        .Args(src, tf.table(), cl_int(DeviceTransferFunction::kTableSize), tf.lo(), tf.inv_range(),
              cl_ulong(count), volume.channel("opacity"), volume.channel("red"),
              volume.channel("green"), volume.channel("blue"))
        .Launch1D(count, 256);
}

}  // namespace volart
