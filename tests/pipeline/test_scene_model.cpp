// Modelling scenes: control volumes and filter chains written in a scene file give what the same
// passes give when called from C++, objects are built after the objects their control volumes
// read, and bad control volumes and filters are rejected with their key path.
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/scene.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

// A ball (sphere procedure) scaled by the shell of a second object, distorted by a wave, and
// coloured by a lookup of noise.
const char* const kModel = R"js({
  "volumes": { "ball": { "procedure": "sphere", "size": [20, 18, 16], "radius": 6 },
               "box": { "procedure": "box", "size": [10, 10, 10], "half_size": [3, 4, 5],
                        "spacing": [1.5, 1.5, 1.5] } },
  "transfer_functions": { "t": { "color": [[-1, 1, 0, 0], [1, 0, 0, 1]],
                                 "opacity": [[-1, 0], [1, 1]] } },
  "controls": {
    "wave": { "expression": ["a * sin(y / 3)", "0", "b"], "parameters": { "a": 1.5, "b": -0.5 } },
    "noise": { "procedure": "noise", "frequency": 0.3 },
    "boxed": { "object": "shell", "channels": ["geo"], "boundary": "zero" },
    "mine": { "object": "ball", "channels": "geo" }
  },
  "objects": {
    "ball": { "volume": "ball", "transform": { "translate": [1, 0, 0] },
              "filters": [ { "type": "scale", "channel": "geo", "control": "boxed" },
                           { "type": "distort", "control": "wave", "output": "moved" },
                           { "type": "materialise", "control": "noise", "channels": ["n"] },
                           { "type": "lookup", "transfer_function": "t", "control": "noise",
                             "into": { "red": "red", "alpha": "opacity" } },
                           { "type": "scale", "channel": "n", "control": "mine" } ] },
    "shell": { "volume": "box", "transform": { "rotate": [30, 0, 0, 1] } }
  },
  "render": { "object": "ball", "transfer_function": "t", "width": 16, "height": 16 }
})js";

Scene Parse(const std::string& text) { return ParseScene(text, "/scenes", "m.json"); }

std::string Replace(std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
}

void ExpectError(const std::string& text, const std::string& message) {
    INFO(text);
    CHECK_THROWS_WITH(Parse(text), Contains("m.json: ") && Contains(message));
}

}  // namespace

TEST_CASE("a scene's filter chain gives what the C++ calls give", "[pipeline]") {
    Context& ctx = test::TestContext();
    const Scene scene = Parse(kModel);
    const Volume got = ModelScene(ctx, scene, "ball");

    // The same passes by hand.
    const auto& src = scene.volumes;
    Volume shell(ctx, src.at("box").geometry);
    shell.set_transform(scene.objects.at("shell").transform);
    Generate(shell, *src.at("box").procedure);
    Volume ball(ctx, src.at("ball").geometry);
    ball.set_transform(scene.objects.at("ball").transform);
    Generate(ball, *src.at("ball").procedure);
    Scale(ball, "geo", ControlVolume::Stored(shell, {"geo"}, ControlVolume::Boundary::kZero));
    Distort(
        ball, "geo",
        ControlVolume::Expressions(
            ctx, Expression::ParseList({"a * sin(y / 3)", "0", "b"}, {"a", "b"}), {1.5f, -0.5f}),
        ControlVolume::Boundary::kClamp, "moved");
    const auto noise = ControlVolume::Procedures(ctx, {scene.controls.at("noise").procedures[0]});
    Materialise(ball, noise, {"n"});
    const DeviceTransferFunction table(ctx, scene.transfer_functions.at("t"));
    Lookup(ball, noise, table,
           {{"alpha", LookupComponent::kOpacity}, {"red", LookupComponent::kRed}});
    Scale(ball, "n", ControlVolume::Stored(ball, {"geo"}));

    const std::vector<std::string> want_channels{"alpha", "geo", "moved", "n", "red"};
    CHECK(got.ChannelNames() == want_channels);
    for (const auto& c : want_channels) {
        INFO("channel " << c);
        const auto want = ball.Download(c);
        VOLART_CHECK_CLOSE(got.Download(c), std::vector<double>(want.begin(), want.end()),
                           (test::Tolerance{0, 0}));
    }
    // The scale by the rotated box's zero-boundary field left some voxels at 0, not all.
    const auto geo = got.Download("geo");
    CHECK(std::count(geo.begin(), geo.end(), 0.0f) > 0);
    CHECK(std::count(geo.begin(), geo.end(), 0.0f) < long(geo.size()));
}

TEST_CASE("a scene's point-wise filters run fused, its temporary channels never stored",
          "[pipeline]") {
    // docs/scene-format.md's example: veins materialised, faded, looked up through a stored
    // control of the object itself, then a distortion (which ends the fused run) and two scales.
    const std::string text = R"js({
      "volumes": { "block": { "procedure": "box", "size": [24, 20, 16], "half_size": [8, 7, 5] } },
      "transfer_functions": { "marble": { "color": [[-1, 0.2, 0.2, 0.3], [1, 1, 0.9, 0.8]],
                                          "opacity": [[-1, 0], [1, 1]] } },
      "controls": {
        "turbulence": { "procedure": "turbulence", "frequency": 0.2, "octaves": 3 },
        "fade": { "expression": "0.5 + 0.5 * sin(z / 4)" },
        "veins_of_marble": { "object": "marble", "channels": "veins" },
        "sway": { "expression": ["sin(z)", "0", "0"] },
        "kept": { "object": "marble", "channels": "kept" }
      },
      "objects": { "marble": {
        "volume": "block",
        "temporary": ["veins", "kept"],
        "filters": [
          { "type": "materialise", "control": "turbulence", "channels": "veins" },
          { "type": "scale", "channel": "veins", "control": "fade" },
          { "type": "lookup", "transfer_function": "marble", "control": "veins_of_marble",
            "into": { "red": "red", "green": "green", "blue": "blue" } },
          { "type": "materialise", "control": "fade", "channels": "kept" },
          { "type": "distort", "channel": "red", "control": "sway" },
          { "type": "scale", "channel": "blue", "control": "kept" },
          { "type": "scale", "channel": "green", "control": "fade" }
        ] } },
      "render": { "object": "marble", "transfer_function": "marble", "width": 8, "height": 8 }
    })js";
    Context& ctx = test::TestContext();
    const Scene scene = Parse(text);
    const bool saved = ctx.fuse_filters();
    TransferStats before = ctx.stats();
    ctx.set_fuse_filters(false);
    const Volume alone = ModelScene(ctx, scene, "marble");
    const std::uint64_t alone_launches = ctx.stats().kernel_launches - before.kernel_launches;
    ctx.set_fuse_filters(true);
    before = ctx.stats();
    const Volume fused = ModelScene(ctx, scene, "marble");
    const std::uint64_t fused_launches = ctx.stats().kernel_launches - before.kernel_launches;
    ctx.set_fuse_filters(saved);
    // The box, the first four filters as one kernel, the distortion, the last two as one.
    CHECK(fused_launches == 4);
    CHECK(alone_launches == 8);
    // Both temporaries are gone: veins was never stored, kept (read after the distortion) was.
    const std::vector<std::string> want_channels{"blue", "geo", "green", "red"};
    CHECK(fused.ChannelNames() == want_channels);
    CHECK(alone.ChannelNames() == want_channels);
    for (const auto& c : want_channels) {
        INFO("channel " << c);
        const auto want = alone.Download(c);
        VOLART_CHECK_CLOSE(fused.Download(c), std::vector<double>(want.begin(), want.end()),
                           (test::Tolerance{1e-6, 1e-6}));
    }
}

TEST_CASE("a control volume reading an object that needs it is a cycle", "[error]") {
    const std::string cyclic = Replace(
        kModel, R"js("shell": { "volume": "box", "transform": { "rotate": [30, 0, 0, 1] } })js",
        R"js("shell": { "volume": "box", "filters": [ { "type": "scale", "control": "mine" } ] })js");
    CHECK_THROWS_WITH(ModelScene(test::TestContext(), Parse(cyclic), "ball"),
                      Contains("objects ball -> shell -> ball"));
    CHECK_THROWS_WITH(ModelScene(test::TestContext(), Parse(kModel), "nope"),
                      Contains("no object named 'nope' (the scene has: ball, shell)"));
}

TEST_CASE("bad control volumes and filters name the key path", "[error]") {
    const std::string ball = R"js("ball": { "volume": "ball", )js";
    ExpectError(Replace(kModel, ball, ball + R"js("temporary": "n", )js"),
                "objects.ball.temporary: expected an array");
    ExpectError(Replace(kModel, ball, ball + R"js("temporary": ["n", ""], )js"),
                "objects.ball.temporary[1]: expected a channel name");
    ExpectError(Replace(kModel, ball, ball + R"js("temporary": ["n", "nn"], )js"),
                "objects.ball.temporary[1]: 'nn' is named by none of the object's filters");
    ExpectError(Replace(kModel, R"js("a * sin(y / 3)")js", R"js("a * sine(y / 3)")js"),
                "controls.wave.expression[0]: col 5: unknown function 'sine'");
    ExpectError(Replace(kModel, R"js("a * sin(y / 3)")js", R"js("c * sin(y / 3)")js"),
                "controls.wave.expression[0]: col 1: unknown name 'c'");
    ExpectError(Replace(kModel, R"js("procedure": "noise", "frequency")js",
                        R"js("procedure": "noise", "radius")js"),
                "controls.noise.radius: unknown key");
    ExpectError(Replace(kModel, R"js("object": "shell")js", R"js("object": "shel")js"),
                "controls.boxed.object: no object named 'shel'");
    ExpectError(Replace(kModel, R"js("boundary": "zero")js", R"js("boundary": "wrap")js"),
                "controls.boxed.boundary: unknown value 'wrap'");
    ExpectError(Replace(kModel, R"js("control": "wave")js", R"js("control": "noise")js"),
                "objects.ball.filters[1].control: control volume 'noise' has 1 components, this "
                "filter needs 3");
    ExpectError(Replace(kModel, R"js("control": "boxed")js", R"js("control": "wave")js"),
                "filters[0].control: control volume 'wave' has 3 components, this filter needs 1");
    ExpectError(Replace(kModel, R"js("control": "boxed")js", R"js("control": "nothing")js"),
                "objects.ball.filters[0].control: no control volume named 'nothing'");
    ExpectError(Replace(kModel, R"js("channels": ["n"])js", R"js("channels": ["n", "m"])js"),
                "filters[2].control: control volume 'noise' has 1 components, this filter needs 2");
    ExpectError(Replace(kModel, R"js("alpha": "opacity")js", R"js("alpha": "alpha")js"),
                "objects.ball.filters[3].into.alpha: unknown value 'alpha'");
    ExpectError(Replace(kModel, R"js("type": "scale", "channel": "geo")js",
                        R"js("type": "smear", "channel": "geo")js"),
                "objects.ball.filters[0].type: unknown value 'smear'");
    ExpectError(Replace(kModel, R"js({ "procedure": "noise", "frequency": 0.3 })js",
                        R"js({ "procedure": "noise", "object": "ball" })js"),
                "controls.noise: a control volume needs exactly one of");
    ExpectError(Replace(kModel, R"js("channels": "geo")js", R"js("channels": [])js"),
                "controls.mine.channels: expected 1 to 4 channel names");
}

namespace {

// Two classified balls combined by CVG, and a stroke volume, in a scene.
const char* const kCvg = R"js({
  "volumes": { "ball": { "procedure": "sphere", "size": [16, 16, 16], "radius": 5 },
               "blank": { "procedure": "constant", "value": 0, "size": [16, 16, 16] } },
  "transfer_functions": { "t": { "color": [[0, 1, 0.5, 0.2], [5, 0.2, 0.5, 1]],
                                 "opacity": [[-1, 0], [0, 0.8], [5, 1]] } },
  "objects": {
    "a": { "volume": "ball", "filters": [ { "type": "lookup", "transfer_function": "t" } ] },
    "b": { "volume": "ball", "transform": { "translate": [4, 0, 0] },
           "filters": [ { "type": "lookup", "transfer_function": "t" } ] },
    "s": { "volume": "blank",
           "filters": [ { "type": "stroke", "radius": 1.5, "spacing": 3, "density": 0.7,
                          "density_control": "ball", "value": 5, "seed": 3 },
                        { "type": "lookup", "transfer_function": "t" } ] },
    "both": { "cvg": ["difference", ["union", "a", "b"], "s"], "evaluation": "deferred",
              "grid": { "spacing": 1 } },
    "solid": { "cvg": ["difference", ["union", "a", "b"], "s"], "grid": { "spacing": 1 } }
  },
  "controls": { "ball": { "object": "a", "channels": "opacity" } },
  "render": { "object": "both", "mode": "dvr", "classification": "pre", "width": 24,
              "height": 24, "normal_channel": "opacity" }
})js";

}  // namespace

TEST_CASE("scene CVG objects and strokes give what the C++ calls give", "[pipeline]") {
    Context& ctx = test::TestContext();
    const Scene scene = Parse(kCvg);
    // The stroke volume, by hand.
    const auto& blank = scene.volumes.at("blank");
    Volume s(ctx, blank.geometry);
    Generate(s, *blank.procedure);
    Volume a(ctx, scene.volumes.at("ball").geometry);
    Generate(a, *scene.volumes.at("ball").procedure);
    const DeviceTransferFunction table(ctx, scene.transfer_functions.at("t"));
    Classify(a, table);
    StrokeSettings settings = scene.objects.at("s").filters[0].stroke;
    settings.density_control = ControlVolume::Stored(a, {"opacity"});
    Stroke(s, "geo", settings);
    const Volume got = ModelScene(ctx, scene, "s");
    const auto want = s.Download("geo");
    VOLART_CHECK_CLOSE(got.Download("geo"), std::vector<double>(want.begin(), want.end()),
                       (test::Tolerance{0, 0}));

    // The deferred object is modelled by materialising its term: the materialised object's twin.
    const Volume deferred = ModelScene(ctx, scene, "both");
    const Volume materialised = ModelScene(ctx, scene, "solid");
    CHECK(deferred.geometry().size == materialised.geometry().size);
    for (const char* c : {"geo", "opacity", "red", "green", "blue"}) {
        INFO("channel " << c);
        const auto m = materialised.Download(c);
        VOLART_CHECK_CLOSE(deferred.Download(c), std::vector<double>(m.begin(), m.end()),
                           (test::Tolerance{0, 0}));
    }
    const auto opacity = materialised.Download("opacity");
    CHECK(*std::max_element(opacity.begin(), opacity.end()) > 0.5f);  // something is left

    // Rendering the deferred object and its materialised twin: close (interpolation before and
    // after combining differ, docs/cvg.md).
    const ImageBuffers deferred_image = RenderScene(ctx, scene);
    Scene twin = scene;
    twin.render_object = "solid";
    const ImageBuffers twin_image = RenderScene(ctx, twin);
    const auto d = deferred_image.Download(BufferKind::kColor);
    const auto t = twin_image.Download(BufferKind::kColor);
    REQUIRE(d.size() == t.size());
    double mean = 0;
    for (std::size_t i = 0; i < d.size(); ++i) mean += std::abs(d[i] - t[i]);
    mean /= double(d.size());
    CHECK(mean < 0.02);
}

TEST_CASE("bad CVG objects and stroke filters name the key path", "[error]") {
    const auto error = [](const std::string& text, const std::string& message) {
        INFO(text);
        CHECK_THROWS_WITH(ParseScene(text, "/scenes", "c.json"),
                          Contains("c.json: ") && Contains(message));
    };
    error(Replace(kCvg, R"js(["union", "a", "b"], "s"], "evaluation")js",
                  R"js(["union", "a", "c"], "s"], "evaluation")js"),
          "objects.both.cvg[1][2]: no object named 'c'");
    error(Replace(kCvg, R"js(["union", "a", "b"], "s"], "evaluation")js",
                  R"js(["onion", "a", "b"], "s"], "evaluation")js"),
          "objects.both.cvg[1][0]: unknown value 'onion'");
    error(Replace(kCvg, R"js("evaluation": "deferred",)js",
                  R"js("evaluation": "deferred", "filters": [],)js"),
          "objects.both.filters: a deferred CVG object has no voxels to filter");
    error(Replace(kCvg, R"js("classification": "pre")js", R"js("classification": "post")js"),
          "render: a deferred CVG object renders with mode 'dvr' and classification 'pre'");
    error(Replace(kCvg, R"js("grid": { "spacing": 1 } },)js",
                  R"js("grid": { "size": [4, 4, 4] } },)js"),
          "objects.both.grid: a grid with 'size' needs 'spacing' and 'origin' too");
    error(Replace(kCvg, R"js("density": 0.7)js", R"js("density": 0.7, "shape": "cube")js"),
          "objects.s.filters[0].shape: unknown value 'cube'");
    error(Replace(kCvg, R"js("density_control": "ball")js", R"js("density_control": "none")js"),
          "objects.s.filters[0].density_control: no control volume named 'none'");
    error(Replace(kCvg, R"js("seed": 3)js", R"js("seed": 3, "min_value": 2, "max_value": 1)js"),
          "objects.s.filters[0]: min_value is above max_value");
    // A leaf without the classified channels fails when the scene runs, naming object and channel.
    const Scene unclassified = Parse(Replace(
        kCvg,
        R"js("a": { "volume": "ball", "filters": [ { "type": "lookup", "transfer_function": "t" } ] },)js",
        R"js("a": { "volume": "ball" },)js"));
    CHECK_THROWS_WITH(ModelScene(test::TestContext(), unclassified, "solid"), Contains("'a'"));
}
