// Volume::FromHost: upload in the stored type (smaller than float for most scans) and convert to a
// float channel on the device.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "host/core/cl.hpp"
#include "volart/volume.hpp"

namespace volart {
namespace {

const char* OpenCLTypeName(VoxelType type) {
    switch (type) {
        case VoxelType::kInt8:
            return "char";
        case VoxelType::kUInt8:
            return "uchar";
        case VoxelType::kInt16:
            return "short";
        case VoxelType::kUInt16:
            return "ushort";
        case VoxelType::kInt32:
            return "int";
        case VoxelType::kUInt32:
            return "uint";
        case VoxelType::kFloat:
            return "float";
        case VoxelType::kDouble:
            return nullptr;
    }
    return nullptr;
}

// Whether `count` floats from `data` (at any alignment) hold a NaN: the renderer fills those.
bool AnyNan(const void* data, std::size_t count) {
    float chunk[4096];
    for (std::size_t i = 0; i < count; i += 4096) {
        const std::size_t n = std::min<std::size_t>(4096, count - i);
        std::memcpy(chunk, static_cast<const unsigned char*>(data) + i * sizeof(float),
                    n * sizeof(float));
        for (std::size_t k = 0; k < n; ++k)
            if (std::isnan(chunk[k])) return true;
    }
    return false;
}

}  // namespace

Volume Volume::FromHost(Context& context, const HostVolume& host, const std::string& channel) {
    Volume volume(context, host.geometry);
    const std::size_t count = host.geometry.VoxelCount();
    const std::size_t want_bytes = count * VoxelTypeSize(host.type);
    if (host.data.size() != want_bytes) {
        throw InvalidArgument("HostVolume holds " + std::to_string(host.data.size()) +
                              " bytes, its geometry and type need " + std::to_string(want_bytes));
    }
    Buffer& dst = volume.AddChannel(channel);
    if (host.type == VoxelType::kFloat) {
        context.Write(dst, host.data.data(), want_bytes);
        volume.set_holds_nan(channel, AnyNan(host.data.data(), count));
    } else if (host.type == VoxelType::kDouble) {
        const std::vector<float> values = host.ToFloat();
        context.Write(dst, values.data(), values.size() * sizeof(float));
        volume.set_holds_nan(channel, AnyNan(values.data(), count));
    } else {
        Buffer src = context.Upload(host.data.data(), want_bytes);
        detail::Kernel(context, "model/convert", "convert_to_float",
                       std::string("-DSRC_T=") + OpenCLTypeName(host.type))
            .Args(src, dst, cl_ulong(count))
            .Launch1D(count, 256);
        // `src` is released here while the kernel may still run: OpenCL keeps a buffer alive
        // until the commands that use it have completed.
    }
    return volume;
}

}  // namespace volart
