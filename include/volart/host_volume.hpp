// Volumes in host memory: a regular grid of voxels of one scalar type, with its geometry. This is
// what the readers produce and the writers take; `Volume` (volume.hpp) is its device-resident
// counterpart.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace volart {

enum class VoxelType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat, kDouble };

// Bytes per voxel of `type`.
std::size_t VoxelTypeSize(VoxelType type);
// The NRRD name of `type` ("short", "unsigned char", "float", ...).
const char* VoxelTypeName(VoxelType type);

// Where the voxels of a grid sit. Voxel (i, j, k) has its centre at
// origin + axes * (spacing * (i, j, k)) in the volume's own space; x (i) varies fastest in memory.
struct VolumeGeometry {
    glm::ivec3 size{1, 1, 1};
    glm::vec3 spacing{1.0f, 1.0f, 1.0f};
    glm::vec3 origin{0.0f, 0.0f, 0.0f};
    glm::mat3 axes{1.0f};  // unit direction of each grid axis (columns); identity by default

    std::size_t VoxelCount() const {
        return std::size_t(size.x) * std::size_t(size.y) * std::size_t(size.z);
    }
    // Affine map from voxel index to the volume's space (the NRRD "space").
    glm::mat4 IndexToSpace() const;
};

struct ValueStats {
    double min = 0.0;
    double max = 0.0;
    double mean = 0.0;
    std::size_t nan_count = 0;  // NaN voxels (float and double only); excluded from min, max, mean
                                // (which are NaN when every voxel is NaN)
};

// A grid of voxels of one type in host memory, native byte order.
struct HostVolume {
    VolumeGeometry geometry;
    VoxelType type = VoxelType::kFloat;
    std::vector<std::byte> data;  // geometry.VoxelCount() * VoxelTypeSize(type) bytes

    // Voxel `index` (linear) as double, whatever the type; InvalidArgument if out of range.
    double ValueAt(std::size_t index) const;
    // Stats and ToFloat throw InvalidArgument if `data` does not match the geometry and type.
    ValueStats Stats() const;
    // All voxels converted to float.
    std::vector<float> ToFloat() const;
    // A float volume holding `values` (size must match geometry.VoxelCount(), and the sizes must be
    // positive, else InvalidArgument).
    static HostVolume FromFloat(const VolumeGeometry& geometry, std::vector<float> values);
};

}  // namespace volart
