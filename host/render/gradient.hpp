// Internal: the ray caster's precomputed gradient volume (kernels/render/gradient.cl).
#pragma once

#include <string>

#include "volart/volume.hpp"

namespace volart::detail {

// Whether a gradient volume of `volume` (16 bytes a voxel) fits the device comfortably: within
// its largest allocation and a quarter of its memory.
bool GradientVolumeFits(const Volume& volume);

// Per-voxel central differences of `channel` (float4, index units), computed once and cached with
// the volume until the channel is written again.
const Buffer& GradientVolume(const Volume& volume, const std::string& channel);

}  // namespace volart::detail
