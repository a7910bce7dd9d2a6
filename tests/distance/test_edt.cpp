// DistanceVolume: the voxel mode against the brute-force reference on random volumes (up to 32^3,
// anisotropic, thin and 1x1x1), the surface mode against analytic spheres and boxes, the Eikonal
// property |grad d| ~ 1, the documented values for volumes with no surface and NaN voxels, and
// the error paths; the surface mode's lanes against its one-voxel kernel.
#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

#include "tests/reference/edt_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/distance.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

VolumeGeometry Geometry(glm::ivec3 size, glm::vec3 spacing = glm::vec3(1.0f)) {
    VolumeGeometry g;
    g.size = size;
    g.spacing = spacing;
    return g;
}

std::vector<float> Distance(const VolumeGeometry& g, const std::vector<float>& values,
                            DistanceMode mode, float iso, bool signed_distance) {
    Volume v = Volume::FromHost(test::TestContext(), HostVolume::FromFloat(g, values));
    DistanceOptions o;
    o.iso = iso;
    o.mode = mode;
    o.signed_distance = signed_distance;
    DistanceVolume(v, o);
    return v.Download("distance");
}

std::vector<double> Reference(const VolumeGeometry& g, const std::vector<float>& values, float iso,
                              bool signed_distance) {
    return ref::VoxelDistance(values, g.size, glm::dvec3(g.spacing), iso, signed_distance);
}

glm::vec3 RandomSpacing(std::mt19937& rng) {
    std::uniform_real_distribution<float> s(0.4f, 2.5f);
    return {s(rng), s(rng), s(rng)};
}

// Uniform values in [0, 1): a fraction 1 - t of them is at or above an iso-value t.
std::vector<float> Noise(std::mt19937& rng, std::size_t count) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> values(count);
    for (auto& x : values) x = u(rng);
    return values;
}

// A blobby field on the device (a few metaballs), downloaded: smooth masks with a real surface.
std::vector<float> Blobs(std::mt19937& rng, const VolumeGeometry& g, int count) {
    Volume v(test::TestContext(), g);
    Procedure p;
    p.kind = Procedure::Kind::kBlobs;
    const glm::vec3 extent = glm::vec3(g.size - 1) * g.spacing;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < count; ++i) {
        p.blobs.push_back(glm::vec4(glm::vec3(u(rng), u(rng), u(rng)) * extent,
                                    (0.05f + 0.15f * u(rng)) * glm::length(extent)));
    }
    Generate(v, p);
    return v.Download("geo");
}

// Evaluates `field` (world position -> value) at every voxel centre.
template <class F>
std::vector<float> Field(const VolumeGeometry& g, F field) {
    std::vector<float> out;
    for (int z = 0; z < g.size.z; ++z)
        for (int y = 0; y < g.size.y; ++y)
            for (int x = 0; x < g.size.x; ++x)
                out.push_back(float(field(glm::dvec3(x, y, z) * glm::dvec3(g.spacing))));
    return out;
}

}  // namespace

TEST_CASE("voxel distances match the brute-force reference", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    // Dense noise masks: every voxel is a border voxel, so the reference is quadratic; up to 16^3.
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(2, 1, 3), glm::ivec3(7, 5, 3),
                            glm::ivec3(17, 13, 16), glm::ivec3(16, 9, 33)}) {
        for (bool signed_distance : {false, true}) {
            const VolumeGeometry g = Geometry(size, RandomSpacing(rng));
            const std::vector<float> values = Noise(rng, g.VoxelCount());
            const float iso = 0.05f + 0.9f * u(rng);
            INFO("size " << size.x << "x" << size.y << "x" << size.z << ", spacing "
                         << g.spacing.x << " " << g.spacing.y << " " << g.spacing.z << ", iso "
                         << iso << ", signed " << signed_distance);
            const float voxel = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
            VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kVoxel, iso, signed_distance),
                               Reference(g, values, iso, signed_distance),
                               (test::Tolerance{1e-4 * voxel, 0}));
        }
    }
}

TEST_CASE("voxel distances match the reference at 32^3", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (bool signed_distance : {false, true}) {
        // A sparse mask (about 300 voxels inside, isolated: long distances, many ties) ...
        const VolumeGeometry sparse = Geometry(glm::ivec3(32), RandomSpacing(rng));
        const std::vector<float> noise = Noise(rng, sparse.VoxelCount());
        const float voxel = std::min({sparse.spacing.x, sparse.spacing.y, sparse.spacing.z});
        INFO("sparse, signed " << signed_distance);
        VOLART_CHECK_CLOSE(Distance(sparse, noise, DistanceMode::kVoxel, 0.991f, signed_distance),
                           Reference(sparse, noise, 0.991f, signed_distance),
                           (test::Tolerance{1e-4 * voxel, 0}));
        // ... and smooth blobs on the CT head's 1 x 1 x 2 grid, in a 32 x 30 x 31 box.
        const VolumeGeometry ct = Geometry(glm::ivec3(32, 30, 31), glm::vec3(1, 1, 2));
        const std::vector<float> blobs = Blobs(rng, ct, 5);
        const float iso = 0.3f + 0.4f * u(rng);
        INFO("blobs, iso " << iso);
        VOLART_CHECK_CLOSE(Distance(ct, blobs, DistanceMode::kVoxel, iso, signed_distance),
                           Reference(ct, blobs, iso, signed_distance),
                           (test::Tolerance{1e-4, 0}));
    }
}

TEST_CASE("voxel distances on thin volumes and long lines", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size :
         {glm::ivec3(40, 1, 1), glm::ivec3(1, 37, 1), glm::ivec3(1, 1, 45), glm::ivec3(64, 64, 1),
          glm::ivec3(1, 23, 29), glm::ivec3(19, 1, 21), glm::ivec3(5000, 1, 1),
          glm::ivec3(1, 3000, 1), glm::ivec3(1, 2, 3000)}) {
        const VolumeGeometry g = Geometry(size, RandomSpacing(rng));
        std::vector<float> values = Noise(rng, g.VoxelCount());
        // Long lines: few inside voxels, far apart.
        const float iso = g.VoxelCount() > 4000 ? 0.998f : 0.8f;
        INFO("size " << size.x << "x" << size.y << "x" << size.z);
        for (bool signed_distance : {false, true}) {
            VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kVoxel, iso, signed_distance),
                               Reference(g, values, iso, signed_distance),
                               (test::Tolerance{2e-4, 1e-6}));
        }
    }
}

TEST_CASE("distances honour the volume's transform", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const VolumeGeometry g = Geometry(glm::ivec3(15, 12, 9), glm::vec3(0.5f, 1.0f, 1.5f));
    const std::vector<float> values = Noise(rng, g.VoxelCount());
    Volume v = Volume::FromHost(test::TestContext(), HostVolume::FromFloat(g, values));
    // A rotation keeps distances; a uniform scale of 3 scales them.
    v.set_transform(glm::scale(glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1, 2, 3)),
                               glm::vec3(3.0f)));
    DistanceOptions o;
    o.iso = 0.9f;
    o.mode = DistanceMode::kVoxel;
    DistanceVolume(v, o);
    std::vector<double> want = Reference(g, values, 0.9f, false);
    for (auto& d : want) d *= 3.0;
    VOLART_CHECK_CLOSE(v.Download("distance"), want, (test::Tolerance{1e-4, 1e-6}));
}

TEST_CASE("a chain of distance passes makes no host transfer, in place or not", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const VolumeGeometry g = Geometry(glm::ivec3(21, 18, 17), RandomSpacing(rng));
    const std::vector<float> values = Blobs(rng, g, 4);
    for (DistanceMode mode : {DistanceMode::kVoxel, DistanceMode::kSurface}) {
        for (bool signed_distance : {false, true}) {
            Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(g, values));
            DistanceOptions o;
            o.iso = 0.5f;
            o.mode = mode;
            o.signed_distance = signed_distance;
            const TransferStats before = ctx.stats();
            DistanceVolume(v, o);
            DistanceVolume(v, o, "geo", "geo");  // in place: the input is copied on the device
            ctx.Finish();
            CHECK(ctx.stats().bytes_up == before.bytes_up);
            CHECK(ctx.stats().bytes_down == before.bytes_down);
            VOLART_CHECK_CLOSE(v.Download("geo"), v.Download("distance"), (test::Tolerance{}));
        }
    }
}

// "A voxel" of an anisotropic grid, for surface-mode tolerances: its mean spacing.
double MeanSpacing(glm::vec3 h) { return (double(h.x) + h.y + h.z) / 3.0; }

TEST_CASE("surface distances match analytic spheres", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Anisotropy up to about 2:1 (docs/distance.md gives the accuracy beyond).
    std::uniform_real_distribution<float> s(0.7f, 1.5f);
    for (int trial = 0; trial < 5; ++trial) {
        const glm::vec3 spacing = trial < 2    ? glm::vec3(1.0f)
                                  : trial == 2 ? glm::vec3(1.0f, 1.0f, 2.0f)  // the CT head's
                                               : glm::vec3(s(rng), s(rng), s(rng));
        const VolumeGeometry g = Geometry(glm::ivec3(34, 31, 29), spacing);
        const glm::dvec3 extent = glm::dvec3(g.size - 1) * glm::dvec3(spacing);
        const glm::dvec3 c = extent * (0.5 + 0.05 * glm::dvec3(u(rng), u(rng), u(rng)));
        const double voxel = MeanSpacing(spacing);
        // Radius 6 to 10 voxels, inside the grid.
        const double r = std::min((8.0 + 2.0 * u(rng)) * voxel,
                                  0.4 * std::min({extent.x, extent.y, extent.z}));
        // Odd trials use |p - c|^2 >= r^2, which puts "inside" outside the sphere and is not
        // linear along the edges.
        const bool squared = trial % 2 == 1;
        const std::vector<float> values = Field(g, [&](glm::dvec3 p) {
            return squared ? glm::dot(p - c, p - c) : r - glm::length(p - c);
        });
        const float iso = squared ? float(r * r) : 0.0f;
        for (bool signed_distance : {false, true}) {
            const std::vector<float> got =
                Distance(g, values, DistanceMode::kSurface, iso, signed_distance);
            std::vector<double> near_got, near_want, far_got, far_want;
            std::size_t i = 0;
            for (int z = 0; z < g.size.z; ++z)
                for (int y = 0; y < g.size.y; ++y)
                    for (int x = 0; x < g.size.x; ++x, ++i) {
                        const glm::dvec3 p = glm::dvec3(x, y, z) * glm::dvec3(spacing);
                        const double outward = glm::length(p - c) - r;  // > 0 outside the sphere
                        const bool inside = squared ? outward >= 0 : outward <= 0;
                        double want = std::abs(outward);
                        if (signed_distance && inside) want = -want;
                        const bool near = std::abs(outward) < 3 * voxel;
                        (near ? near_got : far_got).push_back(got[i]);
                        (near ? near_want : far_want).push_back(want);
                    }
            INFO("trial " << trial << ", spacing " << spacing.x << " " << spacing.y << " "
                          << spacing.z << ", radius " << r << ", signed " << signed_distance);
            // Within 3 voxels of the surface: under 0.1 voxel isotropic, 0.12 with anisotropy
            // (0.1007 measured at 1 x 1 x 2, seed 2103646968). Beyond, the planes fitted at the
            // surface extrapolate: 0.15 voxel on isotropic grids, 0.3 with anisotropy (up to 0.19
            // measured at 1 x 1 x 2 over many seeds).
            const bool isotropic = spacing.x == spacing.y && spacing.y == spacing.z;
            VOLART_CHECK_CLOSE(near_got, near_want,
                               (test::Tolerance{(isotropic ? 0.1 : 0.12) * voxel, 0}));
            VOLART_CHECK_CLOSE(far_got, far_want,
                               (test::Tolerance{(isotropic ? 0.15 : 0.3) * voxel, 0}));
        }
    }
}

TEST_CASE("surface distances match analytic boxes near their faces", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_real_distribution<float> s(0.7f, 1.5f);
    for (int trial = 0; trial < 3; ++trial) {
        const glm::vec3 spacing = trial == 0 ? glm::vec3(1.0f) : glm::vec3(s(rng), s(rng), s(rng));
        const VolumeGeometry g = Geometry(glm::ivec3(30, 27, 25), spacing);
        const glm::dvec3 h(spacing);
        const glm::dvec3 extent = glm::dvec3(g.size - 1) * h;
        // Random centre and half-sizes: the faces cross voxel edges at random fractions.
        const glm::dvec3 c = extent * (0.45 + 0.1 * glm::dvec3(u(rng), u(rng), u(rng)));
        const glm::dvec3 a = extent * (0.2 + 0.1 * glm::dvec3(u(rng), u(rng), u(rng)));
        const std::vector<float> values = Field(g, [&](glm::dvec3 p) {
            const glm::dvec3 q = a - glm::abs(p - c);
            return std::min({q.x, q.y, q.z});
        });
        const double voxel = MeanSpacing(spacing);
        const double max_h = std::max({h.x, h.y, h.z});
        std::vector<double> got_near, want_near;
        const std::vector<float> got = Distance(g, values, DistanceMode::kSurface, 0.0f, true);
        std::size_t i = 0;
        for (int z = 0; z < g.size.z; ++z)
            for (int y = 0; y < g.size.y; ++y)
                for (int x = 0; x < g.size.x; ++x, ++i) {
                    const glm::dvec3 p = glm::dvec3(x, y, z) * h;
                    const glm::dvec3 q = glm::abs(p - c) - a;  // > 0 outside along that axis
                    const double outside = glm::length(glm::max(q, glm::dvec3(0.0)));
                    // Signed: inside, minus the distance to the nearest face.
                    const double want = outside > 0 ? outside : std::max({q.x, q.y, q.z});
                    // Near a face, away from the box's edges (where the linear crossings cut
                    // the corner): within the face's extent by 2 of the largest voxel edges.
                    int face = 0;
                    for (int ax = 0; ax < 3; ++ax) face += q[ax] > -2 * max_h;
                    if (face == 1 && std::abs(want) < 2 * voxel) {
                        got_near.push_back(got[i]);
                        want_near.push_back(want);
                    }
                }
        INFO("trial " << trial << ", spacing " << spacing.x << " " << spacing.y << " "
                      << spacing.z);
        REQUIRE(got_near.size() > 300);
        VOLART_CHECK_CLOSE(got_near, want_near, (test::Tolerance{0.1 * voxel, 0}));
    }
}

TEST_CASE("distance volumes have |grad d| ~ 1 away from the medial axis", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const glm::vec3 spacing(1.0f, 1.0f, 2.0f);
    const VolumeGeometry g = Geometry(glm::ivec3(48, 44, 24), spacing);
    const glm::dvec3 extent = glm::dvec3(g.size - 1) * glm::dvec3(spacing);
    // Two balls: the medial axis of their outside is the plane between them.
    const glm::dvec3 c1 = extent * glm::dvec3(0.3, 0.4, 0.5) + 2.0 * glm::dvec3(u(rng), u(rng), 0);
    const glm::dvec3 c2 = extent * glm::dvec3(0.7, 0.6, 0.5) + 2.0 * glm::dvec3(u(rng), u(rng), 0);
    const double r = 7.0 + u(rng);
    const std::vector<float> values = Field(g, [&](glm::dvec3 p) {
        return std::max(r - glm::length(p - c1), r - glm::length(p - c2));
    });
    for (DistanceMode mode : {DistanceMode::kVoxel, DistanceMode::kSurface}) {
        const std::vector<float> d = Distance(g, values, mode, 0.0f, true);
        // The voxel mode measures to a staircase of voxel centres, whose nearest centre changes
        // from voxel to voxel; the central differences see that as a slightly shorter gradient.
        const double slack = mode == DistanceMode::kVoxel ? 0.1 : 0.05;
        const auto at = [&](int x, int y, int z) {
            return d[std::size_t(x) + std::size_t(g.size.x) * (y + std::size_t(g.size.y) * z)];
        };
        std::size_t counted = 0, unit = 0;
        for (int z = 1; z + 1 < g.size.z; ++z)
            for (int y = 1; y + 1 < g.size.y; ++y)
                for (int x = 1; x + 1 < g.size.x; ++x) {
                    const glm::dvec3 p = glm::dvec3(x, y, z) * glm::dvec3(spacing);
                    const double d1 = glm::length(p - c1) - r, d2 = glm::length(p - c2) - r;
                    // Away from the surface (central differences straddle it), from the centres
                    // and from the plane where the nearest ball changes.
                    if (std::min(std::abs(d1), std::abs(d2)) < 2.5 || std::min(d1, d2) < 2.5 - r ||
                        std::abs(d1 - d2) < 4.0) {
                        continue;
                    }
                    const glm::dvec3 grad(
                        (at(x + 1, y, z) - at(x - 1, y, z)) / (2.0 * spacing.x),
                        (at(x, y + 1, z) - at(x, y - 1, z)) / (2.0 * spacing.y),
                        (at(x, y, z + 1) - at(x, y, z - 1)) / (2.0 * spacing.z));
                    ++counted;
                    unit += std::abs(glm::length(grad) - 1.0) < slack;
                }
        INFO("mode " << DistanceModeName(mode) << ": " << unit << " of " << counted
                     << " voxels with |grad d| within " << slack << " of 1");
        REQUIRE(counted > 10000);
        CHECK(double(unit) >= 0.95 * double(counted));
    }
}

TEST_CASE("volumes with no surface get the documented values", "[kernel]") {
    const VolumeGeometry g = Geometry(glm::ivec3(9, 8, 7), glm::vec3(1, 2, 3));
    const std::vector<float> values(g.VoxelCount(), 1.0f);
    const auto all = [&](float value) { return std::vector<float>(g.VoxelCount(), value); };
    // Everything outside (iso above the data).
    for (DistanceMode mode : {DistanceMode::kVoxel, DistanceMode::kSurface}) {
        for (bool signed_distance : {false, true}) {
            VOLART_CHECK_CLOSE(Distance(g, values, mode, 2.0f, signed_distance), all(kInf),
                               (test::Tolerance{}));
        }
    }
    // Everything inside (iso at or below the data).
    VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kVoxel, 1.0f, false), all(0.0f),
                       (test::Tolerance{}));
    VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kVoxel, 0.0f, true), all(-kInf),
                       (test::Tolerance{}));
    VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kSurface, 0.0f, false), all(kInf),
                       (test::Tolerance{}));
    VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kSurface, 0.0f, true), all(-kInf),
                       (test::Tolerance{}));
}

TEST_CASE("NaN voxels count as outside", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const VolumeGeometry g = Geometry(glm::ivec3(14, 11, 9), RandomSpacing(rng));
    std::vector<float> values = Noise(rng, g.VoxelCount());
    for (std::size_t i = 0; i < values.size(); i += 3) values[i] = kNaN;
    for (bool signed_distance : {false, true}) {
        VOLART_CHECK_CLOSE(Distance(g, values, DistanceMode::kVoxel, 0.6f, signed_distance),
                           Reference(g, values, 0.6f, signed_distance),
                           (test::Tolerance{1e-4, 1e-6}));
    }
    // Surface mode: the surface between an inside voxel and a NaN one sits halfway.
    const VolumeGeometry line = Geometry(glm::ivec3(6, 1, 1), glm::vec3(2.0f));
    const std::vector<float> ramp = {1.0f, 1.0f, 1.0f, kNaN, kNaN, kNaN};
    VOLART_CHECK_CLOSE(Distance(line, ramp, DistanceMode::kSurface, 0.5f, true),
                       (std::vector<float>{-5, -3, -1, 1, 3, 5}), (test::Tolerance{1e-3, 0}));
    // All NaN: everything outside, no surface.
    VOLART_CHECK_CLOSE(Distance(line, std::vector<float>(6, kNaN), DistanceMode::kSurface, 0.5f,
                                false),
                       std::vector<float>(6, kInf), (test::Tolerance{}));
}

TEST_CASE("surface distances on a line are the linear crossings", "[kernel]") {
    // 1-D: exact, whichever axis the line runs along and whatever the spacing.
    const std::vector<float> ramp = {0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
    const float iso = 2.25f;  // crosses at index 2.25
    for (int axis = 0; axis < 3; ++axis) {
        glm::ivec3 size(1);
        size[axis] = int(ramp.size());
        glm::vec3 spacing(1.0f);
        spacing[axis] = 1.5f;
        std::vector<float> want;
        for (std::size_t i = 0; i < ramp.size(); ++i) want.push_back(1.5f * (float(i) - 2.25f));
        for (auto& w : want) w = -w;  // inside (X >= iso) is negative
        VOLART_CHECK_CLOSE(Distance(Geometry(size, spacing), ramp, DistanceMode::kSurface, iso,
                                    true),
                           want, (test::Tolerance{1e-3, 0}));
    }
    // 1x1x1 has no edges, so no surface.
    VOLART_CHECK_CLOSE(Distance(Geometry(glm::ivec3(1)), {3.0f}, DistanceMode::kSurface, 1.0f,
                                false),
                       (std::vector<float>{kInf}), (test::Tolerance{}));
}

TEST_CASE("surface distances in the filters' lanes are those of one voxel a work-item",
          "[kernel]") {
    // The seeding skips packets of LANES voxels with no crossing (kernels/distance/edt.cl): rows
    // of odd lengths (partial packets, rows shorter than a packet), crossings only between
    // packets or at a row's ends, NaN voxels, and noise where every packet crosses.
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    const int saved = ctx.filter_lanes();
    std::uniform_int_distribution<int> pick(0, 2);
    for (const glm::ivec3 size :
         {glm::ivec3(37, 9, 6), glm::ivec3(3, 11, 7), glm::ivec3(33, 1, 1), glm::ivec3(16, 5, 4)}) {
        const VolumeGeometry g = Geometry(size, RandomSpacing(rng));
        std::vector<std::vector<float>> fields = {Noise(rng, g.VoxelCount())};
        // Blocks of w voxels along x, alternately in and out: at w lanes every packet is uniform
        // and its crossings lie on its borders alone (at a row's ends too); some NaN voxels.
        for (int w : {4, 8, 16}) {
            std::vector<float> blocks(g.VoxelCount());
            for (std::size_t i = 0; i < blocks.size(); ++i) {
                const int x = int(i % std::size_t(size.x));
                blocks[i] = (x / w) % 2 == 0 ? 0.0f : 1.0f;
                if (pick(rng) == 0 && x % 7 == 3) blocks[i] = kNaN;
            }
            fields.push_back(blocks);
        }
        for (const std::vector<float>& values : fields) {
            ctx.set_filter_lanes(1);
            const std::vector<float> one = Distance(g, values, DistanceMode::kSurface, 0.5f, true);
            for (int lanes : {4, 8, 16}) {
                ctx.set_filter_lanes(lanes);
                const std::vector<float> got =
                    Distance(g, values, DistanceMode::kSurface, 0.5f, true);
                INFO("size " << size.x << " x " << size.y << " x " << size.z << ", lanes "
                             << lanes);
                CHECK(std::memcmp(got.data(), one.data(), one.size() * sizeof(float)) == 0);
            }
        }
    }
    ctx.set_filter_lanes(saved);
}

TEST_CASE("distances do not depend on what their scratch buffers held", "[kernel]") {
    // The temporaries come from Context::Scratch, whose contents are undefined: the same input
    // gives the same bytes after the kept buffers of every size it uses are filled with NaN.
    VOLART_SEEDED_RNG(rng);
    const VolumeGeometry g = Geometry(glm::ivec3(19, 14, 11), RandomSpacing(rng));
    const std::vector<float> values = Noise(rng, g.VoxelCount());
    Context& ctx = test::TestContext();
    const std::size_t voxels = g.VoxelCount();
    for (DistanceMode mode : {DistanceMode::kVoxel, DistanceMode::kSurface}) {
        INFO("mode " << DistanceModeName(mode));
        const std::vector<float> first = Distance(g, values, mode, 0.5f, true);
        {
            std::vector<Buffer> poisoned;
            for (std::size_t bytes : {voxels * 4, voxels * 8}) {
                for (int k = 0; k < 2; ++k) {
                    poisoned.push_back(ctx.Scratch(bytes));
                    ctx.FillFloat(poisoned.back(), kNaN);
                }
            }
        }
        const std::vector<float> again = Distance(g, values, mode, 0.5f, true);
        CHECK(std::memcmp(again.data(), first.data(), first.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("distance volumes reject bad options before any device work", "[error]") {
    Context& ctx = test::TestContext();
    Volume v = Volume::FromHost(ctx, HostVolume::FromFloat(Geometry(glm::ivec3(4, 3, 2)),
                                                           std::vector<float>(24, 1.0f)));
    DistanceOptions o;  // iso unset: NaN
    const std::uint64_t launches = ctx.stats().kernel_launches;
    CHECK_THROWS_WITH(DistanceVolume(v, o), Catch::Matchers::Contains("iso"));
    CHECK_THROWS_AS(DistanceVolume(v, o), InvalidArgument);
    o.iso = kInf;
    CHECK_THROWS_WITH(DistanceVolume(v, o), Catch::Matchers::Contains("iso must be finite"));
    o.iso = 0.5f;
    o.mode = static_cast<DistanceMode>(7);
    CHECK_THROWS_WITH(DistanceVolume(v, o), Catch::Matchers::Contains("unknown mode"));
    o.mode = DistanceMode::kVoxel;
    CHECK_THROWS_WITH(DistanceVolume(v, o, "density"), Catch::Matchers::Contains("'density'"));
    CHECK_THROWS_AS(DistanceVolume(v, o, "geo", ""), InvalidArgument);
    CHECK(ctx.stats().kernel_launches == launches);
    CHECK_FALSE(v.HasChannel("distance"));
    CHECK_THROWS_WITH(ParseDistanceMode("chamfer"), Catch::Matchers::Contains("'voxel'"));
    CHECK(ParseDistanceMode("surface") == DistanceMode::kSurface);
    CHECK(std::string(DistanceModeName(ParseDistanceMode("voxel"))) == "voxel");
}

TEST_CASE("distance volumes refuse sheared grids", "[error]") {
    VolumeGeometry g = Geometry(glm::ivec3(4, 4, 4));
    g.axes = glm::mat3(glm::vec3(1, 0, 0), glm::normalize(glm::vec3(1, 1, 0)), glm::vec3(0, 0, 1));
    Volume v = Volume::FromHost(test::TestContext(),
                                HostVolume::FromFloat(g, std::vector<float>(64, 1.0f)));
    DistanceOptions o;
    o.iso = 0.5f;
    CHECK_THROWS_AS(DistanceVolume(v, o), Unsupported);
    CHECK_THROWS_WITH(DistanceVolume(v, o), Catch::Matchers::Contains("orthogonal"));
}
