// f_lookup: transfer-function validation, exact evaluation, and Classify on the device against a
// plain piecewise-linear reference.
#include <cmath>
#include <limits>

#include "tests/reference/volume_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;

namespace {

struct RandomTf {
    TransferFunction tf;
    std::vector<std::pair<double, double>> curves[4];  // r, g, b, opacity
};

// Control points at integer values of [0, 4095]: the device table's nodes, so the table is exact.
// `any_values` puts them anywhere instead.
RandomTf MakeTf(std::mt19937& rng, bool any_values) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    // Strictly increasing on table nodes (a repeated value is a step, which the table smooths
    // over one node: that is the arbitrary-points case below).
    auto value = [&](float lo, float hi) {
        const float v = lo + (hi - lo) * unit(rng);
        return any_values ? v : std::min(hi - 1.0f, std::max(lo + 1.0f, std::round(v)));
    };
    RandomTf r;
    std::vector<ColorPoint> color;
    std::vector<OpacityPoint> opacity;
    color.push_back({0.0f, {unit(rng), unit(rng), unit(rng)}});
    opacity.push_back({0.0f, unit(rng)});
    for (int i = 0; i < 6; ++i) {
        color.push_back({value(color.back().value, 4095.0f - (6 - i) * 600.0f),
                         {unit(rng), unit(rng), unit(rng)}});
        opacity.push_back({value(opacity.back().value, 4095.0f - (6 - i) * 600.0f), unit(rng)});
    }
    color.push_back({4095.0f, {unit(rng), unit(rng), unit(rng)}});
    opacity.push_back({4095.0f, unit(rng)});
    for (const auto& p : color)
        for (int c = 0; c < 3; ++c) r.curves[c].push_back({p.value, p.color[c]});
    for (const auto& p : opacity) r.curves[3].push_back({p.value, p.opacity});
    r.tf = TransferFunction(color, opacity);
    return r;
}

std::vector<float> RandomValues(std::size_t n, std::mt19937& rng) {
    std::uniform_real_distribution<float> d(-200.0f, 4300.0f);  // beyond both ends too
    std::vector<float> v(n);
    for (auto& x : v) x = d(rng);
    return v;
}

// Float rounding of the table position (value * 4095 / range, values up to 4300) moves a lookup by
// about 2^-24 * 4300 in value: at most that times the steepest slope.
double RoundingBound(const RandomTf& r) {
    double slope = 0.0;
    for (const auto& curve : r.curves)
        for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
            const double dx = curve[i + 1].first - curve[i].first;
            if (dx > 0)
                slope = std::max(slope, std::abs(curve[i + 1].second - curve[i].second) / dx);
        }
    return 2e-6 + slope * 4300.0 * 4.0 / 16777216.0;
}

void CheckClassify(const RandomTf& r, glm::ivec3 size, std::mt19937& rng, double tol) {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = size;
    std::vector<float> values = RandomValues(g.VoxelCount(), rng);
    values[0] = std::numeric_limits<float>::quiet_NaN();  // NaN is transparent black
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
    DeviceTransferFunction table(ctx, r.tf);
    Classify(v, table);
    const char* names[4] = {"red", "green", "blue", "opacity"};
    for (int c = 0; c < 4; ++c) {
        std::vector<double> want(values.size());
        for (std::size_t i = 0; i < values.size(); ++i)
            want[i] = std::isnan(values[i]) ? 0.0 : ref::PiecewiseLinear(r.curves[c], values[i]);
        INFO("channel " << names[c]);
        VOLART_CHECK_CLOSE(v.Download(names[c]), want, (test::Tolerance{tol, 0.0}));
    }
}

}  // namespace

TEST_CASE("Classify matches the piecewise-linear reference on random inputs", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const RandomTf r = MakeTf(rng, false);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(13, 7, 5), glm::ivec3(100, 41, 9)})
        CheckClassify(r, size, rng, RoundingBound(r));  // points on table nodes: rounding only
}

TEST_CASE("Classify is within the table's stated bound for arbitrary control points", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const RandomTf r = MakeTf(rng, true);
    // Bound from transfer_function.hpp: slope change times a table step, over all curves.
    const double h = 4095.0 / (DeviceTransferFunction::kTableSize - 1);
    double bound = 0.0;
    for (const auto& curve : r.curves) {
        for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
            const double dx = curve[i + 1].first - curve[i].first;
            const double slope = dx > 0 ? (curve[i + 1].second - curve[i].second) / dx : 0.0;
            bound = std::max(bound, std::abs(slope) * 2.0 * h);
        }
    }
    CheckClassify(r, {31, 17, 3}, rng, std::min(1.0, bound) + RoundingBound(r));
}

TEST_CASE("TransferFunction evaluates exactly and holds its end values", "[kernel]") {
    TransferFunction tf({{0, {0, 0, 0}}, {10, {1, 0.5f, 0}}}, {{0, 0}, {5, 1}, {10, 0}});
    CHECK(tf.Evaluate(5).r == Approx(0.5));
    CHECK(tf.Evaluate(5).a == Approx(1.0));
    CHECK(tf.Evaluate(7.5f).a == Approx(0.5));
    CHECK(tf.Evaluate(-100).r == 0.0f);
    CHECK(tf.Evaluate(100).g == Approx(0.5));
    CHECK(tf.Evaluate(std::nanf("")).a == 0.0f);
    CHECK(tf.MinValue() == 0.0f);
    CHECK(tf.MaxValue() == 10.0f);
}

TEST_CASE("a transfer function with one value everywhere is constant", "[kernel]") {
    Context& ctx = test::TestContext();
    TransferFunction tf({{7, {0.25f, 0.5f, 0.75f}}}, {{7, 0.4f}});
    VolumeGeometry g;
    g.size = {3, 2, 1};
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, {-5, 0, 7, 7.5f, 100, 1e30f}));
    Classify(v, DeviceTransferFunction(ctx, tf));
    VOLART_CHECK_CLOSE(v.Download("opacity"), std::vector<float>(6, 0.4f), (test::Tolerance{1e-7}));
    VOLART_CHECK_CLOSE(v.Download("blue"), std::vector<float>(6, 0.75f), (test::Tolerance{1e-7}));
}

TEST_CASE("transfer functions reject impossible control points", "[error]") {
    using Catch::Matchers::Contains;
    CHECK_THROWS_WITH(TransferFunction({}, {{0, 0}}), Contains("no colour points"));
    CHECK_THROWS_WITH(TransferFunction({{0, {1, 1, 1}}}, {}), Contains("no opacity points"));
    CHECK_THROWS_WITH(TransferFunction({{5, {1, 1, 1}}, {4, {1, 1, 1}}}, {{0, 0}}),
                      Contains("colour point 1: values must be in non-decreasing order"));
    CHECK_THROWS_WITH(TransferFunction({{0, {1, 1, 1}}}, {{0, 1.5f}}),
                      Contains("opacity outside [0, 1]"));
    CHECK_THROWS_WITH(TransferFunction({{std::nanf(""), {1, 1, 1}}}, {{0, 1}}),
                      Contains("not finite"));
    Volume v(test::TestContext(), VolumeGeometry{});
    CHECK_THROWS_AS(
        Classify(v, DeviceTransferFunction(test::TestContext(),
                                           TransferFunction({{0, {1, 1, 1}}}, {{0, 1}}))),
        InvalidArgument);  // no "geo" channel
}
