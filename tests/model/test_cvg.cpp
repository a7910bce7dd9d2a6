// Constructive volume geometry: the materialised term against the CPU reference
// (tests/reference/cvg_ref.hpp) on random leaves, the CVG identities, the deferred ray caster
// against the materialised composite, and the errors.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/cvg_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/cvg.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

constexpr const char* kChannels[] = {"geo", "opacity", "red", "green", "blue"};

// A random object: random voxels in every channel (opacity and colour in [0, 1], geo in
// [-50, 50]), on a grid of `size` with random spacing, centred on the origin, then rotated about a
// random axis and moved by up to 2 world units.
struct RandomLeaf {
    ref::CvgLeafData data;
    Volume volume;

    RandomLeaf(Context& ctx, glm::ivec3 size, std::mt19937& rng)
        : volume(ctx, Geometry(size, rng)) {
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        const std::size_t n = volume.voxel_count();
        for (auto* c : {&data.opacity, &data.red, &data.green, &data.blue}) {
            for (std::size_t i = 0; i < n; ++i) c->push_back(u(rng));
        }
        for (std::size_t i = 0; i < n; ++i) data.geo.push_back(100.0f * u(rng) - 50.0f);
        const glm::vec3 axis = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + 0.1f);
        const glm::vec3 shift = 4.0f * glm::vec3(u(rng), u(rng), u(rng)) - 2.0f;
        volume.set_transform(
            glm::rotate(glm::translate(glm::mat4(1.0f), shift), 6.28f * u(rng), axis));
        Upload(ctx);
    }

    static VolumeGeometry Geometry(glm::ivec3 size, std::mt19937& rng) {
        std::uniform_real_distribution<float> u(0.6f, 1.4f);
        VolumeGeometry g;
        g.size = size;
        g.spacing = {u(rng), u(rng), u(rng)};
        g.origin = -0.5f * g.spacing * glm::vec3(size - 1);
        return g;
    }

    void Upload(Context& ctx) {
        const std::vector<float>* values[] = {&data.geo, &data.opacity, &data.red, &data.green,
                                              &data.blue};
        for (int c = 0; c < 5; ++c) {
            ctx.Write(volume.AddChannel(kChannels[c]), values[c]->data(),
                      values[c]->size() * sizeof(float));
        }
        data.size = volume.geometry().size;
        data.world_to_index = glm::inverse(glm::dmat4(volume.IndexToWorld()));
    }
};

// The term's five fields at every voxel centre of `grid`, from the reference; ambiguous voxels
// (see cvg_ref.hpp) are NaN in every field, and counted.
std::vector<std::vector<double>> Reference(const ref::CvgTerm& term, const VolumeGeometry& grid,
                                           std::size_t* ambiguous) {
    std::vector<std::vector<double>> out(5);
    const glm::dmat4 i2w(grid.IndexToSpace());
    *ambiguous = 0;
    for (int z = 0; z < grid.size.z; ++z)
        for (int y = 0; y < grid.size.y; ++y)
            for (int x = 0; x < grid.size.x; ++x) {
                const ref::CvgValue v = term(glm::dvec3(i2w * glm::dvec4(x, y, z, 1.0)));
                const double fields[] = {v.geo, v.opacity, v.rgb.r, v.rgb.g, v.rgb.b};
                for (int c = 0; c < 5; ++c) out[c].push_back(v.ambiguous ? NAN : fields[c]);
                *ambiguous += v.ambiguous;
            }
    return out;
}

// Checks a materialised term against the reference, leaving out the ambiguous voxels (which must
// be rare). A float transform puts a sample up to ~1e-5 voxel off: 1e-5 of a value for opacity
// and colour (at most 1 apart from voxel to voxel), but geo's random values change by up to 100
// from one voxel to the next, so there up to 1e-3 (seed 531802781: 3.3e-4 at one voxel of
// 151951, over the 2e-4 that opacity and colour keep).
void CheckAgainstReference(const Volume& got, const ref::CvgTerm& term) {
    std::size_t ambiguous = 0;
    const auto want = Reference(term, got.geometry(), &ambiguous);
    INFO(ambiguous << " of " << got.voxel_count() << " voxels are ambiguous");
    CHECK(ambiguous <= got.voxel_count() / 100);
    for (int c = 0; c < 5; ++c) {
        std::vector<float> g = got.Download(kChannels[c]);
        for (std::size_t i = 0; i < g.size(); ++i)
            if (std::isnan(want[c][i])) g[i] = NAN;
        INFO("channel " << kChannels[c]);
        const double within = kChannels[c] == std::string("geo") ? 2e-3 : 2e-4;
        VOLART_CHECK_CLOSE(g, want[c], (test::Tolerance{within, 1e-4}));
    }
}

// Every field of two volumes on the same grid is bitwise equal (or just `channels`).
void CheckSameFields(const Volume& a, const Volume& b,
                     std::vector<std::string> channels = {"geo", "opacity", "red", "green",
                                                          "blue"}) {
    for (const auto& c : channels) {
        INFO("channel " << c);
        VOLART_CHECK_CLOSE(a.Download(c), b.Download(c), test::Tolerance{});
    }
}

// A grid over `bounds` with anisotropic spacing and rotated axes (odd sizes by default).
VolumeGeometry TiltedGrid(const Bounds& bounds, glm::ivec3 size = {17, 14, 11}) {
    VolumeGeometry g;
    g.size = size;
    g.axes = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(1.0f, 2.0f, 0.5f)));
    g.spacing = glm::vec3(bounds.Extent()) / glm::vec3(g.size);
    g.origin = bounds.Center() - g.axes * (0.5f * g.spacing * glm::vec3(g.size - 1));
    return g;
}

}  // namespace

TEST_CASE("materialised CVG terms match the CPU reference on random objects", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    RandomLeaf a(ctx, {9, 7, 11}, rng), b(ctx, {6, 13, 5}, rng), one(ctx, {1, 1, 1}, rng);
    // The 1x1x1 object is a cube of one voxel: make it large enough to meet the others.
    one.volume.set_transform(glm::scale(one.volume.transform(), glm::vec3(6.0f)));
    one.Upload(ctx);
    for (CvgOp op : {CvgOp::kUnion, CvgOp::kIntersection, CvgOp::kDifference, CvgOp::kBlend}) {
        const CvgTree tree =
            CvgTree::Apply(op, CvgTree::Leaf(a.volume, "A"),
                           CvgTree::Apply(CvgOp::kUnion, CvgTree::Leaf(b.volume, "B"),
                                          CvgTree::Leaf(one.volume, "one")));
        const ref::CvgTerm term = ref::CvgApply(
            op, ref::CvgLeaf(a.data),
            ref::CvgApply(CvgOp::kUnion, ref::CvgLeaf(b.data), ref::CvgLeaf(one.data)));
        INFO("term " << tree.ToString());
        CheckAgainstReference(MaterialiseCvg(ctx, tree, tree.DefaultGrid()), term);
        CheckAgainstReference(MaterialiseCvg(ctx, tree, TiltedGrid(tree.WorldBounds())), term);
        if (op == CvgOp::kUnion) {  // one larger case
            CheckAgainstReference(
                MaterialiseCvg(ctx, tree, TiltedGrid(tree.WorldBounds(), {61, 53, 47})), term);
        }
        // Without the one-voxel leaf, whose grid has no pairs along x, the kernel runs in the
        // context's lanes (rows of 37: whole pieces of 4, 8 and 16 lanes and a short one).
        const CvgTree pair =
            CvgTree::Apply(op, CvgTree::Leaf(a.volume, "A"), CvgTree::Leaf(b.volume, "B"));
        const ref::CvgTerm pair_term =
            ref::CvgApply(op, ref::CvgLeaf(a.data), ref::CvgLeaf(b.data));
        CheckAgainstReference(MaterialiseCvg(ctx, pair, TiltedGrid(pair.WorldBounds(), {37, 9, 8})),
                              pair_term);
    }
}

TEST_CASE("a three-level term matches the reference and prints as built", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    RandomLeaf a(ctx, {8, 8, 8}, rng), b(ctx, {7, 9, 5}, rng), c(ctx, {11, 6, 7}, rng),
        d(ctx, {5, 5, 13}, rng), e(ctx, {3, 4, 5}, rng);
    using ref::CvgApply, ref::CvgLeaf;
    const CvgTree tree =
        CvgTree::Apply(CvgOp::kDifference,
                       CvgTree::Apply(CvgOp::kIntersection,
                                      CvgTree::Apply(CvgOp::kUnion, CvgTree::Leaf(a.volume, "A"),
                                                     CvgTree::Leaf(b.volume, "B")),
                                      CvgTree::Apply(CvgOp::kBlend, CvgTree::Leaf(c.volume, "C"),
                                                     CvgTree::Leaf(d.volume, "D"))),
                       CvgTree::Leaf(e.volume, "E"));
    CHECK(tree.ToString() == "(((A | B) & (C + D)) - E)");
    CHECK(tree.leaf_count() == 5);
    const ref::CvgTerm term = CvgApply(
        CvgOp::kDifference,
        CvgApply(CvgOp::kIntersection, CvgApply(CvgOp::kUnion, CvgLeaf(a.data), CvgLeaf(b.data)),
                 CvgApply(CvgOp::kBlend, CvgLeaf(c.data), CvgLeaf(d.data))),
        CvgLeaf(e.data));
    CheckAgainstReference(MaterialiseCvg(ctx, tree, tree.DefaultGrid()), term);
}

TEST_CASE("CVG identities hold exactly", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    RandomLeaf a(ctx, {9, 8, 7}, rng), b(ctx, {7, 10, 6}, rng), empty(ctx, {12, 5, 9}, rng);
    // An empty object: opacity 0 everywhere, its other fields random.
    std::fill(empty.data.opacity.begin(), empty.data.opacity.end(), 0.0f);
    empty.Upload(ctx);
    const CvgTree la = CvgTree::Leaf(a.volume, "A"), lb = CvgTree::Leaf(b.volume, "B");
    const CvgTree none = CvgTree::Leaf(empty.volume, "none");
    const VolumeGeometry grid = TiltedGrid(CvgTree::Apply(CvgOp::kUnion, la, none).WorldBounds());
    const Volume just_a = MaterialiseCvg(ctx, la, grid);
    auto make = [&](CvgOp op, const CvgTree& x, const CvgTree& y) {
        return MaterialiseCvg(ctx, CvgTree::Apply(op, x, y), grid);
    };
    SECTION("A | A = A") { CheckSameFields(make(CvgOp::kUnion, la, la), just_a); }
    SECTION("A & A = A") { CheckSameFields(make(CvgOp::kIntersection, la, la), just_a); }
    SECTION("A - A is transparent, in A's colours") {
        const Volume d = make(CvgOp::kDifference, la, la);
        for (float v : d.Download("opacity")) REQUIRE(v == 0.0f);
        CheckSameFields(d, just_a, {"geo", "red", "green", "blue"});
    }
    SECTION("the empty object is the identity of union") {
        CheckSameFields(make(CvgOp::kUnion, la, none), just_a);
    }
    SECTION("union and intersection commute in opacity") {
        CheckSameFields(make(CvgOp::kUnion, la, lb), make(CvgOp::kUnion, lb, la), {"opacity"});
        CheckSameFields(make(CvgOp::kIntersection, la, lb), make(CvgOp::kIntersection, lb, la),
                        {"opacity"});
    }
}

TEST_CASE("terms of one shape share one generated function, and operator names round-trip",
          "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    RandomLeaf a(ctx, {4, 5, 6}, rng), b(ctx, {6, 5, 4}, rng);
    const CvgTree ab = CvgTree::Apply(CvgOp::kBlend, CvgTree::Leaf(a.volume, "apple"),
                                      CvgTree::Leaf(b.volume, "B"));
    const CvgTree ba =
        CvgTree::Apply(CvgOp::kBlend, CvgTree::Leaf(b.volume, "x"), CvgTree::Leaf(a.volume, "y"));
    const CvgTree other =
        CvgTree::Apply(CvgOp::kUnion, CvgTree::Leaf(a.volume, "A"), CvgTree::Leaf(b.volume, "B"));
    CHECK(ab.ToOpenCL() == ba.ToOpenCL());
    CHECK(ab.ToOpenCL() != other.ToOpenCL());
    CHECK(ab.ToOpenCL().find("apple") == std::string::npos);  // no names in device code
    for (CvgOp op : {CvgOp::kUnion, CvgOp::kIntersection, CvgOp::kDifference, CvgOp::kBlend})
        CHECK(ParseCvgOp(CvgOpName(op)) == op);
}

TEST_CASE("the deferred term equals the materialised one at voxel centres", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    RandomLeaf a(ctx, {9, 7, 11}, rng), b(ctx, {6, 13, 5}, rng), c(ctx, {5, 5, 5}, rng);
    const CvgTree tree = CvgTree::Apply(
        CvgOp::kDifference,
        CvgTree::Apply(CvgOp::kBlend, CvgTree::Leaf(a.volume, "A"), CvgTree::Leaf(b.volume, "B")),
        CvgTree::Leaf(c.volume, "C"));
    const VolumeGeometry grid = TiltedGrid(tree.WorldBounds());
    const Volume m = MaterialiseCvg(ctx, tree, grid);
    std::vector<glm::vec3> centres;
    for (int z = 0; z < grid.size.z; ++z)
        for (int y = 0; y < grid.size.y; ++y)
            for (int x = 0; x < grid.size.x; ++x) centres.emplace_back(x, y, z);
    const std::vector<CvgSample> probed = ProbeCvg(tree, grid, centres);
    std::vector<float> fields[5];
    for (const CvgSample& s : probed) {
        const float v[] = {s.geo, s.opacity, s.red, s.green, s.blue};
        for (int k = 0; k < 5; ++k) fields[k].push_back(v[k]);
    }
    for (int k = 0; k < 5; ++k) {
        INFO("channel " << kChannels[k]);
        VOLART_CHECK_CLOSE(fields[k], m.Download(kChannels[k]), test::Tolerance{});
    }
}

namespace {

// A classified sphere of `radius` around `centre`: opacity ramps from 0 at the surface to 0.4 two
// units inside, in one flat colour.
Volume Sphere(Context& ctx, glm::vec3 centre, float radius, glm::vec3 color) {
    VolumeGeometry g;
    g.size = glm::ivec3(30);
    g.origin = centre - 14.5f;
    Volume v(ctx, g);
    Procedure p;
    p.center = centre;
    p.radius = radius;
    Generate(v, p);
    Classify(v, DeviceTransferFunction(
                    ctx, TransferFunction({{0, color}}, {{0, 0.0f}, {2, 0.4f}, {20, 0.4f}})));
    return v;
}

}  // namespace

TEST_CASE("a deferred leaf on its own grid renders as the pre-classified volume", "[kernel]") {
    // The same march (box, lattice, jitter, opacity correction, early termination) and the same
    // normals: only the index -> world -> index round trip of each sample point differs (seen:
    // up to 3e-6). Where that moves a sample across the end of the opacity ramp, normals from
    // opacity turn there, and a pixel may differ by a little more than 1e-4 (seen: 1.1e-4 in 1
    // run of 30, one pixel).
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Context& ctx = test::TestContext();
    const Volume a = Sphere(ctx, {u(rng), u(rng), u(rng)}, 12.0f, {0.9f, 0.6f, 0.3f});
    for (const char* normals : {"geo", "opacity"}) {
        RenderSettings s;
        s.width = 40;
        s.height = 32;
        s.classification = Classification::kPre;
        s.normal_channel = normals;
        s.seed = rng();
        const Camera cam = Camera::Framing(a.WorldBounds(), 180 * u(rng), 30 * u(rng));
        INFO("normals from " << normals);
        const std::vector<float> deferred =
            RenderCvg(CvgTree::Leaf(a, "A"), a.geometry(), cam, s).Download(BufferKind::kColor);
        const std::vector<float> direct = Render(a, nullptr, cam, s).Download(BufferKind::kColor);
        // Seed 2502924539 moved one channel by 1.5e-3 (normals from opacity, at the ramp's end;
        // the same at 3d6946e, before the ray caster's last changes): a channel in a thousand may
        // pass 1e-3. Past the ramp's inner end the opacity is flat and its gradient exactly 0: a
        // sample there is unlit (no normal), one a hair before it fully lit along the tiny
        // gradient, so the round trip's 3e-6 can switch one sample's shading (seed 807645989 at
        // every lane width: one pixel's R, G and B moved by up to 0.027).
        const auto coarse = test::CompareArrays(deferred, direct, test::Tolerance{1e-3});
        INFO(coarse.message);
        CHECK(coarse.bad <= deferred.size() / 1000);
        CHECK(coarse.max_error < 0.05);
        const auto fine = test::CompareArrays(deferred, direct, test::Tolerance{1e-4});
        INFO(fine.message);
        CHECK(fine.bad <= deferred.size() / 500);
    }
}

TEST_CASE("deferred rendering matches rendering the materialised composite", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Context& ctx = test::TestContext();
    const Volume a = Sphere(ctx, {-4, 0, 0}, 10.0f, {0.9f, 0.3f, 0.2f});
    const Volume b = Sphere(ctx, {5 + u(rng), 2 * u(rng), 2 * u(rng)}, 9.0f, {0.2f, 0.5f, 0.9f});
    for (CvgOp op : {CvgOp::kUnion, CvgOp::kDifference, CvgOp::kBlend}) {
        const CvgTree tree = CvgTree::Apply(op, CvgTree::Leaf(a, "A"), CvgTree::Leaf(b, "B"));
        const VolumeGeometry grid = tree.DefaultGrid();
        const Volume m = MaterialiseCvg(ctx, tree, grid);
        RenderSettings s;
        s.width = 40;
        s.height = 32;
        s.classification = Classification::kPre;
        s.normal_channel = "opacity";
        s.seed = rng();
        const Camera cam = Camera::Framing(tree.WorldBounds(), 180 * u(rng), 30 * u(rng));
        const ImageBuffers deferred = RenderCvg(tree, grid, cam, s);
        const ImageBuffers materialised = Render(m, nullptr, cam, s);
        // They differ only by interpolating before (deferred) or after (materialised) combining:
        // that moves the seams where the operands' opacities cross by part of a voxel, and bends
        // the opacity normals there. So: small on average, rarely over 0.1, never over 0.5.
        const auto got = deferred.Download(BufferKind::kColor);
        const auto want = materialised.Download(BufferKind::kColor);
        double sum = 0.0;
        std::size_t over = 0;
        for (std::size_t i = 0; i < got.size(); ++i) {
            sum += std::abs(got[i] - want[i]);
            over += std::abs(got[i] - want[i]) > 0.1f;
        }
        INFO(CvgOpName(op) << ": mean colour difference " << sum / got.size() << ", " << over
                           << " of " << got.size() << " values differ by more than 0.1");
        CHECK(sum / got.size() < 0.01);
        CHECK(over <= got.size() / 100);
        VOLART_CHECK_CLOSE(got, want, (test::Tolerance{0.5}));
    }
}

TEST_CASE("CVG errors are reported before any device work", "[error]") {
    Context& ctx = test::TestContext();
    VolumeGeometry g;
    g.size = {4, 4, 4};
    Volume bare = Volume::FromHost(ctx, HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    CHECK_THROWS_WITH(CvgTree::Leaf(bare, "bare"),
                      Contains("'bare'") && Contains("no channel 'opacity'"));
    for (const char* c : {"opacity", "red", "green"}) ctx.FillFloat(bare.AddChannel(c), 0.5f);
    CHECK_THROWS_WITH(CvgTree::Leaf(bare, "bare"), Contains("no channel 'blue'"));
    ctx.FillFloat(bare.AddChannel("blue"), 0.5f);
    Volume far(ctx, g);
    for (const char* c : kChannels) ctx.FillFloat(far.AddChannel(c), 0.5f);
    far.set_transform(glm::translate(glm::mat4(1.0f), glm::vec3(10.0f, 0.0f, 0.0f)));
    ctx.Finish();
    const std::uint64_t launches = ctx.stats().kernel_launches;

    const CvgTree a = CvgTree::Leaf(bare, "A"), b = CvgTree::Leaf(far, "B");
    CHECK_THROWS_WITH(CvgTree::Apply(CvgOp::kIntersection, a, b),
                      Contains("intersection (A & B)") && Contains("do not overlap"));
    // Moved apart after the term was built: the check runs again before device work.
    far.set_transform(glm::mat4(1.0f));
    const CvgTree overlapping = CvgTree::Apply(CvgOp::kIntersection, a, b);
    far.set_transform(glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -10.0f, 0.0f)));
    const CvgTree nested = CvgTree::Apply(CvgOp::kUnion, CvgTree::Leaf(bare, "C"), overlapping);
    CHECK_THROWS_WITH(MaterialiseCvg(ctx, nested, g), Contains("(A & B)"));
    CHECK_THROWS_WITH(nested.DefaultGrid(), Contains("do not overlap"));
    far.set_transform(glm::mat4(1.0f));

    CvgTree many = a;
    for (int i = 1; i < CvgTree::kMaxLeaves; ++i)
        many = CvgTree::Apply(CvgOp::kUnion, many, CvgTree::Leaf(bare, "L" + std::to_string(i)));
    CHECK(many.leaf_count() == CvgTree::kMaxLeaves);
    CHECK_THROWS_WITH(CvgTree::Apply(CvgOp::kBlend, many, a),
                      Contains("9 leaves") && Contains("at most 8"));

    const CvgTree u = CvgTree::Apply(CvgOp::kUnion, a, b);
    const VolumeGeometry grid = u.DefaultGrid();
    const Camera cam = Camera::Framing(u.WorldBounds(), 0, 0);
    auto bad = [&](auto&& change, const char* message) {
        RenderSettings s;
        change(s);
        CHECK_THROWS_WITH(RenderCvg(u, grid, cam, s), Contains(message));
    };
    CHECK_THROWS_WITH(ParseCvgOp("minus"), Contains("unknown CVG operator 'minus'"));
    bad([](RenderSettings& s) { s.mode = RenderMode::kIso; }, "DVR only");
    bad([](RenderSettings& s) { s.mode = RenderMode::kMip; }, "DVR only");
    bad([](RenderSettings& s) { s.filters = {Hypertexture{}}; },
        "filters[0] (hypertexture): needs the rendered volume's distance channel");
    bad([](RenderSettings& s) { s.normal_channel = "red"; }, "'geo' or 'opacity', not 'red'");
    bad([](RenderSettings& s) { s.step = 0; }, "step");
    VolumeGeometry flat = grid;
    flat.size.z = 0;
    RenderSettings s;
    CHECK_THROWS_WITH(RenderCvg(u, flat, cam, s), Contains("at least 1"));
    CHECK_THROWS_WITH(MaterialiseCvg(ctx, u, flat), Contains("at least 1"));
    s.classification = Classification::kPre;
    s.normal_channel = "shading";
    CHECK_THROWS_WITH(Render(bare, nullptr, cam, s), Contains("normal_channel 'shading'"));
    CHECK(ctx.stats().kernel_launches == launches);
}

TEST_CASE("leaves on the output grid are read voxel by voxel, as the reference says", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    // a and b on one grid, unmoved (the output's place), b's data another random draw; c rotated
    // and moved elsewhere.
    RandomLeaf a(ctx, {13, 9, 8}, rng), b(ctx, {13, 9, 8}, rng), c(ctx, {7, 6, 9}, rng);
    b.volume = Volume(ctx, a.volume.geometry());
    for (RandomLeaf* leaf : {&a, &b}) {
        leaf->volume.set_transform(glm::mat4(1.0f));
        leaf->Upload(ctx);
    }
    const CvgTree la = CvgTree::Leaf(a.volume, "a"), lb = CvgTree::Leaf(b.volume, "b");
    const CvgTree term = CvgTree::Apply(CvgOp::kDifference, CvgTree::Apply(CvgOp::kUnion, la, lb),
                                        CvgTree::Leaf(c.volume, "c"));
    // The output on a's grid: a and b are read voxel by voxel, c interpolated.
    Volume out(ctx, a.volume.geometry());
    MaterialiseCvg(term, out);
    CheckAgainstReference(
        out, ref::CvgApply(CvgOp::kDifference,
                           ref::CvgApply(CvgOp::kUnion, ref::CvgLeaf(a.data), ref::CvgLeaf(b.data)),
                           ref::CvgLeaf(c.data)));
    // Where c is empty the union is a copy of a's or b's voxels, exactly: a share of the grid
    // that depends on the draw (23 % at seed 3275751929; the check above covers every voxel).
    const auto opacity = out.Download("opacity");
    std::size_t exact = 0;
    for (std::size_t i = 0; i < opacity.size(); ++i)
        exact += opacity[i] == std::max(a.data.opacity[i], b.data.opacity[i]);
    CHECK(exact > opacity.size() / 10);
    // Evaluated again into the same volume: the same fields.
    const auto geo = out.Download("geo");
    MaterialiseCvg(term, out);
    VOLART_CHECK_CLOSE(out.Download("geo"), geo, test::Tolerance{});
    CHECK_THROWS_WITH(MaterialiseCvg(la, a.volume),
                      Catch::Matchers::Contains("the output volume is one of its leaves"));
}
