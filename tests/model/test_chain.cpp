// FilterChain (chain.hpp): random chains of point-wise steps fused against the same steps run one
// by one as their filters (each checked against its C++ reference in test_filters.cpp and
// test_lookup.cpp), a chain against a plain loop, the memory and the kernels a fused chain takes,
// kernels split where the device's parameter space ends, and the errors.
#include <glm/gtc/matrix_transform.hpp>

#include "host/core/cl.hpp"
#include "tests/reference/control_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/chain.hpp"
#include "volart/cvg.hpp"
#include "volart/error.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

Context& ctx() { return test::TestContext(); }

// Fusion on or off for one scope (the test context is shared).
struct FuseFor {
    explicit FuseFor(bool fuse) : saved(ctx().fuse_filters()) { ctx().set_fuse_filters(fuse); }
    ~FuseFor() { ctx().set_fuse_filters(saved); }
    bool saved;
};

// A volume of `size` on a rotated, moved grid with random "geo" and "aux" in [-1, 1], some NaN.
Volume RandomVolume(std::mt19937& rng, glm::ivec3 size) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), s(0.5f, 1.5f);
    VolumeGeometry g;
    g.size = size;
    g.spacing = {s(rng), s(rng), s(rng)};
    g.origin = -0.5f * glm::vec3(size - 1) * g.spacing;
    Volume v(ctx(), g);
    v.set_transform(glm::rotate(glm::translate(glm::mat4(1.0f), {u(rng), u(rng), u(rng)}),
                                3.0f * u(rng), glm::vec3(u(rng), u(rng), 1.0f)));
    for (const char* name : {"geo", "aux"}) {
        std::vector<float> values(g.VoxelCount());
        for (auto& x : values) x = rng() % 50 == 0 ? NAN : u(rng);
        ctx().Write(v.AddChannel(name), values.data(), values.size() * sizeof(float));
    }
    return v;
}

// A copy of `v`'s grid and channels.
Volume CloneVolume(const Volume& v) {
    Volume c(ctx(), v.geometry());
    c.set_transform(v.transform());
    for (const auto& name : v.ChannelNames()) {
        const std::vector<float> values = v.Download(name);
        ctx().Write(c.AddChannel(name), values.data(), values.size() * sizeof(float));
    }
    return c;
}

// Equal channels, NaN where the other has NaN. Fused steps are the filters' arithmetic on the same
// floats: exact but for the compiler's freedom to contract a product and a sum across steps,
// within 1e-6 of values of order 1.
void CheckSameChannels(const Volume& got, const Volume& want) {
    REQUIRE(got.ChannelNames() == want.ChannelNames());
    for (const auto& name : want.ChannelNames()) {
        INFO("channel " << name);
        const std::vector<float> g = got.Download(name), w = want.Download(name);
        std::size_t bad = 0;
        for (std::size_t i = 0; i < w.size(); ++i) {
            const bool same = std::isnan(w[i])
                                  ? std::isnan(g[i])
                                  : std::abs(g[i] - w[i]) <= 1e-6f * (1 + std::abs(w[i]));
            if (!same && bad++ < 3)
                UNSCOPED_INFO("voxel " << i << ": " << g[i] << ", want " << w[i]);
        }
        CHECK(bad == 0);
    }
}

// A table over [-1.5, 1.5] with random points.
TransferFunction RandomTable(std::mt19937& rng) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<ColorPoint> color;
    std::vector<OpacityPoint> opacity;
    for (float x : {-1.5f, -0.4f, 0.3f, 1.5f}) {
        color.push_back({x, {unit(rng), unit(rng), unit(rng)}});
        opacity.push_back({x, unit(rng)});
    }
    return TransferFunction(color, opacity);
}

// Records a random chain once and replays it on any volume (the same controls and tables).
struct RandomChain {
    std::vector<std::function<void(FilterChain&, Volume&)>> steps;
    std::vector<std::string> temporary;
    std::string text;  // for the log
    void AddTo(FilterChain& chain, Volume& v) const {
        for (const auto& s : steps) s(chain, v);
        for (const auto& t : temporary) chain.Temporary(t);
    }
};

RandomChain MakeChain(std::mt19937& rng, const Volume& other,
                      const std::vector<std::unique_ptr<DeviceTransferFunction>>& tables) {
    RandomChain c;
    std::vector<std::string> have = {"geo", "aux"};  // channels written or there
    const auto pick = [&](const std::vector<std::string>& from) {
        return from[rng() % from.size()];
    };
    // A control of `arity`: an expression, a procedure, another volume's channel or own channels.
    const auto control =
        [&](int arity) -> std::pair<std::string, std::function<ChainControl(Volume&)>> {
        switch (rng() % 4) {
            case 0: {
                // From a few texts, so that the programs repeat (each new one is a compilation).
                const char* const texts[3] = {"0.7 * sin(x) + v", "cos(y * z) - u",
                                              "fract(x / 3) * w"};
                std::vector<Expression> e;
                for (int k = 0; k < arity; ++k) e.push_back(Expression::Parse(texts[rng() % 3]));
                const ControlVolume cv = ControlVolume::Expressions(ctx(), e);
                return {cv.Describe(), [cv](Volume&) { return ChainControl(cv); }};
            }
            case 1: {
                std::vector<Procedure> p(std::size_t(arity), Procedure{});
                for (auto& q : p) {
                    q.kind = Procedure::Kind::kNoise;
                    q.frequency = 0.4f;
                }
                const ControlVolume cv = ControlVolume::Procedures(ctx(), p);
                return {cv.Describe(), [cv](Volume&) { return ChainControl(cv); }};
            }
            case 2: {
                const ControlVolume cv = ControlVolume::Stored(
                    other, std::vector<std::string>(std::size_t(arity), "geo"));
                return {cv.Describe(), [cv](Volume&) { return ChainControl(cv); }};
            }
            default: {
                std::vector<std::string> own;
                for (int k = 0; k < arity; ++k) own.push_back(pick(have));
                // Half of them as a stored control volume of the volume itself, which the chain
                // reads as its own channels.
                const bool stored = rng() % 2 == 0 && own.size() == 1 && (own[0] == "geo");
                std::string d = "own (";
                for (const auto& o : own) d += o + " ";
                return {d + ")" + (stored ? " stored" : ""), [own, stored](Volume& v) {
                            return stored ? ChainControl(ControlVolume::Stored(v, own))
                                          : ChainControl::Own(own);
                        }};
            }
        }
    };
    const int count = 2 + int(rng() % 6);
    int temporaries = 0;
    for (int i = 0; i < count; ++i) {
        const auto target = [&] {
            // An existing channel, a new one, or a new temporary.
            const int r = int(rng() % 3);
            if (r == 0) return pick(have);
            const std::string name = (r == 1 ? "new" : "tmp") + std::to_string(i);
            if (r == 2) c.temporary.push_back(name), ++temporaries;
            return name;
        };
        switch (rng() % 4) {
            case 0: {
                const std::string ch = pick(have);
                auto [d, f] = control(1);
                c.text += "scale " + ch + " by " + d + "; ";
                c.steps.push_back(
                    [ch, f = f](FilterChain& chain, Volume& v) { chain.Scale(ch, f(v)); });
                break;
            }
            case 1: {
                auto [d, f] = control(1);
                std::vector<LookupTarget> targets;
                std::vector<std::string> names;
                for (int k = 0, n = 1 + int(rng() % 3); k < n; ++k) {
                    std::string t = target();
                    if (std::find(names.begin(), names.end(), t) != names.end()) continue;
                    names.push_back(t);
                    targets.push_back({t, LookupComponent(rng() % 4)});
                }
                const DeviceTransferFunction* table = tables[rng() % tables.size()].get();
                c.text += "lookup " + d + " into " + std::to_string(targets.size()) + "; ";
                c.steps.push_back([targets, table, f = f](FilterChain& chain, Volume& v) {
                    chain.Lookup(f(v), *table, targets);
                });
                for (const auto& t : names)
                    if (std::find(have.begin(), have.end(), t) == have.end()) have.push_back(t);
                break;
            }
            case 2: {
                const std::string source = pick(have);
                const DeviceTransferFunction* table = tables[rng() % tables.size()].get();
                c.text += "classify " + source + "; ";
                c.steps.push_back([source, table](FilterChain& chain, Volume&) {
                    chain.Classify(*table, source);
                });
                for (const char* t : {"opacity", "red", "green", "blue"})
                    if (std::find(have.begin(), have.end(), t) == have.end()) have.push_back(t);
                break;
            }
            default: {
                const int arity = 1 + int(rng() % 3);
                auto [d, f] = control(arity);
                std::vector<std::string> channels;
                while (int(channels.size()) < arity) {
                    std::string t = target();
                    if (std::find(channels.begin(), channels.end(), t) == channels.end())
                        channels.push_back(t);
                    else if (!c.temporary.empty() && c.temporary.back() == t)
                        c.temporary.pop_back();
                }
                c.text += "materialise " + d + "; ";
                c.steps.push_back([channels, f = f](FilterChain& chain, Volume& v) {
                    chain.Materialise(f(v), channels);
                });
                for (const auto& t : channels)
                    if (std::find(have.begin(), have.end(), t) == have.end()) have.push_back(t);
            }
        }
    }
    // Temporaries some step did not end up writing (a lookup's duplicate) are dropped.
    std::vector<std::string> written;
    for (const auto& t : c.temporary)
        if (std::find(have.begin(), have.end(), t) != have.end()) written.push_back(t);
    c.temporary = written;
    return c;
}

}  // namespace

TEST_CASE("a fused filter chain computes what its filters compute one by one", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::vector<std::unique_ptr<DeviceTransferFunction>> tables;
    for (int k = 0; k < 3; ++k)
        tables.push_back(std::make_unique<DeviceTransferFunction>(ctx(), RandomTable(rng)));
    const Volume other = RandomVolume(rng, {9, 7, 8});
    for (int trial = 0; trial < 12; ++trial) {
        const glm::ivec3 size(1 + int(rng() % 40), 1 + int(rng() % 9), 1 + int(rng() % 7));
        Volume fused = RandomVolume(rng, size);
        Volume alone = CloneVolume(fused);
        const RandomChain c = MakeChain(rng, other, tables);
        INFO("trial " << trial << ", size " << size.x << "x" << size.y << "x" << size.z << ": "
                      << c.text);
        {
            FilterChain chain(fused);
            c.AddTo(chain, fused);
            const TransferStats before = ctx().stats();
            const std::size_t steps = chain.size();
            chain.Run();
            // One kernel, or two where the arguments of 6 or 7 steps exceed the 1024 bytes of
            // parameters a device may have.
            const std::uint64_t launches = ctx().stats().kernel_launches - before.kernel_launches;
            CHECK(launches <= (steps <= 5 ? 1u : 2u));
            CHECK(ctx().stats().bytes_up == before.bytes_up);
            CHECK(chain.size() == 0);
        }
        {
            const FuseFor unfused(false);
            FilterChain chain(alone);
            c.AddTo(chain, alone);
            const TransferStats before = ctx().stats();
            const std::size_t steps = chain.size();
            chain.Run();
            CHECK(ctx().stats().kernel_launches - before.kernel_launches == steps);
        }
        for (const auto& t : c.temporary) CHECK_FALSE(fused.HasChannel(t));
        CheckSameChannels(fused, alone);
    }
}

TEST_CASE("a fused chain matches a plain loop and stores no temporary channel", "[kernel]") {
    // t = noise(p); t *= 0.5 + 0.5 * sin(x); opacity = table(t); opacity *= geo (own, NaN as 0).
    VOLART_SEEDED_RNG(rng);
    Volume v = RandomVolume(rng, {61, 23, 17});
    const std::vector<float> geo = v.Download("geo");
    // Control points on table nodes over [-1.2, 1.2], so that the table is exact.
    const float lo = -1.2f, step = 2.4f / float(DeviceTransferFunction::kTableSize - 1);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<ColorPoint> color;
    std::vector<OpacityPoint> opacity;
    for (int node : {0, 1000, 2048, 3000, 4095}) {
        color.push_back({lo + float(node) * step, {unit(rng), unit(rng), unit(rng)}});
        opacity.push_back({lo + float(node) * step, unit(rng)});
    }
    const TransferFunction tf(color, opacity);
    const DeviceTransferFunction table(ctx(), tf);
    Procedure noise;
    noise.kind = Procedure::Kind::kNoise;
    noise.frequency = 0.21f;
    const Expression wave = Expression::Parse("0.5 + 0.5 * sin(x)");

    FilterChain chain(v);
    chain.Materialise(ControlVolume::Procedures(ctx(), {noise}), {"t"})
        .Scale("t", ControlVolume::Expressions(ctx(), {wave}))
        .Lookup(ChainControl::Own({"t"}), table, {{"opacity", LookupComponent::kOpacity}})
        .Scale("opacity", ControlVolume::Stored(v, {"geo"}))
        .Temporary("t");
    ctx().Finish();
    ctx().reset_memory_peak();
    const std::uint64_t before = ctx().memory_in_use();
    chain.Run();
    ctx().Finish();
    // The one new channel, opacity, and nothing for t.
    CHECK(ctx().memory_peak() - before == v.voxel_count() * sizeof(float));
    CHECK_FALSE(v.HasChannel("t"));

    std::vector<double> want;
    std::vector<bool> ambiguous;
    ref::ForEachVoxel(v.geometry().size, glm::dmat4(v.IndexToWorld()),
                      [&](std::size_t i, glm::dvec3 p, glm::dvec3 uvw) {
                          bool amb = false;
                          const double t = ref::ProcedureAt(noise, p, &amb) * wave.Evaluate(p, uvw);
                          const double g = std::isnan(geo[i]) ? 0.0 : double(geo[i]);
                          want.push_back(double(tf.Evaluate(float(t)).w) * g);
                          ambiguous.push_back(amb);
                      });
    std::vector<float> got = v.Download("opacity");
    for (std::size_t i = 0; i < got.size(); ++i)
        if (ambiguous[i]) got[i] = float(want[i]);
    // Noise at float world points (about 2e-4) times the table's steepest slope (about 1 / 0.6).
    VOLART_CHECK_CLOSE(got, want, (test::Tolerance{1e-3, 0}));

    // Unfused, t is a channel until the chain ends.
    Volume w = RandomVolume(rng, {61, 23, 17});
    {
        const FuseFor unfused(false);
        FilterChain again(w);
        again.Materialise(ControlVolume::Procedures(ctx(), {noise}), {"t"})
            .Lookup(ChainControl::Own({"t"}), table, {{"opacity", LookupComponent::kOpacity}})
            .Temporary("t");
        ctx().Finish();
        ctx().reset_memory_peak();
        const std::uint64_t in_use = ctx().memory_in_use();
        again.Run();
        ctx().Finish();
        CHECK(ctx().memory_peak() - in_use == 2 * w.voxel_count() * sizeof(float));
        CHECK_FALSE(w.HasChannel("t"));
    }
}

TEST_CASE("a chain longer than the device's kernel parameters runs as several kernels",
          "[kernel]") {
    // Each expression control takes 120 bytes of parameters; the temporary crosses kernels.
    VOLART_SEEDED_RNG(rng);
    const std::size_t limit = ctx().impl().device.getInfo<CL_DEVICE_MAX_PARAMETER_SIZE>();
    const int steps = int(limit / 120) + 5;
    Volume fused = RandomVolume(rng, {33, 5, 4});
    Volume alone = CloneVolume(fused);
    std::vector<ControlVolume> factors;
    for (int i = 0; i < steps; ++i) {
        factors.push_back(ControlVolume::Expressions(
            ctx(), {Expression::Parse("1 + 0.01 * cos(x * " + std::to_string(i) + ")")}));
    }
    for (Volume* v : {&fused, &alone}) {
        const FuseFor fuse(v == &fused);
        FilterChain chain(*v);
        chain.Materialise(ChainControl::Own({"geo"}), {"t"}).Temporary("t");
        for (const auto& f : factors) chain.Scale("t", f);
        chain.Materialise(ChainControl::Own({"t"}), {"out"});
        const TransferStats before = ctx().stats();
        chain.Run();
        const std::uint64_t launches = ctx().stats().kernel_launches - before.kernel_launches;
        INFO(steps << " steps, " << limit << " bytes of parameters");
        if (v == &fused) CHECK(launches > 1);
        if (v == &fused) CHECK(launches < std::uint64_t(steps) / 2);
    }
    CheckSameChannels(fused, alone);
}

TEST_CASE("a CVG step leads a fused chain as MaterialiseCvg leads the filters", "[kernel]") {
    // Leaf a on the chain's grid (read voxel by voxel), leaf b on another (trilinear).
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const auto leaf = [&](const Volume& grid_of) {
        Volume v(ctx(), grid_of.geometry());
        v.set_transform(grid_of.transform());
        for (const char* c : {"geo", "opacity", "red", "green", "blue"}) {
            std::vector<float> values(v.voxel_count());
            for (auto& x : values) x = unit(rng);
            ctx().Write(v.AddChannel(c), values.data(), values.size() * sizeof(float));
        }
        return v;
    };
    for (const glm::ivec3 size : {glm::ivec3(37, 6, 5), glm::ivec3(1, 4, 3)}) {
        Volume fused = RandomVolume(rng, size);
        Volume alone = CloneVolume(fused);
        const Volume a = leaf(fused), b = leaf(RandomVolume(rng, {9, 8, 7}));
        for (const CvgOp op : {CvgOp::kUnion, CvgOp::kBlend}) {
            const CvgTree tree = CvgTree::Apply(op, CvgTree::Leaf(a, "a"), CvgTree::Leaf(b, "b"));
            const DeviceTransferFunction table(ctx(), RandomTable(rng));
            const auto wave = ControlVolume::Expressions(ctx(), {Expression::Parse("sin(x) + v")});
            for (Volume* v : {&fused, &alone}) {
                const FuseFor fuse(v == &fused);
                FilterChain chain(*v);
                chain.Cvg(tree)
                    .Scale("opacity", wave)
                    .Lookup(ChainControl::Own({"geo"}), table, {{"red", LookupComponent::kRed}})
                    .Scale("green", ChainControl::Own({"opacity"}));
                const TransferStats before = ctx().stats();
                chain.Run();
                CHECK(ctx().stats().kernel_launches - before.kernel_launches ==
                      (v == &fused ? 1u : 4u));
            }
            INFO("size " << size.x << "x" << size.y << "x" << size.z << ", " << tree.ToString());
            CheckSameChannels(fused, alone);
        }
    }
    Volume v = RandomVolume(rng, {4, 4, 4});
    const Volume a = leaf(v);
    FilterChain chain(v);
    chain.Scale("geo", ChainControl::Own({"aux"}));
    CHECK_THROWS_WITH(chain.Cvg(CvgTree::Leaf(a, "a")), Contains("the CVG step must be the first"));
    Volume w = leaf(v);
    FilterChain own(w);
    CHECK_THROWS_WITH(own.Cvg(CvgTree::Leaf(w, "w")), Contains("one of its leaves"));
}

TEST_CASE("filter chains reject what their steps cannot run", "[kernel][error]") {
    VOLART_SEEDED_RNG(rng);
    Volume v = RandomVolume(rng, {4, 4, 4});
    const auto one = ControlVolume::Expressions(ctx(), {Expression::Parse("x")});
    const auto three = ControlVolume::Expressions(ctx(), Expression::ParseList({"x", "y", "z"}));
    const DeviceTransferFunction table(ctx(), RandomTable(rng));
    {
        FilterChain chain(v);
        CHECK_THROWS_WITH(chain.Scale("geo", three),
                          Contains("step 1 (scale)") && Contains("3 components"));
        CHECK_THROWS_WITH(chain.Materialise(three, {"a"}), Contains("1 channels"));
        CHECK_THROWS_WITH(ChainControl::Own({}), Contains("want 1 to 4"));
        CHECK_THROWS_WITH(chain.Lookup(one, table, {{"a"}, {"a"}}), Contains("named twice"));
    }
    const auto fails = [&](const std::function<void(FilterChain&)>& build, const char* what) {
        for (const bool fuse : {true, false}) {
            const FuseFor scope(fuse);
            FilterChain chain(v);
            build(chain);
            const auto names = v.ChannelNames();
            CHECK_THROWS_WITH(chain.Run(), Contains(what));
            CHECK(v.ChannelNames() == names);  // nothing ran
        }
    };
    fails([&](FilterChain& c) { c.Scale("missing", one); },
          "step 1 (scale) reads channel 'missing', which the volume does not have");
    fails([&](FilterChain& c) { c.Scale("geo", one).Scale("aux", ChainControl::Own({"later"})); },
          "step 2 (scale) reads channel 'later'");
    fails(
        [&](FilterChain& c) {
            c.Lookup(ChainControl::Own({"t"}), table, {{"o"}})
                .Materialise(one, {"t"})
                .Temporary("t");
        },
        "is temporary and no earlier step writes");
    fails([&](FilterChain& c) { c.Scale("geo", one).Temporary("t"); },
          "no step writes temporary channel 't'");
    fails([&](FilterChain& c) { c.Materialise(one, {"aux"}).Temporary("aux"); },
          "temporary channel 'aux' is a channel of the volume already");
}
