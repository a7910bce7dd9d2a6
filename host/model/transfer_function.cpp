// Transfer functions: validation, exact evaluation and the device table shared by classification
// and the ray caster.
#include "volart/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "volart/error.hpp"

namespace volart {
namespace {

template <class P, class F>
void CheckPoints(const std::vector<P>& points, const char* what, F&& range_ok) {
    if (points.empty()) {
        throw InvalidArgument(std::string("transfer function: no ") + what + " points");
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        const std::string where =
            std::string("transfer function: ") + what + " point " + std::to_string(i);
        if (!std::isfinite(points[i].value)) throw InvalidArgument(where + ": value is not finite");
        if (i > 0 && points[i].value < points[i - 1].value) {
            throw InvalidArgument(where + ": values must be in non-decreasing order");
        }
        if (!range_ok(points[i])) throw InvalidArgument(where + ": " + what + " outside [0, 1]");
    }
}

// Piecewise-linear interpolation over points sorted by value; the end values hold outside.
template <class P, class Get>
auto Interpolate(const std::vector<P>& points, float v, Get&& get) {
    if (v <= points.front().value) return get(points.front());
    if (v >= points.back().value) return get(points.back());
    auto hi = std::upper_bound(points.begin(), points.end(), v,
                               [](float x, const P& p) { return x < p.value; });
    auto lo = hi - 1;
    const float span = hi->value - lo->value;
    const float f = span > 0.0f ? (v - lo->value) / span : 1.0f;
    return get(*lo) + (get(*hi) - get(*lo)) * f;
}

bool InUnit(float x) { return x >= 0.0f && x <= 1.0f; }

}  // namespace

TransferFunction::TransferFunction(std::vector<ColorPoint> color, std::vector<OpacityPoint> opacity)
    : color_(std::move(color)), opacity_(std::move(opacity)) {
    CheckPoints(color_, "colour", [](const ColorPoint& p) {
        return InUnit(p.color.r) && InUnit(p.color.g) && InUnit(p.color.b);
    });
    CheckPoints(opacity_, "opacity", [](const OpacityPoint& p) { return InUnit(p.opacity); });
}

glm::vec4 TransferFunction::Evaluate(float value) const {
    if (std::isnan(value) || color_.empty() || opacity_.empty()) return glm::vec4(0.0f);
    const glm::vec3 c = Interpolate(color_, value, [](const ColorPoint& p) { return p.color; });
    const float a = Interpolate(opacity_, value, [](const OpacityPoint& p) { return p.opacity; });
    return glm::vec4(c, a);
}

float TransferFunction::MinValue() const {
    return std::min(color_.front().value, opacity_.front().value);
}

float TransferFunction::MaxValue() const {
    return std::max(color_.back().value, opacity_.back().value);
}

DeviceTransferFunction::DeviceTransferFunction(Context& context, const TransferFunction& tf)
    : function_(tf) {
    if (tf.color_points().empty() || tf.opacity_points().empty()) {
        throw InvalidArgument("transfer function is empty");
    }
    lo_ = tf.MinValue();
    const float range = tf.MaxValue() - lo_;
    inv_range_ = range > 0.0f ? 1.0f / range : 0.0f;
    std::vector<glm::vec4> table(kTableSize);
    for (int i = 0; i < kTableSize; ++i) {
        table[i] = tf.Evaluate(lo_ + range * float(i) / float(kTableSize - 1));
    }
    table_ = context.Upload(table.data(), table.size() * sizeof(glm::vec4));
    std::vector<float> pairs(std::size_t(8) * kTableSize);
    for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < kTableSize; ++i) {
            const std::size_t at = 2 * (std::size_t(k) * kTableSize + std::size_t(i));
            pairs[at] = table[i][k];
            pairs[at + 1] = table[std::min(i + 1, kTableSize - 1)][k];
        }
    }
    entry_pairs_ = context.Upload(pairs.data(), pairs.size() * sizeof(float));
    std::vector<std::int32_t> nonzero_before(kTableSize + 1, 0);
    for (int i = 0; i < kTableSize; ++i)
        nonzero_before[i + 1] = nonzero_before[i] + (table[i].a > 0.0f ? 1 : 0);
    nonzero_before_ =
        context.Upload(nonzero_before.data(), nonzero_before.size() * sizeof(std::int32_t));
    occupancy_key_.assign(reinterpret_cast<const char*>(&lo_), sizeof(lo_));
    occupancy_key_.append(reinterpret_cast<const char*>(&inv_range_), sizeof(inv_range_));
    static_assert(kTableSize % 8 == 0);
    for (int i = 0; i < kTableSize; i += 8) {
        char bits = 0;
        for (int k = 0; k < 8; ++k) bits = char(bits | (table[i + k].a > 0.0f ? 1 << k : 0));
        occupancy_key_ += bits;
    }
}

}  // namespace volart
