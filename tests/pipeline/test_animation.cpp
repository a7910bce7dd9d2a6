// Animations: keyed parameters through their keys without overshoot, turntables that keep the
// object's size, camera keys, the objects kept while the modelling part stays, and bad animation
// keys refused with their key path.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/support/fixtures.hpp"
#include "volart/animation.hpp"
#include "volart/error.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// A small scene; `animation` is the value of its "animation" key.
std::string SceneWith(const std::string& animation) {
    return R"({
  "volumes": { "ball": { "procedure": "sphere", "size": [16, 16, 12], "radius": 5 } },
  "transfer_functions": {
    "model": { "color": [[0, 1, 1, 1]], "opacity": [[0, 0], [1, 1]] },
    "look": { "color": [[0, 1, 0.5, 0.2]], "opacity": [[0, 0], [0.5, 0.25], [1, 1]] } },
  "objects": { "ball": { "volume": "ball",
                         "filters": [ { "type": "lookup", "transfer_function": "model" } ] } },
  "render": { "object": "ball", "transfer_function": "look", "width": 24, "height": 16,
              "step": 0.5 },
  "camera": { "azimuth": 30, "elevation": 20, "fov": 30 },
  "lights": [ { "type": "directional", "direction": [0, 0.6, -0.8] },
              { "type": "point", "position": [20, 0, 5] } ],
  "output": { "name": "ball" },
  "animation": )" +
           animation + "\n}";
}

Animation Parse(const std::string& animation) {
    return Animation::Parse(SceneWith(animation), "/scenes", "a.json");
}

float LookOpacity(const Scene& s, int point) {
    return s.transfer_functions.at("look").opacity_points()[std::size_t(point)].opacity;
}

void ExpectError(const std::string& animation, const std::string& message) {
    INFO(animation);
    CHECK_THROWS_WITH(Parse(animation), Contains("a.json") && Contains(message));
}

}  // namespace

TEST_CASE("keyed parameters pass through their keys, smooth ones without overshoot", "[pipeline]") {
    const Animation a = Parse(R"({ "frames": 13, "parameters": [
        { "pointer": "/transfer_functions/look/opacity/1/1",
          "keys": [[2, 0.2], [5, 0.9], [8, 0.9], [12, 0.1]] },
        { "pointer": "/camera/fov", "keys": [[0, 20], [4, 40]], "interpolation": "linear" },
        { "pointer": "/render/step", "keys": [[0, 1], [6, 0.25]], "interpolation": "step" },
        { "pointer": "/render/width", "keys": [[0, 24], [3, 25]], "interpolation": "linear" } ] })");
    REQUIRE(a.frame_count() == 13);
    std::vector<float> smooth;
    for (int k = 0; k < 13; ++k) smooth.push_back(LookOpacity(a.Frame(k), 1));
    INFO("smooth track: " << Catch::Detail::stringify(smooth));
    // Held before the first key and after the last; exact at the keys.
    CHECK(smooth[0] == 0.2f);
    CHECK(smooth[2] == 0.2f);
    CHECK(smooth[5] == 0.9f);
    CHECK(smooth[8] == 0.9f);
    CHECK(smooth[12] == 0.1f);
    // Monotone between keys: rising from 2 to 5, flat from 5 to 8 (no bulge above 0.9), falling.
    for (int k = 2; k < 5; ++k) CHECK(smooth[std::size_t(k)] < smooth[std::size_t(k) + 1]);
    for (int k = 5; k <= 8; ++k) CHECK(smooth[std::size_t(k)] == 0.9f);
    for (int k = 8; k < 12; ++k) CHECK(smooth[std::size_t(k)] > smooth[std::size_t(k) + 1]);
    // Smooth is not linear: eased out of the flat part (slope 0 at key 8).
    CHECK(smooth[9] > 0.9f - (0.9f - 0.1f) / 4);
    // Linear, step, and an integer of the scene kept an integer.
    CHECK(a.Frame(1).camera.camera.fov_y == Approx(25.0f));
    CHECK(a.Frame(6).camera.camera.fov_y == 40.0f);
    CHECK(a.Frame(5).settings.step == 1.0f);
    CHECK(a.Frame(6).settings.step == 0.25f);
    CHECK(a.Frame(1).settings.width == 24);  // 24.33
    CHECK(a.Frame(2).settings.width == 25);  // 24.67
    // Each frame's output is the scene's, numbered.
    CHECK(a.Frame(7).output.name == "ball_0007");
    CHECK(a.FrameName(12) == "ball_0012");
    CHECK(a.output().name == "ball");
}

TEST_CASE("a turntable turns camera and lights and keeps the object's size", "[pipeline]") {
    const Bounds bounds{{-3, -1, -2}, {5, 1, 2}};  // long in x: framing alone would zoom
    const Animation full = Parse(R"({ "frames": 8, "turntable": {} })");
    std::vector<float> distances;
    for (int k = 0; k < 8; ++k) {
        const Scene s = full.Frame(k);
        CHECK(s.camera.turn == Approx(45.0f * float(k)));  // a whole turn: the last is not 360
        const Camera view = s.camera.View(bounds, 1.5f);
        const Camera framed = Camera::Framing(bounds, 30 + 45.0f * float(k), 20, 30, 0.9f, 1.5f);
        CHECK(glm::length(view.target - framed.target) < 1e-5f);
        CHECK(glm::dot(glm::normalize(view.eye - view.target),
                       glm::normalize(framed.eye - framed.target)) > 0.99999f);
        distances.push_back(glm::length(view.eye - view.target));
        CHECK(distances.back() >= glm::length(framed.eye - framed.target) - 1e-4f);
        // The lights turn with the camera, about its target.
        const std::vector<Light> lights = s.camera.TurnLights(s.settings.lights, view);
        const glm::mat4 r = glm::rotate(glm::mat4(1), glm::radians(45.0f * float(k)), {0, 0, 1});
        const glm::vec3 d = glm::vec3(r * glm::vec4(0, 0.6f, -0.8f, 0));
        const glm::vec3 p =
            view.target + glm::vec3(r * glm::vec4(glm::vec3(20, 0, 5) - view.target, 0));
        CHECK(glm::length(lights[0].direction - d) < 1e-5f);
        CHECK(glm::length(lights[1].position - p) < 1e-4f);
    }
    for (float d : distances) CHECK(d == Approx(distances.front()).epsilon(1e-6));
    // Not a whole turn: the last frame ends there; fixed lights stay.
    const Animation part = Parse(R"({ "frames": 4, "turntable": { "degrees": 90,
                                                               "lights": "fixed" } })");
    CHECK(part.Frame(3).camera.turn == Approx(90.0f));
    CHECK(part.Frame(1).camera.turn == Approx(30.0f));
    const Scene s = part.Frame(2);
    const std::vector<Light> fixed =
        s.camera.TurnLights(s.settings.lights, s.camera.View(bounds, 1));
    CHECK(fixed[0].direction == s.settings.lights[0].direction);
}

TEST_CASE("camera keys move the camera smoothly through them", "[pipeline]") {
    const Animation a = Parse(R"({ "frames": 9, "camera_keys": [
        { "frame": 0, "eye": [40, 0, 0], "target": [0, 0, 0], "fov": 30 },
        { "frame": 4, "eye": [0, 40, 10], "target": [1, 1, 0], "fov": 40 },
        { "frame": 8, "eye": [-40, 0, 20], "target": [2, 0, 0], "up": [0, 1, 1], "fov": 20 } ] })");
    const Scene k4 = a.Frame(4);
    CHECK_FALSE(k4.camera.framing);
    CHECK(k4.camera.camera.eye == glm::vec3(0, 40, 10));
    CHECK(k4.camera.camera.target == glm::vec3(1, 1, 0));
    CHECK(k4.camera.camera.up == glm::vec3(0, 0, 1));  // a framed scene's up where keys omit it
    CHECK(k4.camera.camera.fov_y == 40.0f);
    CHECK(a.Frame(8).camera.camera.up == glm::vec3(0, 1, 1));
    // Catmull-Rom through the middle key: its tangent is the central difference, so the path
    // near it is symmetric, and the eye's x falls at (x8 - x0) / 8 a frame there.
    const glm::vec3 e3 = a.Frame(3).camera.camera.eye, e5 = a.Frame(5).camera.camera.eye;
    CHECK((e5.x - e3.x) / 2 == Approx(-80.0 / 8).margin(1.5));
    CHECK(e3.y == Approx(e5.y).margin(1e-4));
    // Frames' scenes use the camera as given (no framing).
    const Camera view = a.Frame(2).camera.View(Bounds{{-1, -1, -1}, {1, 1, 1}}, 1);
    CHECK(view.eye == a.Frame(2).camera.camera.eye);
}

TEST_CASE("frames reuse the objects while the modelling part stays", "[pipeline]") {
    // The render's table is keyed in every frame, the ball's radius from frame 3 on.
    const Animation a = Parse(R"({ "frames": 6, "parameters": [
        { "pointer": "/transfer_functions/look/opacity/1/1", "keys": [[0, 0.1], [5, 0.6]] },
        { "pointer": "/volumes/ball/radius", "keys": [[3, 5], [5, 3]] } ] })");
    CHECK_FALSE(a.ModellingDiffers(0, 3));
    CHECK(a.ModellingDiffers(3, 4));
    CHECK(a.ModellingDiffers(0, 5));
    AnimationRenderer renderer(test::TestContext(), a);
    std::vector<std::vector<float>> colours;
    std::vector<bool> modelled;
    for (int k = 0; k < 6; ++k) {
        colours.push_back(renderer.Render(k).Download(BufferKind::kColor));
        modelled.push_back(renderer.modelled());
    }
    CHECK(modelled == std::vector<bool>{true, false, false, false, true, true});
    // A frame rendered alone equals the same frame in the sequence, and the keyed table shows.
    for (int k : {2, 5}) {
        const ImageBuffers alone = RenderScene(test::TestContext(), a.Frame(k));
        CHECK(alone.Download(BufferKind::kColor) == colours[std::size_t(k)]);
    }
    CHECK(colours[1] != colours[2]);
}

TEST_CASE("frame ranges", "[pipeline]") {
    CHECK(FrameRange::Parse("3", 10).Frames() == std::vector<int>{3});
    CHECK(FrameRange::Parse("2-5", 10).Frames() == std::vector<int>{2, 3, 4, 5});
    CHECK(FrameRange::Parse("1-8:3", 10).Frames() == std::vector<int>{1, 4, 7});
    CHECK(FrameRange::Parse("6-", 10).Frames() == std::vector<int>{6, 7, 8, 9});
    CHECK(FrameRange::Parse("1-:4", 10).Frames() == std::vector<int>{1, 5, 9});
}

TEST_CASE("bad frame ranges are refused, saying why", "[pipeline][error]") {
    CHECK_THROWS_WITH(FrameRange::Parse("10", 10), Contains("frames 0-9"));
    CHECK_THROWS_WITH(FrameRange::Parse("5-2", 10), Contains("comes before the first"));
    CHECK_THROWS_WITH(FrameRange::Parse("1-4:0", 10), Contains("stride"));
    CHECK_THROWS_WITH(FrameRange::Parse("-3", 10), Contains("expected A, A-B"));
    CHECK_THROWS_WITH(FrameRange::Parse("2-4x", 10), Contains("unexpected 'x'"));
}

TEST_CASE("bad animation keys are refused with their key path", "[pipeline][error]") {
    ExpectError(R"({ "frames": 0 })", "animation.frames: expected an integer in [1, 1000000]");
    ExpectError(R"({ "frames": 4, "spin": 1 })", "animation.spin: unknown key");
    ExpectError(R"({ "frames": 4, "parameters": [ { "pointer": "/render/step",
                   "keys": [[0, 1], [4, 2]] } ] })",
                "animation.parameters[0].keys[1]: frame 4 is past the last frame (3)");
    ExpectError(R"({ "frames": 4, "parameters": [ { "pointer": "/render/step",
                   "keys": [[2, 1], [1, 2]] } ] })",
                "keys[1]: frame 1 does not come after the previous key's frame (2)");
    ExpectError(
        R"({ "frames": 4, "parameters": [ { "pointer": "/render/object", "keys": [[0, 1]] } ] })",
        "'/render/object' names no number of the scene");
    ExpectError(
        R"({ "frames": 4, "parameters": [ { "pointer": "/render/gamma", "keys": [[0, 1]] } ] })",
        "'/render/gamma' names no number of the scene");
    ExpectError(
        R"({ "frames": 4, "parameters": [ { "pointer": "render/step", "keys": [[0, 1]] } ] })",
        "is not a JSON pointer");
    ExpectError(R"({ "frames": 4, "parameters": [ { "pointer": "/animation/frames",
                   "keys": [[0, 1]] } ] })",
                "an animation does not animate its own keys");
    ExpectError(
        R"({ "frames": 4, "parameters": [ { "pointer": "/render/step", "keys": [[0]] } ] })",
        "keys[0]: expected [frame, value]");
    ExpectError(R"({ "frames": 4, "turntable": {}, "camera_keys": [] })",
                "a turntable or camera keys, not both");
    ExpectError(R"({ "frames": 4, "camera_keys": [
                   { "frame": 0, "eye": [9, 0, 0], "target": [0, 0, 0], "fov": 30 },
                   { "frame": 3, "eye": [0, 9, 0], "target": [0, 0, 0] } ] })",
                "give 'fov' in every key or in none");
    // A value the scene refuses, in the frame where it is reached.
    ExpectError(R"({ "frames": 4, "parameters": [ { "pointer": "/render/step",
                   "keys": [[0, 1], [3, -1]], "interpolation": "linear" } ] })",
                "a.json (frame 2): render.step");
    ExpectError(R"({ "frames": 4, "camera_keys": [
                   { "frame": 0, "eye": [9, 0, 0], "target": [0, 0, 0] },
                   { "frame": 2, "eye": [1, 1, 1], "target": [1, 1, 1] } ] })",
                "a.json (frame 2): camera.target: the target equals the eye");
}
