// HostVolume, VolumeGeometry and VoxelType: sizes and names of the voxel types, the index-to-space
// map, typed voxel access, statistics and conversion to and from float.
#include "volart/host_volume.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "file_util.hpp"
#include "volart/error.hpp"

namespace volart {
namespace {

using io_detail::VisitVoxelType;

template <class T>
T Load(const std::byte* p) {
    T value;
    std::memcpy(&value, p, sizeof(T));
    return value;
}

void CheckDataSize(const HostVolume& volume, const char* what) {
    const std::size_t want = volume.geometry.VoxelCount() * VoxelTypeSize(volume.type);
    if (volume.data.size() != want) {
        throw InvalidArgument(std::string(what) + ": volume holds " +
                              std::to_string(volume.data.size()) + " bytes, its geometry needs " +
                              std::to_string(want));
    }
}

}  // namespace

std::size_t VoxelTypeSize(VoxelType type) {
    return VisitVoxelType(type, [](auto t) { return sizeof(t); });
}

const char* VoxelTypeName(VoxelType type) {
    switch (type) {
        case VoxelType::kInt8:
            return "signed char";
        case VoxelType::kUInt8:
            return "unsigned char";
        case VoxelType::kInt16:
            return "short";
        case VoxelType::kUInt16:
            return "unsigned short";
        case VoxelType::kInt32:
            return "int";
        case VoxelType::kUInt32:
            return "unsigned int";
        case VoxelType::kFloat:
            return "float";
        case VoxelType::kDouble:
            return "double";
    }
    throw InvalidArgument("invalid VoxelType " + std::to_string(int(type)));
}

glm::mat4 VolumeGeometry::IndexToSpace() const {
    glm::mat3 linear = axes;
    for (int i = 0; i < 3; ++i) linear[i] *= spacing[i];
    glm::mat4 m(linear);
    m[3] = glm::vec4(origin, 1.0f);
    return m;
}

double HostVolume::ValueAt(std::size_t index) const {
    const std::size_t size = VoxelTypeSize(type);
    if (index >= data.size() / size) {
        throw InvalidArgument("HostVolume::ValueAt: index " + std::to_string(index) +
                              " is outside the " + std::to_string(data.size() / size) + " voxels");
    }
    return VisitVoxelType(
        type, [&](auto t) { return double(Load<decltype(t)>(data.data() + index * sizeof(t))); });
}

ValueStats HostVolume::Stats() const {
    CheckDataSize(*this, "HostVolume::Stats");
    return VisitVoxelType(type, [&](auto t) {
        using T = decltype(t);
        const std::size_t count = data.size() / sizeof(T);
        ValueStats stats;
        double min = std::numeric_limits<double>::infinity();
        double max = -min;
        double sum = 0.0;
        for (std::size_t i = 0; i < count; ++i) {
            const double v = double(Load<T>(data.data() + i * sizeof(T)));
            if (std::isnan(v)) {
                ++stats.nan_count;
                continue;
            }
            min = std::min(min, v);
            max = std::max(max, v);
            sum += v;
        }
        const std::size_t valid = count - stats.nan_count;
        if (valid == 0) {
            const double nan = std::numeric_limits<double>::quiet_NaN();
            stats.min = stats.max = stats.mean = nan;
        } else {
            stats.min = min;
            stats.max = max;
            stats.mean = sum / double(valid);
        }
        return stats;
    });
}

std::vector<float> HostVolume::ToFloat() const {
    CheckDataSize(*this, "HostVolume::ToFloat");
    return VisitVoxelType(type, [&](auto t) {
        using T = decltype(t);
        std::vector<float> values(data.size() / sizeof(T));
        for (std::size_t i = 0; i < values.size(); ++i) {
            values[i] = float(Load<T>(data.data() + i * sizeof(T)));
        }
        return values;
    });
}

HostVolume HostVolume::FromFloat(const VolumeGeometry& geometry, std::vector<float> values) {
    if (geometry.size.x < 1 || geometry.size.y < 1 || geometry.size.z < 1) {
        throw InvalidArgument("HostVolume::FromFloat: sizes must be positive, got " +
                              std::to_string(geometry.size.x) + " " +
                              std::to_string(geometry.size.y) + " " +
                              std::to_string(geometry.size.z));
    }
    if (values.size() != geometry.VoxelCount()) {
        throw InvalidArgument("HostVolume::FromFloat: " + std::to_string(values.size()) +
                              " values for a geometry of " + std::to_string(geometry.VoxelCount()) +
                              " voxels");
    }
    HostVolume volume;
    volume.geometry = geometry;
    volume.type = VoxelType::kFloat;
    volume.data.resize(values.size() * sizeof(float));
    std::memcpy(volume.data.data(), values.data(), volume.data.size());
    return volume;
}

}  // namespace volart
