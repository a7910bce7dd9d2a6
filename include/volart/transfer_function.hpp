// Transfer functions (paper 3.1, f_lookup): piecewise-linear colour and opacity over the data
// value. One definition serves both uses: classification of a volume before rendering (Classify,
// model.hpp) and lookup per sample inside the ray caster. Both read the same device table built
// here.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "volart/context.hpp"

namespace volart {

struct ColorPoint {
    float value = 0.0f;
    glm::vec3 color{1.0f};  // each component in [0, 1]
};

struct OpacityPoint {
    float value = 0.0f;
    float opacity = 0.0f;  // opacity of a slab one voxel (the smallest spacing) thick, in [0, 1]
};

class TransferFunction {
  public:
    TransferFunction() = default;
    // Throws InvalidArgument when a list is empty, values are not finite or not in non-decreasing
    // order, or a colour or opacity lies outside [0, 1].
    TransferFunction(std::vector<ColorPoint> color, std::vector<OpacityPoint> opacity);

    const std::vector<ColorPoint>& color_points() const { return color_; }
    const std::vector<OpacityPoint>& opacity_points() const { return opacity_; }

    // Exact piecewise-linear evaluation: (r, g, b, opacity). Outside the control points the end
    // values hold; a NaN value is transparent black.
    glm::vec4 Evaluate(float value) const;
    // Smallest and largest control-point value of both lists.
    float MinValue() const;
    float MaxValue() const;

  private:
    std::vector<ColorPoint> color_;
    std::vector<OpacityPoint> opacity_;
};

// A transfer function baked into a device table of `kTableSize` entries spanning [MinValue,
// MaxValue], read with linear interpolation between entries. Between control points closer than a
// table step the device value can differ from Evaluate by up to the slope change times a table
// step.
class DeviceTransferFunction {
  public:
    static constexpr int kTableSize = 4096;

    DeviceTransferFunction(Context& context, const TransferFunction& tf);

    const TransferFunction& function() const { return function_; }
    const Buffer& table() const { return table_; }
    // The table by component: 2 kTableSize floats a component (red, green, blue, opacity), entry
    // i holding the component at i and at i + 1 (the last entry twice), for lookups that read
    // both in one 64-bit load (kernels/common/transfer.clh).
    const Buffer& entry_pairs() const { return entry_pairs_; }
    // kTableSize + 1 ints: entry i counts the table entries below i with opacity > 0 (the renderer
    // uses it to find bricks the function leaves empty).
    const Buffer& nonzero_before() const { return nonzero_before_; }
    // What decides which values the function leaves transparent: the table's range and which of
    // its entries have opacity > 0, as bytes. Functions with equal keys make the same bricks empty
    // (the renderer caches a skip map under it).
    const std::string& occupancy_key() const { return occupancy_key_; }
    float lo() const { return lo_; }
    float inv_range() const { return inv_range_; }

  private:
    TransferFunction function_;
    Buffer table_;  // kTableSize float4 (r, g, b, opacity)
    Buffer entry_pairs_;
    Buffer nonzero_before_;
    std::string occupancy_key_;
    float lo_ = 0.0f;
    float inv_range_ = 0.0f;
};

}  // namespace volart
