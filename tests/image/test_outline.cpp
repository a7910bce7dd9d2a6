// Outlines (include/volart/image_passes.hpp) against the reference on random buffers of odd sizes,
// on a rendered sphere (a ring on its silhouette), and their bad parameters and missing buffers.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/reference/image_ref.hpp"
#include "tests/render/raycast_fixtures.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"
#include "volart/render.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// Buffers of a few flat patches at different depths with their own normals and ids, and
// background: every threshold the outline tests is far from the values it compares (depth steps of
// 1.5 or 30 % against a 10 % jump, normals 0 or 90 degrees apart against 45).
struct Patches {
    int w, h;
    std::vector<float> depth, normal, id, color;
};

Patches RandomPatches(std::mt19937& rng, int w, int h) {
    Patches b{w, h, {}, {}, {}, {}};
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<glm::vec4> discs;  // centre, radius, depth
    for (int i = 0; i < 6; ++i) discs.push_back({u(rng) * w, u(rng) * h, 3 + 8 * u(rng), i});
    const glm::vec3 normals[3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int hit = -1;
            for (int i = 0; i < 6; ++i)
                if (glm::length(glm::vec2(x, y) - glm::vec2(discs[i])) < discs[i].z) hit = i;
            // Later discs lie in front: depths 100, 70 (30 % nearer), ... or the same depth
            // (a crease or an id change only).
            const float z = hit < 0 ? INFINITY : 100.0f * std::pow(hit % 2 ? 1.0f : 0.7f, float(hit / 2));
            b.depth.push_back(z);
            const glm::vec3 n = hit < 0 ? glm::vec3(0) : normals[hit % 3];
            b.normal.insert(b.normal.end(), {n.x, n.y, n.z});
            b.id.push_back(hit < 0 ? 0.0f : float(1 + hit / 3));
            for (int c = 0; c < 4; ++c) b.color.push_back(u(rng));
        }
    return b;
}

ImageBuffers Upload(Context& ctx, const Patches& b) {
    ImageBuffers img(ctx, b.w, b.h);
    ctx.Write(img.Add(BufferKind::kColor), b.color.data(), b.color.size() * 4);
    ctx.Write(img.Add(BufferKind::kDepth), b.depth.data(), b.depth.size() * 4);
    ctx.Write(img.Add(BufferKind::kNormal), b.normal.data(), b.normal.size() * 4);
    ctx.Write(img.Add(BufferKind::kId), b.id.data(), b.id.size() * 4);
    return img;
}

}  // namespace

TEST_CASE("outlines match the reference on random buffers", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    for (glm::ivec2 size : {glm::ivec2(1, 1), glm::ivec2(37, 23), glm::ivec2(64, 9)}) {
        for (int variant = 0; variant < 4; ++variant) {
            const Patches b = RandomPatches(rng, size.x, size.y);
            Outline o;
            o.depth_jump = 0.1f;
            o.crease_angle = variant == 2 ? 180.0f : 45.0f;
            o.ids = variant != 1;
            o.width = 1 + variant % 3;
            o.color = {0.1f, 0.2f, 0.3f};
            o.darkness = variant == 0 ? 1.0f : 0.6f;
            if (variant ==
                3) {  // thinner and fainter with distance (the patches lie 34 to 100 deep)
                o.width = 3;
                o.near = 40.0f;
                o.far = 90.0f;
                o.width_far = 1;
                o.darkness_far = 0.25f;
            }
            INFO("size " << size.x << "x" << size.y << " variant " << variant);
            ImageBuffers img = Upload(ctx, b);
            ApplyOutline(img, o);
            std::vector<float> want = b.color;
            ref::ApplyOutline(b.w, b.h, b.depth, b.normal, b.id, o, want);
            VOLART_CHECK_CLOSE(img.Download(BufferKind::kColor), want, (test::Tolerance{1e-6}));
            if (size.x > 1) CHECK(want != b.color);  // some lines were drawn
        }
    }
}

TEST_CASE("outlines on smooth surfaces match the reference near the thresholds", "[kernel]") {
    // Smooth surfaces with one step of depth, one fold of the normals and (some rounds) one change
    // of id, each a little under or over its threshold: the pass skips whole tiles it proves free
    // of lines, and must skip none that holds one.
    VOLART_SEEDED_RNG(rng);
    Context& ctx = test::TestContext();
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int round = 0; round < 12; ++round) {
        const int w = 67, h = 45;
        Patches b{w, h, {}, {}, {}, {}};
        Outline o;
        o.width = 1 + int(rng() % 3);
        o.ids = round % 3 == 0;
        o.depth_jump = 0.01f + 0.1f * u(rng);
        o.crease_angle = 5.0f + 60.0f * u(rng);
        const float step = o.depth_jump * (0.8f + 0.5f * u(rng));    // relative, under or over
        const float fold = o.crease_angle * (0.8f + 0.5f * u(rng));  // degrees
        const int step_x = 5 + int(rng() % 57), fold_y = 5 + int(rng() % 35),
                  id_x = int(rng() % 67);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float z = 100.0f + 0.001f * float(x + y);  // a slight slope
                b.depth.push_back(x >= step_x ? z * (1.0f + step) : z);
                const float a = glm::radians((y >= fold_y ? fold : 0.0f) + 0.01f * float(x));
                b.normal.insert(b.normal.end(), {std::sin(a), 0.0f, std::cos(a)});
                b.id.push_back(x < id_x ? 1.0f : 2.0f);
                for (int c = 0; c < 4; ++c) b.color.push_back(u(rng));
            }
        INFO("round " << round << ": width " << o.width << ", jump " << o.depth_jump << " (step "
                      << step << " at x " << step_x << "), crease " << o.crease_angle << " (fold "
                      << fold << " at y " << fold_y << ")");
        ImageBuffers img = Upload(ctx, b);
        ApplyOutline(img, o);
        std::vector<float> want = b.color;
        ref::ApplyOutline(b.w, b.h, b.depth, b.normal, b.id, o, want);
        VOLART_CHECK_CLOSE(img.Download(BufferKind::kColor), want, (test::Tolerance{1e-6}));
    }
}

TEST_CASE("a sphere's outline is the ring of pixels on its silhouette", "[kernel]") {
    Context& ctx = test::TestContext();
    Procedure sphere;
    sphere.radius = 12.0f;
    const Volume v = test::render::SphereVolume(ctx, {33, 33, 33}, sphere);
    Camera cam;
    cam.projection = Camera::Projection::kOrthographic;
    cam.eye = {0, 0, 60};
    cam.ortho_height = 32.0f;
    RenderSettings s;
    s.width = s.height = 48;
    s.mode = RenderMode::kIso;
    s.iso = 0.0f;
    s.buffers = {BufferKind::kDepth, BufferKind::kNormal, BufferKind::kMask};
    ImageBuffers img = Render(v, nullptr, cam, s);
    Outline o;
    o.ids = false;
    o.color = {1.0f, 0.0f, 0.0f};
    ApplyOutline(img, o);
    const auto color = img.Download(BufferKind::kColor), mask = img.Download(BufferKind::kMask);
    int ring = 0, inside = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t p = std::size_t(y) * s.width + x;
            bool edge = false;  // a hit beside a miss (4-neighbours)
            for (glm::ivec2 d : {glm::ivec2(1, 0), glm::ivec2(-1, 0), glm::ivec2(0, 1), glm::ivec2(0, -1)}) {
                const int qx = x + d.x, qy = y + d.y;
                if (qx >= 0 && qy >= 0 && qx < s.width && qy < s.height)
                    edge = edge || mask[std::size_t(qy) * s.width + qx] == 0.0f;
            }
            const bool red = color[p * 4] == 1.0f && color[p * 4 + 1] == 0.0f;
            if (mask[p] == 1.0f && edge) {
                ++ring;
                CHECK(red);
            } else {
                inside += mask[p] == 1.0f;
                CHECK(!red);  // a smooth sphere has no creases of 60 degrees between neighbours
            }
        }
    CHECK(ring > 50);
    CHECK(inside > 500);
}

TEST_CASE("bad outlines and missing buffers are named", "[error]") {
    Context& ctx = test::TestContext();
    ImageBuffers img(ctx, 4, 4);
    img.Add(BufferKind::kColor);
    img.Add(BufferKind::kDepth);
    CHECK_THROWS_WITH(ApplyOutline(img, Outline{}), Contains("outline: needs the 'normal' buffer"));
    img.Add(BufferKind::kNormal);
    CHECK_THROWS_WITH(ApplyOutline(img, Outline{}), Contains("needs the 'id' buffer"));
    auto bad = [&](auto&& change, const char* message) {
        Outline o;
        o.ids = false;
        change(o);
        CHECK_THROWS_WITH(ApplyOutline(img, o), Contains(message));
    };
    bad([](Outline& o) { o.depth_jump = 0.0f; }, "depth_jump must be positive");
    bad([](Outline& o) { o.depth_jump = NAN; }, "depth_jump must be positive");
    bad([](Outline& o) { o.crease_angle = 200.0f; }, "crease_angle must be 0 to 180");
    bad([](Outline& o) { o.width = 0; }, "width must be 1 to 8");
    bad([](Outline& o) { o.width = 1000; }, "width must be 1 to 8");
    bad([](Outline& o) { o.darkness = 2.0f; }, "darkness must be in [0, 1]");
    bad([](Outline& o) { o.far = NAN; }, "near and far must be finite");
    bad([](Outline& o) { o.width_far = 9; }, "width_far must be 1 to 8");
    bad([](Outline& o) { o.darkness_far = -1.0f; }, "darkness_far must be in [0, 1]");
}
