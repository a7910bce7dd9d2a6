// Control volumes: the three kinds read through one device function, checked by materialising
// them on random grids against the C++ references (tests/reference/control_ref.hpp), the NaN rule,
// and the errors.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/control_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/control.hpp"
#include "volart/error.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// A random rigid transform (rotation about a random axis, translation), so world and grid axes
// differ.
glm::mat4 RandomTransform(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), angle(0.0f, 360.0f), t(-3.0f, 3.0f);
    glm::vec3 axis{u(rng), u(rng), u(rng)};
    if (glm::length(axis) < 0.1f) axis = {0, 0, 1};
    return glm::rotate(glm::translate(glm::mat4(1.0f), {t(rng), t(rng), t(rng)}),
                       glm::radians(angle(rng)), axis);
}

VolumeGeometry RandomGeometry(std::mt19937& rng, glm::ivec3 size, float extent) {
    std::uniform_real_distribution<float> s(0.6f, 1.4f);
    VolumeGeometry g;
    g.size = size;
    for (int a = 0; a < 3; ++a) g.spacing[a] = s(rng) * extent / float(size[a]);
    g.origin = -0.5f * glm::vec3(size - 1) * g.spacing;
    return g;
}

std::vector<float> RandomValues(std::mt19937& rng, std::size_t n) {
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    std::vector<float> v(n);
    for (auto& x : v) x = d(rng);
    return v;
}

ref::PlacedGrid Placed(const Volume& v, const std::vector<float>& values) {
    return {values, v.geometry().size, glm::dmat4(v.IndexToWorld())};
}

Volume Upload(const VolumeGeometry& g, const glm::mat4& transform,
              const std::vector<std::pair<std::string, std::vector<float>>>& channels) {
    Volume v(test::TestContext(), g);
    v.set_transform(transform);
    for (const auto& [name, values] : channels)
        test::TestContext().Write(v.AddChannel(name), values.data(), values.size() * sizeof(float));
    return v;
}

// Materialises `control` on `target` and compares component by component with `want`, skipping
// the voxels the reference calls ambiguous.
void CheckMaterialised(Volume& target, const ControlVolume& control, const ref::ControlFn& want,
                       test::Tolerance tol) {
    std::vector<std::string> names;
    for (int k = 0; k < control.components(); ++k) names.push_back("m" + std::to_string(k));
    Materialise(target, control, names);
    for (int k = 0; k < control.components(); ++k) {
        std::vector<float> got = target.Download(names[k]);
        std::vector<double> expected(got.size());
        std::size_t skipped = 0;
        ref::ForEachVoxel(target.geometry().size, glm::dmat4(target.IndexToWorld()),
                          [&](std::size_t at, glm::dvec3 p, glm::dvec3 uvw) {
                              bool amb = false;
                              expected[at] = want(p, uvw, &amb)[k];
                              if (amb) got[at] = float(expected[at]), ++skipped;
                          });
        INFO(control.Describe() << ", component " << k << ", " << skipped << " ambiguous voxels");
        CHECK(skipped < got.size() / 10 + 1);
        VOLART_CHECK_CLOSE(got, expected, tol);
    }
}

}  // namespace

TEST_CASE("stored control volumes are resampled at world points", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(9, 7, 5), glm::ivec3(23, 17, 12)}) {
        const VolumeGeometry cg = RandomGeometry(rng, size, 8.0f);
        const int components = 1 + int(rng() % 4);
        std::vector<std::pair<std::string, std::vector<float>>> channels;
        for (int k = 0; k < components; ++k)
            channels.push_back({"c" + std::to_string(k), RandomValues(rng, cg.VoxelCount())});
        const Volume source = Upload(cg, RandomTransform(rng), channels);
        Volume target(test::TestContext(), RandomGeometry(rng, {13, 11, 9}, 12.0f));
        target.set_transform(RandomTransform(rng));
        for (auto boundary : {ControlVolume::Boundary::kClamp, ControlVolume::Boundary::kZero}) {
            std::vector<std::string> names;
            std::vector<ref::PlacedGrid> grids;
            for (const auto& [name, values] : channels) {
                names.push_back(name);
                grids.push_back(Placed(source, values));
            }
            const bool zero = boundary == ControlVolume::Boundary::kZero;
            INFO("size " << size.x << "x" << size.y << "x" << size.z << ", zero outside " << zero);
            CheckMaterialised(
                target, ControlVolume::Stored(source, names, boundary),
                [&](glm::dvec3 p, glm::dvec3, bool* amb) {
                    glm::dvec4 v(0.0);
                    for (int k = 0; k < components; ++k)
                        v[k] = ref::StoredAt(grids[std::size_t(k)], p, zero, amb);
                    return v;
                },
                // Float world -> index maps of points ~10 units out: index errors ~1e-5 voxel.
                {1e-4, 0});
        }
    }
}

TEST_CASE("expression control volumes are evaluated where they are read", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> a(-2.0f, 2.0f);
    const std::vector<float> params{a(rng), a(rng)};
    const auto list = Expression::ParseList(
        {"s * sin(y) + u", "x * t - z", "v * w + clamp(x, -1, 1)", "smoothstep(-3, 3, x + y)"},
        {"s", "t"});
    for (int components = 1; components <= 4; ++components) {
        const std::vector<Expression> used(list.begin(), list.begin() + components);
        Volume target(test::TestContext(), RandomGeometry(rng, {11, 6, 7}, 10.0f));
        target.set_transform(RandomTransform(rng));
        const std::vector<double> pd(params.begin(), params.end());
        CheckMaterialised(target, ControlVolume::Expressions(test::TestContext(), used, params),
                          [&](glm::dvec3 p, glm::dvec3 uvw, bool*) {
                              glm::dvec4 v(0.0);
                              for (int k = 0; k < components; ++k)
                                  v[k] = used[std::size_t(k)].Evaluate(p, uvw, pd);
                              return v;
                          },
                          {2e-5, 2e-5});
    }
}

TEST_CASE("the expression reference flags points near jumps, not near kinks", "[kernel]") {
    // Its rule decides which voxels the filter tests compare: a jump missed would fail them at
    // random, a kink flagged could leave a whole slab uncompared.
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> off(-6e-5, 6e-5), far(3e-4, 1e-2), sign(-1.0, 1.0);
    const auto list = Expression::ParseList(
        {"fract(y / 3) * 2", "0.5 + (x < 1 ? 0.1 : 0.3)", "step(2, z) * 1e-3", "floor(x)",
         "max(abs(z), 1) ^ 0.5", "abs(x - 1) * 3", "max(y, 3) - 2 * min(y, 3)"});
    // Each expression's one jump or kink, along its axis.
    const std::vector<std::pair<int, double>> where{{1, 3.0}, {0, 1.0}, {2, 2.0}, {0, 1.0},
                                                    {2, 1.0}, {0, 1.0}, {1, 3.0}};
    for (std::size_t k = 0; k < list.size(); ++k) {
        const bool is_jump = k < 4;
        INFO(k << (is_jump ? " (a jump)" : " (a kink)"));
        for (int trial = 0; trial < 20; ++trial) {
            glm::dvec3 p(0.37, 0.61, -0.23);
            const auto [axis, at] = where[k];
            bool near = false, away = false;
            p[axis] = at + off(rng);
            ref::ExpressionAt(list[k], p, glm::dvec3(0.5), &near);
            p[axis] = at + (sign(rng) < 0 ? -1 : 1) * far(rng);
            ref::ExpressionAt(list[k], p, glm::dvec3(0.5), &away);
            CHECK(near == is_jump);
            CHECK(!away);
        }
    }
}

TEST_CASE("procedure control volumes match their formulas, every kind", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f), r(1.0f, 4.0f);
    using K = Procedure::Kind;
    for (int kind = 0; kind <= int(K::kTurbulence); ++kind) {
        Procedure p;
        p.kind = K(kind);
        p.center = {u(rng), u(rng), u(rng)};
        p.radius = r(rng);
        p.half_size = {r(rng), r(rng), r(rng)};
        p.major = r(rng);
        p.minor = 0.3f * r(rng);
        p.axis = {u(rng), u(rng), u(rng) + 7.0f};
        p.period = 0.5f * r(rng);
        p.value = u(rng);
        for (int i = 0; i < 5; ++i) p.blobs.push_back({u(rng), u(rng), u(rng), r(rng)});
        p.frequency = 0.2f * r(rng);
        p.offset = {u(rng), u(rng), u(rng)};
        p.octaves = 1 + int(rng() % 5);
        Volume target(test::TestContext(), RandomGeometry(rng, {14, 9, 10}, 12.0f));
        target.set_transform(RandomTransform(rng));
        INFO("procedure " << ProcedureKindName(p.kind));
        CheckMaterialised(
            target, ControlVolume::Procedures(test::TestContext(), {p}),
            [&](glm::dvec3 q, glm::dvec3, bool* amb) {
                return glm::dvec4(ref::ProcedureAt(p, q, amb), 0, 0, 0);
            },
            // World points of magnitude ~10 in float: about 1e-6 relative in position.
            {2e-4, 1e-5});
    }
    // Several procedures make a multi-variate control volume, one per component.
    Procedure sphere, gradient;
    gradient.kind = K::kGradient;
    gradient.axis = {1, 2, 2};
    Volume target(test::TestContext(), RandomGeometry(rng, {5, 6, 7}, 4.0f));
    CheckMaterialised(target,
                      ControlVolume::Procedures(test::TestContext(), {sphere, gradient, sphere}),
                      [&](glm::dvec3 q, glm::dvec3, bool* amb) {
                          const double s = ref::ProcedureAt(sphere, q, amb);
                          return glm::dvec4(s, ref::ProcedureAt(gradient, q, amb), s, 0);
                      },
                      {1e-5, 1e-5});
}

TEST_CASE("a control volume never yields NaN: NaN reads as 0", "[kernel]") {
    VolumeGeometry g;
    g.size = {4, 3, 2};
    std::vector<float> values(g.VoxelCount(), 0.5f);
    values[3] = std::numeric_limits<float>::quiet_NaN();
    Volume v = Upload(g, glm::mat4(1.0f), {{"c", values}});
    Materialise(v, ControlVolume::Stored(v, {"c"}), {"stored"});
    const auto stored = v.Download("stored");
    CHECK(stored[3] == 0.0f);
    CHECK(stored[2] == 0.5f);
    // Computed NaN: sqrt of a negative coordinate.
    Materialise(v, ControlVolume::Expressions(test::TestContext(), {Expression::Parse("sqrt(x)")}),
                {"computed"});
    const auto computed = v.Download("computed");
    const auto want_x = [&](std::size_t i) { return g.origin.x + float(i % 4) * g.spacing.x; };
    for (std::size_t i = 0; i < computed.size(); ++i) {
        INFO("voxel " << i << ", x " << want_x(i));
        CHECK(computed[i] == Approx(want_x(i) < 0 ? 0.0 : std::sqrt(want_x(i))).margin(1e-6));
    }
}

TEST_CASE("control volumes reject bad definitions", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {2, 2, 2};
    Volume v(ctx, g);
    v.AddChannel("geo");
    CHECK_THROWS_WITH(ControlVolume::Stored(v, {}), Contains("0 channels, want 1 to 4"));
    CHECK_THROWS_WITH(ControlVolume::Stored(v, {"geo", "geo", "geo", "geo", "geo"}),
                      Contains("5 channels"));
    CHECK_THROWS_WITH(ControlVolume::Stored(v, {"opacity"}), Contains("opacity"));
    CHECK_THROWS_WITH(ControlVolume::Expressions(ctx, {}), Contains("0 expressions"));
    CHECK_THROWS_WITH(ControlVolume::Expressions(ctx, {Expression::Parse("a * x", {"a"})}),
                      Contains("takes 1 parameter values (a), got 0"));
    CHECK_THROWS_WITH(ControlVolume::Expressions(ctx, {Expression::Parse("a * x", {"a"})},
                                                 {std::numeric_limits<float>::quiet_NaN()}),
                      Contains("'a' is not finite"));
    CHECK_THROWS_WITH(ControlVolume::Expressions(
                          ctx, {Expression::Parse("a", {"a"}), Expression::Parse("x")}, {1.0f}),
                      Contains("expression 2 has other parameters"));
    Procedure bad;
    bad.kind = Procedure::Kind::kChecker;
    bad.period = 0.0f;
    CHECK_THROWS_WITH(ControlVolume::Procedures(ctx, {bad}),
                      Contains("checker procedure: period must be finite and > 0"));
    Procedure ok;
    const auto control = ControlVolume::Procedures(ctx, {ok, ok});
    CHECK_THROWS_WITH(Materialise(v, control, {"a"}),
                      Contains("1 channels for a control volume of 2 components"));
    CHECK_FALSE(v.HasChannel("a"));
}
