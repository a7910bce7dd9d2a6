// Distance volumes f_distvol(X, iso): exact Euclidean distances in world units from a channel's
// iso-value, computed on the device (docs/distance.md has the formulas and the algorithm).
//
// "Inside" means X >= iso. NaN voxels compare false, so they are outside. Distances are measured
// in the grid's world frame: the spacing of each axis (anisotropic grids such as the 1 x 1 x 2 CT
// head are exact), scaled by the volume's transform.
//
// Two definitions:
//   kVoxel    the distance from each voxel centre to the nearest inside voxel centre, 0 inside:
//             scipy.ndimage.distance_transform_edt(~(X >= iso), sampling=spacing). Signed: inside
//             voxels get minus the distance to the nearest outside voxel centre (so no voxel is 0).
//   kSurface  the distance from each voxel centre to the iso-surface X = iso itself, located with
//             sub-voxel accuracy from the linear crossings along voxel edges. Signed: negative
//             inside.
//
// A volume with no surface (every voxel on one side of iso) gets, everywhere:
//   all outside: +infinity (every mode);
//   all inside:  0 (kVoxel, unsigned), -infinity (kVoxel signed, kSurface signed),
//                +infinity (kSurface unsigned: there is no surface to be near).
#pragma once

#include <limits>
#include <string>

#include "volart/volume.hpp"

namespace volart {

enum class DistanceMode { kVoxel, kSurface };

struct DistanceOptions {
    // The iso-value; there is no sensible default, so an unset one is NaN and is rejected.
    float iso = std::numeric_limits<float>::quiet_NaN();
    DistanceMode mode = DistanceMode::kSurface;
    bool signed_distance = false;
};

// Writes channel `output` (created if missing) of `volume`: the distance volume of channel `input`
// under `options`, in world units, on the device with no host transfer. `output` may equal
// `input` (the input is copied on the device first).
// Throws InvalidArgument, before any device work, for a NaN or infinite iso-value (naming "iso"),
// an unknown mode or a missing input channel; Unsupported when the grid's world axes are not
// orthogonal (distances would not separate per axis) or, in kSurface mode, when the index bits
// of the three axes total more than 31 (features pack voxel coordinates into 32 bits: up to
// 1024^3 or 2048 x 2048 x 512).
void DistanceVolume(Volume& volume, const DistanceOptions& options,
                    const std::string& input = "geo", const std::string& output = "distance");

// "voxel" / "surface"; ParseDistanceMode throws InvalidArgument naming the accepted names.
DistanceMode ParseDistanceMode(const std::string& name);
const char* DistanceModeName(DistanceMode mode);

}  // namespace volart
