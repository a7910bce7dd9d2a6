// The modelling filters f(X, C) -> X' (filters.hpp) on the device against plain loops
// (tests/reference/control_ref.hpp), each driven by every kind of control volume; a chain of them
// with no host transfer; and their errors.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/control_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/cvg.hpp"
#include "volart/error.hpp"
#include "volart/filters.hpp"
#include "volart/stroke.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

struct Fixture {
    Volume volume;
    std::vector<float> values;  // channel "geo"
};

// A volume with random "geo" in [0, 1] on a grid of random spacing, rotated and moved.
Fixture RandomVolume(std::mt19937& rng, glm::ivec3 size) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), s(0.5f, 1.5f), t(-2.0f, 2.0f);
    VolumeGeometry g;
    g.size = size;
    g.spacing = {s(rng), s(rng), s(rng)};
    g.origin = -0.5f * glm::vec3(size - 1) * g.spacing;
    Fixture f{Volume(test::TestContext(), g), std::vector<float>(g.VoxelCount())};
    for (auto& v : f.values) v = unit(rng);
    f.volume.set_transform(glm::rotate(glm::translate(glm::mat4(1.0f), {t(rng), t(rng), t(rng)}),
                                       glm::radians(360.0f * unit(rng)),
                                       glm::vec3(unit(rng), unit(rng), 1.0f)));
    test::TestContext().Write(f.volume.AddChannel("geo"), f.values.data(),
                              f.values.size() * sizeof(float));
    return f;
}

// The context's filter lanes for one scope (the test context is shared).
struct LanesFor {
    explicit LanesFor(int lanes) : saved(test::TestContext().filter_lanes()) {
        test::TestContext().set_filter_lanes(lanes);
    }
    ~LanesFor() { test::TestContext().set_filter_lanes(saved); }
    int saved;
};

ref::PlacedGrid Placed(const Fixture& f) {
    return {f.values, f.volume.geometry().size, glm::dmat4(f.volume.IndexToWorld())};
}

// Compares, treating the reference's ambiguous voxels as agreeing.
void CheckClose(std::vector<float> got, const std::vector<double>& want,
                const std::vector<bool>& ambiguous, test::Tolerance tol) {
    std::size_t skipped = 0;
    for (std::size_t i = 0; i < got.size(); ++i)
        if (ambiguous[i]) got[i] = float(want[i]), ++skipped;
    INFO(skipped << " ambiguous voxels");
    CHECK(skipped <= got.size() / 10 + 1);  // a grid of one voxel may have that one ambiguous
    VOLART_CHECK_CLOSE(got, want, tol);
}

// Three drivers of each arity: an expression, a procedure list and a stored volume (channels of
// another random grid), with their references.
struct Driver {
    std::string name;
    ControlVolume control;
    ref::ControlFn want;
};

std::vector<Driver> Drivers(std::mt19937& rng, int components, const Fixture& other) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const std::vector<std::string> texts = {"0.7 * sin(y / 2) + u", "0.5 * cos(x) * v",
                                            "fract(z / 3) - w"};
    const std::vector<Expression> exprs =
        Expression::ParseList(std::vector<std::string>(texts.begin(), texts.begin() + components));
    std::vector<Procedure> procs;
    for (int k = 0; k < components; ++k) {
        Procedure p;
        p.kind = k == 1 ? Procedure::Kind::kNoise : Procedure::Kind::kGradient;
        p.axis = {u(rng), u(rng), 1.0f};
        p.frequency = 0.3f;
        procs.push_back(p);
    }
    std::vector<std::string> channels(std::size_t(components), "geo");
    const ref::PlacedGrid grid = Placed(other);
    std::vector<Driver> out;
    out.push_back({"expression", ControlVolume::Expressions(test::TestContext(), exprs),
                   [exprs](glm::dvec3 p, glm::dvec3 uvw, bool* amb) {
                       glm::dvec4 v(0.0);
                       for (std::size_t k = 0; k < exprs.size(); ++k)
                           v[int(k)] = ref::ExpressionAt(exprs[k], p, uvw, amb);
                       return v;
                   }});
    out.push_back({"procedure", ControlVolume::Procedures(test::TestContext(), procs),
                   [procs](glm::dvec3 p, glm::dvec3, bool* amb) {
                       glm::dvec4 v(0.0);
                       for (std::size_t k = 0; k < procs.size(); ++k)
                           v[int(k)] = ref::ProcedureAt(procs[k], p, amb);
                       return v;
                   }});
    out.push_back({"stored", ControlVolume::Stored(other.volume, channels),
                   [grid, components](glm::dvec3 p, glm::dvec3, bool* amb) {
                       glm::dvec4 v(0.0);
                       const double s = ref::StoredAt(grid, p, false, amb);
                       for (int k = 0; k < components; ++k) v[k] = s;
                       return v;
                   }});
    return out;
}

}  // namespace

TEST_CASE("f_scale multiplies by any kind of control volume", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(17, 9, 6), glm::ivec3(32, 24, 20)}) {
        const Fixture other = RandomVolume(rng, {7, 8, 9});
        for (const Driver& d : Drivers(rng, 1, other)) {
            Fixture f = RandomVolume(rng, size);
            std::vector<bool> ambiguous;
            const auto want = ref::Scale(Placed(f), d.want, &ambiguous);
            Scale(f.volume, "geo", d.control);
            INFO(d.name << " control, size " << size.x << "x" << size.y << "x" << size.z);
            CheckClose(f.volume.Download("geo"), want, ambiguous, {1e-4, 1e-5});
        }
    }
    // On the same grid a stored control volume is read voxel by voxel: exact.
    Fixture f = RandomVolume(rng, {10, 5, 3});
    Volume& v = f.volume;
    Materialise(v, ControlVolume::Expressions(test::TestContext(), {Expression::Parse("x * y")}),
                {"factor"});
    const auto factor = v.Download("factor");
    Scale(v, "geo", ControlVolume::Stored(v, {"factor"}));
    std::vector<double> want(f.values.size());
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = double(f.values[i] * factor[i]);
    VOLART_CHECK_CLOSE(v.Download("geo"), want, (test::Tolerance{0, 0}));
}

TEST_CASE("f_distort resamples at points moved by any kind of control volume", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(15, 11, 7), glm::ivec3(30, 20, 25)}) {
        const Fixture other = RandomVolume(rng, {6, 5, 9});
        for (const Driver& d : Drivers(rng, 3, other)) {
            for (auto boundary :
                 {ControlVolume::Boundary::kClamp, ControlVolume::Boundary::kZero}) {
                const bool zero = boundary == ControlVolume::Boundary::kZero;
                Fixture f = RandomVolume(rng, size);
                std::vector<bool> ambiguous;
                const auto want = ref::Distort(Placed(f), d.want, zero, &ambiguous);
                Distort(f.volume, "geo", d.control, boundary, "moved");
                INFO(d.name << " control, zero outside " << zero << ", size " << size.x << "x"
                            << size.y << "x" << size.z);
                CheckClose(f.volume.Download("moved"), want, ambiguous, {2e-4, 0});
                // The source channel is left alone when the output is another one.
                VOLART_CHECK_CLOSE(f.volume.Download("geo"), f.values, (test::Tolerance{0, 0}));
            }
        }
    }
    // A zero offset is the identity; in place is the default.
    Fixture f = RandomVolume(rng, {9, 8, 7});
    Distort(
        f.volume, "geo",
        ControlVolume::Expressions(test::TestContext(), Expression::ParseList({"0", "0", "0"})));
    // World -> index of a rotated grid in float: about 1e-6 voxel, times slopes up to 1.
    VOLART_CHECK_CLOSE(f.volume.Download("geo"), f.values, (test::Tolerance{2e-5, 0}));

    // Into an existing output channel (written directly) and into a channel the control volume
    // reads (through a new buffer): the values of a distortion into a new channel.
    Fixture g = RandomVolume(rng, {12, 10, 9});
    Materialise(g.volume,
                ControlVolume::Expressions(test::TestContext(),
                                           Expression::ParseList({"sin(y)", "cos(z)", "0.5"})),
                {"dx", "dy", "dz"});
    const auto offsets = ControlVolume::Stored(g.volume, {"dx", "dy", "dz"});
    const auto clamp = ControlVolume::Boundary::kClamp;
    Distort(g.volume, "geo", offsets, clamp, "fresh");
    const std::vector<float> want = g.volume.Download("fresh");
    Distort(g.volume, "geo", offsets, clamp, "fresh");
    VOLART_CHECK_CLOSE(g.volume.Download("fresh"), want, (test::Tolerance{0, 0}));
    Distort(g.volume, "geo", offsets, clamp, "dx");
    VOLART_CHECK_CLOSE(g.volume.Download("dx"), want, (test::Tolerance{0, 0}));
}

TEST_CASE("f_lookup defines channels from a lookup of any source", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    // Control points on table nodes over [-1.2, 1.2] (noise's range), so the table is exact.
    const float lo = -1.2f, step = 2.4f / float(DeviceTransferFunction::kTableSize - 1);
    std::vector<ColorPoint> color;
    std::vector<OpacityPoint> opacity;
    for (int node : {0, 700, 1500, 2048, 2900, 4095}) {
        color.push_back({lo + float(node) * step, {unit(rng), unit(rng), unit(rng)}});
        opacity.push_back({lo + float(node) * step, unit(rng)});
    }
    const TransferFunction tf(color, opacity);
    const DeviceTransferFunction table(test::TestContext(), tf);
    Procedure noise;
    noise.kind = Procedure::Kind::kNoise;
    noise.frequency = 0.37f;
    Fixture f = RandomVolume(rng, {19, 13, 8});
    using C = LookupComponent;
    Lookup(f.volume, ControlVolume::Procedures(test::TestContext(), {noise}), table,
           {{"red", C::kRed}, {"green", C::kGreen}, {"blue", C::kBlue}, {"alpha", C::kOpacity}});
    std::vector<double> want[4];
    std::vector<bool> ambiguous;
    ref::ForEachVoxel(f.volume.geometry().size, glm::dmat4(f.volume.IndexToWorld()),
                      [&](std::size_t, glm::dvec3 p, glm::dvec3) {
                          bool amb = false;
                          const glm::vec4 c = tf.Evaluate(float(ref::ProcedureAt(noise, p, &amb)));
                          for (int k = 0; k < 4; ++k) want[k].push_back(c[k]);
                          ambiguous.push_back(amb);
                      });
    const char* names[4] = {"red", "green", "blue", "alpha"};
    for (int k = 0; k < 4; ++k) {
        INFO("channel " << names[k]);
        // Noise within 2e-4 (world points in float) times the steepest slope (~1 / 0.1).
        CheckClose(f.volume.Download(names[k]), want[k], ambiguous, {3e-3, 0});
    }
    // Fig 4(c): red from one table, green from another, each a single component.
    Lookup(f.volume, ControlVolume::Stored(f.volume, {"geo"}), table, {{"green", C::kOpacity}});
    std::vector<double> alpha;
    for (float v : f.values) alpha.push_back(tf.Evaluate(v).w);
    VOLART_CHECK_CLOSE(f.volume.Download("green"), alpha, (test::Tolerance{1e-5, 0}));
}

TEST_CASE("filters give the reference's values at 1, 4, 8 and 16 lanes, on axis-aligned grids too",
          "[kernel]") {
    // Rows of 37 voxels: full pieces of the lanes and a short one. On an axis-aligned grid the
    // parts of an expression in y, z, v and w are computed once a row (Emit's shared nodes), so
    // the expressions mix shared and per-lane parts in every kind of node, noise and fbm
    // included; bias makes the program fall back to one lane.
    VOLART_SEEDED_RNG(rng);
    const std::vector<std::string> texts = {
        "0.7 * sin(y / 2) * cos(x / 3) + (v < 0.5 ? w : u) + mix(y, z, 0.3) / 7",
        "fbm(y / 4, z / 4, 1, 3) + noise(x / 3, y / 3, z / 5) * smoothstep(0, 1, w)",
        "max(abs(z), 1) ^ 0.5 + bias(0.3, v) - fract(y / 3) * mod(x, 2)"};
    const std::vector<Expression> exprs = Expression::ParseList(texts);
    for (const bool aligned : {true, false}) {
        for (const int lanes : {1, 4, 8, 16}) {
            const LanesFor scope(lanes);
            Fixture f = RandomVolume(rng, {37, 6, 5});
            if (aligned) f.volume.set_transform(glm::translate(glm::mat4(1.0f), {0.5f, -1, 2}));
            const Fixture other = RandomVolume(rng, {8, 7, 9});
            INFO((aligned ? "axis-aligned" : "rotated") << " grid, " << lanes << " lanes");
            std::vector<Driver> drivers = Drivers(rng, 1, other);
            for (std::size_t k = 0; k < exprs.size(); ++k) {
                drivers.push_back({"expression " + texts[k],
                                   ControlVolume::Expressions(test::TestContext(), {exprs[k]}),
                                   [&, k](glm::dvec3 p, glm::dvec3 uvw, bool* a) {
                                       return glm::dvec4(ref::ExpressionAt(exprs[k], p, uvw, a), 0,
                                                         0, 0);
                                   }});
            }
            for (const Driver& d : drivers) {
                INFO(d.name);
                test::TestContext().Write(f.volume.channel("geo"), f.values.data(),
                                          f.values.size() * sizeof(float));
                std::vector<bool> ambiguous;
                const auto want = ref::Scale(Placed(f), d.want, &ambiguous);
                Scale(f.volume, "geo", d.control);
                CheckClose(f.volume.Download("geo"), want, ambiguous, {2e-4, 1e-5});
            }
            // Three components at once, as distort offsets (small, so that most points stay
            // inside): the components' functions side by side in one program.
            test::TestContext().Write(f.volume.channel("geo"), f.values.data(),
                                      f.values.size() * sizeof(float));
            const auto offsets = ControlVolume::Expressions(
                test::TestContext(),
                Expression::ParseList({"0.3 * sin(y)", "0.2 * cos(x + z)", "0.25 * fract(w * 3)"}));
            const auto offsets_ref = [&](glm::dvec3 p, glm::dvec3 uvw, bool*) {
                return glm::dvec4(0.3 * std::sin(p.y), 0.2 * std::cos(p.x + p.z),
                                  0.25 * (uvw.z * 3 - std::floor(uvw.z * 3)), 0);
            };
            std::vector<bool> ambiguous;
            const auto want = ref::Distort(Placed(f), offsets_ref, false, &ambiguous);
            Distort(f.volume, "geo", offsets, ControlVolume::Boundary::kClamp, "moved");
            CheckClose(f.volume.Download("moved"), want, ambiguous, {2e-4, 0});
        }
    }
}

TEST_CASE(
    "trilinear reads of cells that follow one another along a row give the reference's values",
    "[kernel]") {
    // On an axis-aligned grid, an offset that is constant along each row moves a row of voxels
    // onto cells that follow one another along x: lanes_trilinear reads them as rows of floats
    // (f_distort here; a stored control volume on a grid of the same spacing, shifted, below).
    // Offsets a few voxels either way put some rows' ends past the grid's first or last x, where
    // the lanes' cells repeat the edge and the reads are gathers again.
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> shift(-3.0f, 3.0f), unit(0.0f, 1.0f);
    for (const int lanes : {4, 8, 16}) {
        const LanesFor scope(lanes);
        for (const glm::ivec3 size : {glm::ivec3(37, 6, 5), glm::ivec3(32, 3, 2)}) {
            Fixture f = RandomVolume(rng, size);
            f.volume.set_transform(glm::translate(glm::mat4(1.0f), {0.5f, -1, 2}));
            const float a = shift(rng), sx = f.volume.geometry().spacing.x;
            INFO(lanes << " lanes, size " << size.x << "x" << size.y << "x" << size.z
                       << ", x offset " << a << " voxels");
            const auto offsets = ControlVolume::Expressions(
                test::TestContext(),
                Expression::ParseList({"a + 0.5 * sin(y)", "0.4 * cos(z)", "0.3"}, {"a"}),
                {a * sx});
            const auto offsets_ref = [&](glm::dvec3 p, glm::dvec3, bool*) {
                return glm::dvec4(double(a * sx) + 0.5 * std::sin(p.y), 0.4 * std::cos(p.z), 0.3,
                                  0);
            };
            for (auto boundary :
                 {ControlVolume::Boundary::kClamp, ControlVolume::Boundary::kZero}) {
                const bool zero = boundary == ControlVolume::Boundary::kZero;
                std::vector<bool> ambiguous;
                const auto want = ref::Distort(Placed(f), offsets_ref, zero, &ambiguous);
                Distort(f.volume, "geo", offsets, boundary, "moved");
                INFO("zero outside " << zero);
                CheckClose(f.volume.Download("moved"), want, ambiguous, {2e-4, 0});
            }

            // A stored control volume on a grid of the same spacing, moved by a fraction of a
            // voxel and a few voxels along x.
            VolumeGeometry cg = f.volume.geometry();
            cg.size = {size.x + 5, size.y + 2, size.z + 1};
            cg.origin = -0.5f * glm::vec3(cg.size - 1) * cg.spacing;
            Fixture c{Volume(test::TestContext(), cg), std::vector<float>(cg.VoxelCount())};
            for (float& v : c.values) v = unit(rng);
            test::TestContext().Write(c.volume.AddChannel("geo"), c.values.data(),
                                      c.values.size() * sizeof(float));
            c.volume.set_transform(glm::translate(
                glm::mat4(1.0f),
                glm::vec3(0.5f, -1, 2) + glm::vec3(a, unit(rng), unit(rng)) * cg.spacing));
            const ref::PlacedGrid grid = Placed(c);
            test::TestContext().Write(f.volume.channel("geo"), f.values.data(),
                                      f.values.size() * sizeof(float));
            std::vector<bool> ambiguous;
            const auto want = ref::Scale(
                Placed(f),
                [&](glm::dvec3 p, glm::dvec3, bool* amb) {
                    return glm::dvec4(ref::StoredAt(grid, p, false, amb), 0, 0, 0);
                },
                &ambiguous);
            Scale(f.volume, "geo", ControlVolume::Stored(c.volume, {"geo"}));
            CheckClose(f.volume.Download("geo"), want, ambiguous, {2e-4, 1e-5});
        }
    }
}

TEST_CASE("filter lanes are 1, 4, 8 or 16", "[error]") {
    const int lanes = test::TestContext().filter_lanes();
    CHECK((lanes == 1 || lanes == 4 || lanes == 8 || lanes == 16));
    for (const int bad : {0, 2, 12, 32})
        CHECK_THROWS_WITH(
            test::TestContext().set_filter_lanes(bad),
            Contains("filter lanes: " + std::to_string(bad) + ", want 1, 4, 8 or 16"));
    CHECK(test::TestContext().filter_lanes() == lanes);
}

TEST_CASE("a chain of filters runs with no host transfer", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    Fixture f = RandomVolume(rng, {24, 20, 16});
    // Control volumes are made (and their parameters uploaded) before the chain.
    const auto wave = ControlVolume::Expressions(
        ctx, Expression::ParseList({"a * sin(y)", "0", "0"}, {"a"}), {0.5f});
    Procedure ball;
    ball.radius = 6.0f;
    const auto sphere = ControlVolume::Procedures(ctx, {ball});
    const DeviceTransferFunction table(
        ctx, TransferFunction({{0, {1, 0, 0}}, {1, {0, 0, 1}}}, {{0, 0}, {1, 1}}));
    const TransferStats before = ctx.stats();
    Distort(f.volume, "geo", wave);
    Scale(f.volume, "geo", sphere);
    Materialise(f.volume, sphere, {"ball"});
    Scale(f.volume, "geo", ControlVolume::Stored(f.volume, {"ball"}));
    Classify(f.volume, table);
    Lookup(f.volume, ControlVolume::Stored(f.volume, {"opacity"}), table,
           {{"red", LookupComponent::kRed}});
    ctx.Finish();
    const TransferStats after = ctx.stats();
    CHECK(after.uploads == before.uploads);
    CHECK(after.downloads == before.downloads);
    CHECK(after.bytes_up == before.bytes_up);
    CHECK(after.bytes_down == before.bytes_down);
    CHECK(after.kernel_launches - before.kernel_launches == 6);

    // Strokes and CVG continue the chain: nothing comes back, and CVG uploads only its leaf
    // table (transforms and sizes, 16 bytes a number), not voxels.
    StrokeSettings strokes;
    strokes.radius = 1.5f;
    strokes.spacing = 3.0f;
    strokes.density_control = ControlVolume::Stored(f.volume, {"ball"});
    Stroke(f.volume, "geo", strokes);
    Classify(f.volume, table);
    const CvgTree term = CvgTree::Apply(CvgOp::kDifference, CvgTree::Leaf(f.volume, "f"),
                                        CvgTree::Leaf(f.volume, "f"));
    const Volume carved = MaterialiseCvg(ctx, term, term.DefaultGrid());
    ctx.Finish();
    const TransferStats end = ctx.stats();
    CHECK(end.downloads == after.downloads);
    CHECK(end.bytes_down == after.bytes_down);
    CHECK(end.bytes_up - after.bytes_up < 1024);
    CHECK(carved.HasChannel("opacity"));
}

TEST_CASE("filters reject wrong arities and missing channels", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {3, 3, 3};
    Volume v(ctx, g);
    v.AddChannel("geo");
    const auto three = ControlVolume::Expressions(ctx, Expression::ParseList({"x", "y", "z"}));
    const auto one = ControlVolume::Expressions(ctx, {Expression::Parse("x")});
    CHECK_THROWS_WITH(Scale(v, "geo", three),
                      Contains("scale: the control volume (expression [x, y, z]) has 3 "
                               "components, scale needs 1"));
    CHECK_THROWS_WITH(Distort(v, "geo", one), Contains("has 1 component, distort needs 3"));
    CHECK_THROWS_WITH(Scale(v, "opacity", one), Contains("opacity") && Contains("geo"));
    CHECK_THROWS_WITH(Distort(v, "density", three), Contains("density"));
    const DeviceTransferFunction table(
        ctx, TransferFunction({{0, {1, 0, 0}}, {1, {0, 0, 1}}}, {{0, 0}, {1, 1}}));
    CHECK_THROWS_WITH(Lookup(v, three, table, {{"red", LookupComponent::kRed}}),
                      Contains("lookup needs 1"));
    CHECK_THROWS_WITH(Lookup(v, one, table, {}), Contains("0 target channels"));
    CHECK_THROWS_WITH(
        Lookup(v, one, table, {{"red", LookupComponent::kRed}, {"red", LookupComponent::kBlue}}),
        Contains("channel 'red' is named twice"));
    CHECK_FALSE(v.HasChannel("red"));
}
