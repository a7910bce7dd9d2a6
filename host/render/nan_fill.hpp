// Internal: NaN voxels before rendering (kernels/render/nan_fill.cl). A NaN voxel is missing data.
// The renderer reads a copy of the volume in which each is filled:
// - with the mean of the non-NaN voxels among the 26 around it, so that scattered holes close as
//   interpolation across them would;
// - where it has none (inside a region of NaN, such as the outside of a mask), with the channel's
//   smallest value, which renders as nothing under the transfer functions, iso-values and MIP of
//   data whose lowest value is air or background.
// Interpolating NaN instead would make every sample it reaches NaN: DVR drew nothing at all where
// every 7th voxel was NaN (docs/reliability.md).
#pragma once

#include <optional>
#include <string>

#include "volart/volume.hpp"

namespace volart::detail {

// `volume` with the NaN voxels of its channels known to hold them (Volume::holds_nan) filled as
// above, the other channels copied on the device; nullopt when none is known to. Nothing is read
// back: the smallest value is found on the device, once, and cached with the volume.
std::optional<Volume> NanFilled(const Volume& volume);

}  // namespace volart::detail
