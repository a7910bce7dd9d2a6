// Internal: the empty-space-skipping structures of the ray caster (kernels/render/occupancy.cl).
#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <string>

#include "volart/transfer_function.hpp"
#include "volart/volume.hpp"

namespace volart::detail {

constexpr int kBrickSize = 4;
constexpr int kSkipCap = 16;  // the largest leap, in bricks

// Bricks per axis for a grid.
glm::ivec3 BrickCounts(glm::ivec3 size);

// Per-brick (min, max) of `channel` (float2 per brick), computed once and cached with the volume
// until the channel is written again.
const Buffer& BrickMinMax(const Volume& volume, const std::string& channel);

// Occupancy maps, one byte per brick: 0 where the brick can contribute, kSkipCap where not.
// From the bricks where `tf` is non-zero somewhere in the brick's value range:
Buffer OccupancyFromTable(const Volume& volume, const std::string& channel,
                          const DeviceTransferFunction& tf);
// From the bricks whose value range meets [lo, hi]:
Buffer OccupancyFromRange(const Volume& volume, const std::string& channel, float lo, float hi);
// The bricks the occupied ones of `occupancy` reach when swept along `sweep` (index units) too.
Buffer SweepOccupancy(const Volume& volume, const Buffer& occupancy, glm::vec3 sweep);
// The bricks occupied in either map.
Buffer UniteOccupancy(const Volume& volume, const Buffer& a, const Buffer& b);

// The skip map of an occupancy map: 0 where the brick can contribute, else k >= 1 such that every
// brick within k - 1 of it (Chebyshev distance) is empty too; k is capped at kSkipCap.
Buffer SkipMap(const Volume& volume, Buffer occupancy);
// The skip map of `occupancy()`, an occupancy map of `channel` that `tag` names (what else made
// it: a table's occupancy key, an iso-value), cached with the volume: renders that repeat it (the
// frames of an animation, a benchmark) skip its four passes. One is kept per channel.
const Buffer& CachedSkipMap(const Volume& volume, const std::string& channel,
                            const std::string& tag, const std::function<Buffer()>& occupancy);

}  // namespace volart::detail
