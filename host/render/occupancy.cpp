// Brick min/max (cached per channel), occupancy and skip maps for empty-space skipping.
#include "host/render/occupancy.hpp"

#include <algorithm>
#include <cmath>

#include "host/core/cl.hpp"

namespace volart::detail {
namespace {

const std::string kMinMaxKey = "brick_minmax_" + std::to_string(kBrickSize);

std::string Options() {
    return "-DBRICK=" + std::to_string(kBrickSize) + " -DSKIP_CAP=" + std::to_string(kSkipCap);
}

int BrickTotal(const Volume& volume) {
    const glm::ivec3 b = BrickCounts(volume.geometry().size);
    return b.x * b.y * b.z;
}

}  // namespace

// Three separable passes turn 0 / kSkipCap occupancy into capped Chebyshev distances.
Buffer SkipMap(const Volume& volume, Buffer occupancy) {
    Context& context = volume.context();
    const glm::ivec3 bricks = BrickCounts(volume.geometry().size);
    Buffer other = context.Allocate(occupancy.bytes());
    for (int axis = 0; axis < 3; ++axis) {
        Kernel(context, "render/occupancy", "skip_distance", Options())
            .Args(occupancy, Int4(bricks), cl_int(axis), cl_int(kSkipCap), other)
            .Launch3D(bricks, {8, 4, 2});
        std::swap(occupancy, other);
    }
    return occupancy;
}

const Buffer& CachedSkipMap(const Volume& volume, const std::string& channel,
                            const std::string& tag, const std::function<Buffer()>& occupancy) {
    if (const Buffer* cached = volume.FindDerived(channel, "skip_map", tag)) return *cached;
    return volume.StoreDerived(channel, "skip_map", SkipMap(volume, occupancy()), tag);
}

glm::ivec3 BrickCounts(glm::ivec3 size) { return (size + kBrickSize - 1) / kBrickSize; }

const Buffer& BrickMinMax(const Volume& volume, const std::string& channel) {
    if (const Buffer* cached = volume.FindDerived(channel, kMinMaxKey)) return *cached;
    const Buffer& grid = volume.channel(channel);
    const glm::ivec3 bricks = BrickCounts(volume.geometry().size);
    Buffer minmax = volume.context().Allocate(std::size_t(BrickTotal(volume)) * 2 * sizeof(float));
    Kernel(volume.context(), "render/occupancy", "brick_minmax", Options())
        .Args(grid, Int4(volume.geometry().size), Int4(bricks), minmax)
        .Launch3D(bricks, {4, 4, 4});
    return volume.StoreDerived(channel, kMinMaxKey, std::move(minmax));
}

Buffer OccupancyFromTable(const Volume& volume, const std::string& channel,
                          const DeviceTransferFunction& tf) {
    const Buffer& minmax = BrickMinMax(volume, channel);
    const int count = BrickTotal(volume);
    Buffer occupancy = volume.context().Allocate(std::size_t(count));
    Kernel(volume.context(), "render/occupancy", "occupancy_from_table", Options())
        .Args(minmax, cl_int(count), tf.nonzero_before(),
              cl_int(DeviceTransferFunction::kTableSize), tf.lo(), tf.inv_range(), occupancy)
        .Launch1D(std::size_t(count), 64);
    return occupancy;
}

Buffer OccupancyFromRange(const Volume& volume, const std::string& channel, float lo, float hi) {
    const Buffer& minmax = BrickMinMax(volume, channel);
    const int count = BrickTotal(volume);
    Buffer occupancy = volume.context().Allocate(std::size_t(count));
    Kernel(volume.context(), "render/occupancy", "occupancy_from_range", Options())
        .Args(minmax, cl_int(count), lo, hi, occupancy)
        .Launch1D(std::size_t(count), 64);
    return occupancy;
}

Buffer SweepOccupancy(const Volume& volume, const Buffer& occupancy, glm::vec3 sweep) {
    const glm::vec3 in_bricks = sweep / float(kBrickSize);
    const float longest = std::max({std::abs(in_bricks.x), std::abs(in_bricks.y), std::abs(in_bricks.z)});
    const int steps = int(std::ceil(longest)) + 1;  // pieces shorter than a brick
    const glm::ivec3 bricks = BrickCounts(volume.geometry().size);
    Buffer out = volume.context().Allocate(occupancy.bytes());
    Kernel(volume.context(), "render/occupancy", "occupancy_sweep", Options())
        .Args(occupancy, Int4(bricks), Float4(in_bricks), cl_int(steps), out)
        .Launch3D(bricks, {8, 4, 2});
    return out;
}

Buffer UniteOccupancy(const Volume& volume, const Buffer& a, const Buffer& b) {
    const int count = BrickTotal(volume);
    Buffer out = volume.context().Allocate(a.bytes());
    Kernel(volume.context(), "render/occupancy", "occupancy_union", Options())
        .Args(a, b, cl_int(count), out)
        .Launch1D(std::size_t(count), 64);
    return out;
}

}  // namespace volart::detail
