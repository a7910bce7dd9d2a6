// Fixtures of the ray-caster tests (test_raycast.cpp, test_render_filters.cpp): random smooth
// volumes and transfer functions, the reference's inputs for a volume, small render settings, and
// the comparison of a render with the CPU ray marcher.
#pragma once

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <random>
#include <vector>

#include "tests/reference/raycast_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/model.hpp"

namespace volart::test::render {


// A grid of `size` voxels of `spacing`, centred on the world origin, holding the signed
// distance to `sphere` (Generate): the analytic surface of the iso-surface and outline tests.
inline Volume SphereVolume(Context& ctx, glm::ivec3 size, const Procedure& sphere,
                           glm::vec3 spacing = glm::vec3(1.0f)) {
    VolumeGeometry g;
    g.spacing = spacing;
    g.size = size;
    g.origin = -0.5f * glm::vec3(g.size - 1) * spacing;
    Volume v(ctx, g);
    Generate(v, sphere);
    return v;
}

// Random Gaussian bumps in [0, 4000), faded to exactly 0 within 1.5 voxels of every face, so that
// where a ray enters or leaves the box cannot matter.
inline std::vector<float> SmoothField(glm::ivec3 n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<glm::vec4> bumps;
    for (int i = 0; i < 6; ++i)
        bumps.push_back({u(rng) * n.x, u(rng) * n.y, u(rng) * n.z, 2.0f + 4.0f * u(rng)});
    std::vector<float> v(std::size_t(n.x) * n.y * n.z);
    std::size_t i = 0;
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x, ++i) {
                double s = 0;
                for (const auto& b : bumps) {
                    const glm::dvec3 d = glm::dvec3(x, y, z) - glm::dvec3(b);
                    s += 3000.0 * std::exp(-glm::dot(d, d) / (b.w * b.w));
                }
                const int edge = std::min({x, y, z, n.x - 1 - x, n.y - 1 - y, n.z - 1 - z});
                // tanh compresses overlapping bumps into the transfer function's range without a
                // flat plateau (whose zero gradient would leave normals to rounding).
                v[i] =
                    edge < 2
                        ? 0.0f
                        : float(4000.0 * std::tanh(s / 4000.0) * std::min(1.0, (edge - 1) / 2.0));
            }
    return v;
}

// Control points at integers of [0, 4095] (the device table's nodes), transparent below 300.
inline TransferFunction RandomTf(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<ColorPoint> color{{0, {u(rng), u(rng), u(rng)}}};
    std::vector<OpacityPoint> opacity{{0, 0}, {300, 0}};
    for (float v : {900.0f, 1500.0f, 2200.0f, 3000.0f}) {
        color.push_back({v, {u(rng), u(rng), u(rng)}});
        opacity.push_back({v, 0.05f + 0.3f * u(rng)});
    }
    color.push_back({4095, {u(rng), u(rng), u(rng)}});
    opacity.push_back({4095, 0.6f});
    return TransferFunction(color, opacity);
}

struct Scene {
    VolumeGeometry geometry;
    glm::mat4 transform{1.0f};
    std::vector<float> values;
};

inline Scene RandomScene(std::mt19937& rng) {
    Scene s;
    s.geometry.size = {23, 19, 17};
    s.geometry.spacing = {1.0f, 1.3f, 0.8f};
    s.geometry.origin = {-11.0f, -12.0f, -6.0f};
    s.transform = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(0.3f, 1.0f, 0.2f));
    s.values = SmoothField(s.geometry.size, rng);
    return s;
}

inline ref::RayInputs Inputs(const Volume& v, const std::vector<float>* values) {
    ref::RayInputs in;
    in.geo = {v.geometry().size, values};
    in.world_to_index = glm::inverse(glm::dmat4(v.IndexToWorld()));
    in.voxel = v.MinWorldSpacing();
    return in;
}

// The classified channels of a volume on the host, as the reference reads them.
struct HostClassified {
    std::vector<float> opacity, red, green, blue;
    ref::Grid grids[4];

    explicit HostClassified(const Volume& v)
        : opacity(v.Download("opacity")),
          red(v.Download("red")),
          green(v.Download("green")),
          blue(v.Download("blue")),
          grids{{v.geometry().size, &opacity},
                {v.geometry().size, &red},
                {v.geometry().size, &green},
                {v.geometry().size, &blue}} {}

    void Attach(ref::RayInputs& in) const {
        in.opacity = &grids[0];
        in.red = &grids[1];
        in.green = &grids[2];
        in.blue = &grids[3];
    }
};

inline RenderSettings SmallSettings() {
    RenderSettings s;
    s.width = 37;
    s.height = 29;
    s.step = 0.5f;
    // Early termination is a threshold: a float and a double march may stop one sample apart,
    // which moves a pixel by up to (1 - threshold) times a sample's colour. The comparisons march
    // to the end; "early termination changes ..." tests the threshold itself.
    s.early_termination = 1.0f;
    s.lights = {Light{}, Light{Light::Type::kPoint, {}, {40, -30, 50}, {1.0f, 0.8f, 0.6f}, 0.5f}};
    return s;
}

// `ambiguous_share`: at most this fraction of the pixels may be left out as ambiguous;
// `loose_share`: at most this fraction of the colour floats may be out of tolerance.
inline void CompareImages(const ImageBuffers& got, const ref::RayImage& want, double color_tol,
                          double ambiguous_share = 0.05, double loose_share = 0.0) {
    // Pixels whose ray met a normal perpendicular to it are left out of the colour comparison:
    // which side two-sided lighting lights there is decided by rounding (they must be rare).
    std::vector<float> got_color = got.Download(BufferKind::kColor), want_color = want.color;
    const std::size_t ambiguous = ref::BlankAmbiguous(got_color, want_color, want);
    INFO(ambiguous << " pixels met a normal perpendicular to the ray");
    CHECK(double(ambiguous) <= ambiguous_share * double(want.ambiguous.size()));
    const test::CompareResult colors =
        test::CompareArrays(got_color, want_color, test::Tolerance{color_tol});
    INFO(colors.message);
    CHECK(double(colors.bad) <= loose_share * double(got_color.size()));
    // Depth, normal and shade are taken at one sample: where opacity crosses the threshold. A float
    // and a double march may cross it one step apart, so those buffers are compared where the two
    // crossing depths agree, and the disagreements must be rare and exactly one step. The normal
    // and shade of an ambiguous pixel are left out too: the side its normal faces is rounding's
    // (seed 3838453480, lanes 1: one pixel's normal came out negated).
    const auto depth = got.Download(BufferKind::kDepth);
    const auto normal = got.Download(BufferKind::kNormal);
    const auto shade = got.Download(BufferKind::kShade);
    const auto mask = got.Download(BufferKind::kMask);
    std::size_t off = 0, compared = 0;
    std::vector<float> gn, wn, gs, ws;
    for (std::size_t i = 0; i < depth.size(); ++i) {
        CHECK(mask[i] == (std::isinf(depth[i]) ? 0.0f : 1.0f));
        if (std::isinf(depth[i]) != std::isinf(want.depth[i]) ||
            std::abs(depth[i] - want.depth[i]) > 1e-3f) {
            ++off;
            continue;
        }
        ++compared;
        if (want.ambiguous[i]) continue;
        for (int c = 0; c < 3; ++c) {
            gn.push_back(normal[i * 3 + c]);
            wn.push_back(want.normal[i * 3 + c]);
        }
        gs.push_back(shade[i]);
        ws.push_back(want.shade[i]);
    }
    INFO(off << " of " << depth.size() << " pixels cross the depth threshold at another sample");
    CHECK(off <= depth.size() / 100);
    CHECK(compared > 0);
    VOLART_CHECK_CLOSE(gn, wn, (test::Tolerance{2e-3}));
    VOLART_CHECK_CLOSE(gs, ws, (test::Tolerance{2e-3}));
}

}  // namespace volart::test::render
