// Generate: procedural fields on the device against their formulas at the voxel centres.
#include <cmath>

#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

using namespace volart;

namespace {

VolumeGeometry RandomGeometry(std::mt19937& rng, glm::ivec3 size) {
    std::uniform_real_distribution<float> u(0.3f, 2.0f), o(-20.0f, 20.0f);
    VolumeGeometry g;
    g.size = size;
    g.spacing = {u(rng), u(rng), u(rng)};
    g.origin = {o(rng), o(rng), o(rng)};
    return g;
}

std::vector<double> Reference(const VolumeGeometry& g, const Procedure& p) {
    std::vector<double> out;
    for (int z = 0; z < g.size.z; ++z)
        for (int y = 0; y < g.size.y; ++y)
            for (int x = 0; x < g.size.x; ++x) {
                const glm::dvec3 pos =
                    glm::dvec3(g.origin) + glm::dvec3(x, y, z) * glm::dvec3(g.spacing);
                const glm::dvec3 c(p.center);
                if (p.kind == Procedure::Kind::kSphere) {
                    out.push_back(p.radius - glm::length(pos - c));
                } else if (p.kind == Procedure::Kind::kTorus) {
                    const glm::dvec3 a = glm::normalize(glm::dvec3(p.axis));
                    const double h = glm::dot(pos - c, a);
                    const double r = glm::length(pos - c - h * a);
                    out.push_back(p.minor - std::hypot(r - p.major, h));
                } else {
                    double s = 0;
                    for (const auto& b : p.blobs) {
                        const glm::dvec3 d = pos - glm::dvec3(b);
                        s += std::exp(-glm::dot(d, d) / (double(b.w) * b.w));
                    }
                    out.push_back(s);
                }
            }
    return out;
}

}  // namespace

TEST_CASE("procedural fields match their formulas", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f), r(2.0f, 15.0f);
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(19, 7, 11), glm::ivec3(40, 33, 20)}) {
        const VolumeGeometry g = RandomGeometry(rng, size);
        Procedure sphere;
        sphere.center = {u(rng), u(rng), u(rng)};
        sphere.radius = r(rng);
        Procedure torus;
        torus.kind = Procedure::Kind::kTorus;
        torus.center = sphere.center;
        torus.major = r(rng);
        torus.minor = r(rng) * 0.3f;
        torus.axis = {u(rng), u(rng), u(rng) + 20.0f};
        Procedure blobs;
        blobs.kind = Procedure::Kind::kBlobs;
        for (int i = 0; i < 1 + int(rng() % Procedure::kMaxBlobs); ++i)
            blobs.blobs.push_back({u(rng), u(rng), u(rng), r(rng)});
        for (const Procedure* p : {&sphere, &torus, &blobs}) {
            Volume v(test::TestContext(), g);
            Generate(v, *p, "field");
            INFO("procedure " << int(p->kind) << ", size " << size.x << "x" << size.y << "x"
                              << size.z);
            // Float evaluation of world positions of magnitude ~50: about 1e-5 absolute.
            VOLART_CHECK_CLOSE(v.Download("field"), Reference(g, *p),
                               (test::Tolerance{2e-4, 1e-5}));
        }
    }
}

TEST_CASE("procedures reject impossible parameters", "[error]") {
    Volume v(test::TestContext(), VolumeGeometry{});
    Procedure p;
    p.radius = 0;
    CHECK_THROWS_AS(Generate(v, p), InvalidArgument);
    p.kind = Procedure::Kind::kTorus;
    p.axis = {0, 0, 0};
    CHECK_THROWS_AS(Generate(v, p), InvalidArgument);
    p.kind = Procedure::Kind::kBlobs;
    CHECK_THROWS_WITH(Generate(v, p), Catch::Matchers::Contains("no blobs"));
    p.blobs.assign(Procedure::kMaxBlobs + 1, glm::vec4(0, 0, 0, 1));
    CHECK_THROWS_WITH(Generate(v, p), Catch::Matchers::Contains("at most"));
    p.blobs.assign(1, glm::vec4(0, 0, 0, -1));
    CHECK_THROWS_AS(Generate(v, p), InvalidArgument);
}
