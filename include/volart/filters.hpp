// Modelling filters f(X, C) -> X' (paper section 3.1) on any channel of a volume object, each
// driven by a control volume of any kind (control.hpp), read at the world position of every
// voxel centre. All run on the device; chains of them make no host transfer. Each throws
// InvalidArgument before any device work for a missing channel (naming the channels there are),
// a control volume of the wrong arity or another context.
#pragma once

#include <string>
#include <vector>

#include "volart/control.hpp"
#include "volart/transfer_function.hpp"

namespace volart {

// f_scale(X, C): X'(p) = X(p) * C(p); C has one component (Fig 4b: opacity times a control volume).
void Scale(Volume& volume, const std::string& channel, const ControlVolume& factor);

// f_smooth: a Gaussian blur of `channel` with standard deviation `sigma` world units (per axis
// sigma / spacing voxels, weights exp(-k^2 / (2 s^2)) over |k| <= ceil(3 s), normalised),
// separable along the grid's axes, the edge voxels repeating beyond the grid; written into
// `output` (`channel` itself when empty; created if missing). For example, normals and curvatures
// of a CT scan without the steps of its slices (RenderSettings::normal_channel). sigma is at most
// 64 voxels along every axis.
void Smooth(Volume& volume, const std::string& channel, float sigma,
            const std::string& output = {});

// f_distort(X, C): X'(p) = X(p + C(p)) with C's three components a world-space offset, X read
// trilinearly; beyond X's box (voxel centres +- 0.5 voxel) kClamp repeats the edge voxels and
// kZero reads 0. Written into `output` (`channel` itself when empty; created if missing).
void Distort(Volume& volume, const std::string& channel, const ControlVolume& offset,
             ControlVolume::Boundary boundary = ControlVolume::Boundary::kClamp,
             const std::string& output = {});

// f_lookup(X, C_LUT): channels defined by a transfer-function lookup of a source of any kind (one
// component). Each target takes one component of the looked-up (red, green, blue, opacity), so
// Fig 4(c)'s red = lookup(noise, LUT) is {{"red", LookupComponent::kRed}}. Classify (model.hpp)
// is this filter on the object's own channel with all four components.
enum class LookupComponent { kRed, kGreen, kBlue, kOpacity };
struct LookupTarget {
    std::string channel;  // created if missing
    LookupComponent component = LookupComponent::kOpacity;
};
// Throws InvalidArgument for 0 or more than 4 targets, or the same channel twice.
void Lookup(Volume& volume, const ControlVolume& source, const DeviceTransferFunction& lut,
            const std::vector<LookupTarget>& targets);

}  // namespace volart
