// Trilinear sampling and gradients on the device (the functions every pass and the ray caster use),
// probed at random world points through random transforms, against the double-precision reference.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/volume_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;

namespace {

struct Case {
    VolumeGeometry geometry;
    glm::mat4 transform;
    std::vector<float> values;
};

Case RandomCase(std::mt19937& rng, glm::ivec3 size) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), s(0.5f, 2.5f);
    Case c;
    c.geometry.size = size;
    c.geometry.spacing = {s(rng), s(rng), s(rng)};
    c.geometry.origin = {5 * u(rng), 5 * u(rng), 5 * u(rng)};
    c.transform = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(u(rng), u(rng), u(rng))),
                              3.0f * u(rng), glm::vec3(u(rng), u(rng), 1.0f));
    c.values.resize(c.geometry.VoxelCount());
    for (auto& v : c.values) v = 100.0f * u(rng);
    return c;
}

}  // namespace

TEST_CASE("trilinear samples and gradients match the reference", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(2, 3, 2), glm::ivec3(13, 9, 21)}) {
        const Case c = RandomCase(rng, size);
        Volume v =
            Volume::FromHost(test::TestContext(), HostVolume::FromFloat(c.geometry, c.values));
        v.set_transform(c.transform);
        const glm::dmat4 w2i = glm::inverse(glm::dmat4(v.IndexToWorld()));
        // Points inside and beyond the grid (clamped there), plus voxel centres exactly.
        std::vector<glm::vec3> points;
        std::uniform_real_distribution<float> fx(-1.0f, float(size.x)), fy(-1.0f, float(size.y)),
            fz(-1.0f, float(size.z));
        for (int i = 0; i < 500; ++i) {
            const glm::vec3 index(fx(rng), fy(rng), fz(rng));
            points.push_back(glm::vec3(v.IndexToWorld() * glm::vec4(index, 1.0f)));
        }
        points.push_back(glm::vec3(v.IndexToWorld() * glm::vec4(0, 0, 0, 1)));
        const ref::Grid grid{size, &c.values};
        std::vector<double> want_values;
        std::vector<double> want_grad;
        for (const auto& p : points) {
            const glm::dvec3 index = glm::dvec3(w2i * glm::dvec4(glm::dvec3(p), 1.0));
            want_values.push_back(ref::Trilinear(grid, index));
            const glm::dvec3 g = glm::transpose(glm::dmat3(w2i)) * ref::Gradient(grid, index);
            for (int a = 0; a < 3; ++a) want_grad.push_back(g[a]);
        }
        std::vector<float> got_grad;
        for (const auto& g : ProbeGradients(v, "geo", points))
            for (int a = 0; a < 3; ++a) got_grad.push_back(g[a]);
        INFO("size " << size.x << "x" << size.y << "x" << size.z);
        // Float positions of magnitude ~10 after the transform: ~1e-5 relative in the index.
        VOLART_CHECK_CLOSE(ProbeSamples(v, "geo", points), want_values,
                           (test::Tolerance{5e-3, 1e-5}));
        VOLART_CHECK_CLOSE(got_grad, want_grad, (test::Tolerance{5e-3, 1e-4}));
    }
}

TEST_CASE("probing needs points and an existing channel", "[error]") {
    Volume v(test::TestContext(), VolumeGeometry{});
    v.AddChannel("geo");
    CHECK_THROWS_AS(ProbeSamples(v, "geo", {}), InvalidArgument);
    CHECK_THROWS_AS(ProbeSamples(v, "red", {glm::vec3(0)}), InvalidArgument);
}
