// Scene files: what they mean, and bad ones rejected with the key path of the problem.
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/image.hpp"
#include "volart/scene.hpp"

using namespace volart;
using Catch::Matchers::Contains;

namespace {

const char* const kGood = R"({
  "volumes": { "ball": { "procedure": "sphere", "size": [8, 8, 8], "radius": 3 },
               "ct": { "file": "data/head.nrrd" } },
  "transfer_functions": { "t": { "color": [[0, 1, 1, 1]], "opacity": [[0, 0], [1, 1]] } },
  "objects": { "b": { "volume": "ball", "transform": { "translate": [1, 2, 3] },
                      "filters": [ { "type": "lookup", "transfer_function": "t" } ] },
               "c": { "volume": "ct" } },
  "render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16 },
  "lights": [ { "type": "directional", "direction": [0, 0, -1] },
              { "type": "point", "position": [5, 5, 5], "intensity": 0.5 } ]
})";

Scene Parse(const std::string& text) { return ParseScene(text, "/scenes", "s.json"); }

void ExpectError(const std::string& text, const std::string& message) {
    INFO(text);
    CHECK_THROWS_WITH(Parse(text), Contains("s.json: ") && Contains(message));
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a scene file describes sources, objects, filters, render and lights", "[pipeline]") {
    const Scene s = Parse(kGood);
    REQUIRE(s.volumes.size() == 2);
    CHECK(s.volumes.at("ct").file == std::filesystem::path("/scenes/data/head.nrrd"));
    REQUIRE(s.volumes.at("ball").procedure);
    CHECK(s.volumes.at("ball").procedure->radius == 3.0f);
    CHECK(s.objects.at("b").transform[3][1] == 2.0f);
    REQUIRE(s.objects.at("b").filters.size() == 1);
    CHECK(s.render_object == "b");
    CHECK(s.settings.width == 32);
    CHECK(s.settings.height == 16);
    REQUIRE(s.settings.lights.size() == 2);
    CHECK(s.settings.lights[1].type == Light::Type::kPoint);
    CHECK(s.settings.lights[1].intensity == 0.5f);
    CHECK(s.camera.framing);
}

TEST_CASE("bad scene files name the key path of the problem", "[error]") {
    ExpectError("{", "not valid JSON");
    // A number no double holds is named by its key path (nlohmann throws out_of_range there).
    ExpectError(Replace(kGood, R"("width": 32)", R"("width": 1e400)"),
                "render.width: a number beyond the range of a double");
    ExpectError(Replace(kGood, R"("position": [5, 5, 5])", R"("position": [5, -1e999, 5])"),
                "lights[1].position[1]: a number beyond the range of a double");
    CHECK_THROWS_AS(ParseProcedureJson(R"({"procedure": "sphere", "radius": 1e400})", "--procedure"),
                    InvalidArgument);
    CHECK_THROWS_WITH(ParseProcedureJson(R"({"procedure": "sphere", "radius": 1e400})", "--procedure"),
                      Contains("--procedure: radius: a number beyond the range of a double"));
    ExpectError(Replace(kGood, R"("direction": [0, 0, -1])", R"("direction": [0, 1])"),
                "lights[0].direction: expected 3 numbers");
    ExpectError(Replace(kGood, R"("position": [5, 5, 5])", R"("position": [5, "a", 5])"),
                "lights[1].position: expected 3 numbers");
    ExpectError(Replace(kGood, R"("width": 32)", R"("width": 0)"),
                "render.width: expected an integer in [1, 16384]");
    ExpectError(Replace(kGood, R"("width": 32)", R"("widht": 32)"), "render.widht: unknown key");
    ExpectError(Replace(kGood, R"("object": "b")", R"("object": "nope")"),
                "render.object: no object named 'nope'");
    ExpectError(Replace(kGood, R"("volume": "ball")", R"("volume": "nope")"),
                "objects.b.volume: no volume named 'nope'");
    ExpectError(Replace(kGood, R"("radius": 3)", R"("radius": -3)"), "volumes.ball.radius");
    ExpectError(Replace(kGood, R"([0, 0], [1, 1])", R"([0, 0], [1, 2])"),
                "transfer_functions.t.opacity[1]: opacity must be in [0, 1]");
    ExpectError(Replace(kGood, R"([0, 0], [1, 1])", R"([1, 0], [0, 1])"),
                "transfer_functions.t.opacity[1]: values must not decrease");
    ExpectError(Replace(kGood, R"("type": "point")", R"("type": "spot")"),
                "lights[1].type: unknown value 'spot' (expected one of: directional, point)");
    ExpectError(
        Replace(kGood, R"("transfer_function": "t" } ])", R"("transfer_function": "u" } ])"),
        "objects.b.filters[0].transfer_function: no transfer function named 'u'");
    ExpectError(Replace(kGood, R"("size": [8, 8, 8])", R"("size": [8, 0, 8])"),
                "volumes.ball.size[1]: expected an integer in [1, 4096]");
    ExpectError(Replace(kGood, R"(, "transfer_function": "t", "width")", R"(, "width")"),
                "render: DVR with post-classification needs 'transfer_function'");
    ExpectError(R"({"volumes": {}, "objects": {}})", "(top level): missing key 'render'");
    const std::string render =
        R"("render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16 })";
    auto with_render = [&](const std::string& r) { return Replace(kGood, render, r); };
    ExpectError(with_render(R"("render": { "object": "b", "mode": "iso" })"),
                "render: mode 'iso' needs 'iso'");
    ExpectError(with_render(R"("render": { "object": "b", "mode": "mip" })"),
                "render: MIP needs 'transfer_function'");
    ExpectError(
        with_render(
            R"("render": { "object": "b", "mode": "iso", "iso": 1, "classification": "pre" })"),
        "render.classification: 'pre' applies to mode 'dvr' only");
    ExpectError(
        with_render(
            R"("render": { "object": "b", "classification": "pre", "transfer_function": "t" })"),
        "render.transfer_function: pre-classified DVR takes colour from the object's lookup");
    ExpectError(
        Replace(kGood, R"("transform": { "translate": [1, 2, 3] })",
                R"("transform": { "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]] })"),
        "objects.b.transform.matrix[3]: the last row of an affine transform must be [0, 0, 0, 1]");
    ExpectError(Replace(kGood, R"("transform": { "translate": [1, 2, 3] })",
                        R"("transform": { "matrix": [[1,0,0,0],[0,1,0,0],[0,0,0,0],[0,0,0,1]] })"),
                "objects.b.transform.matrix: the matrix is singular");
    const std::string lights = R"("lights": [)";
    ExpectError(
        Replace(
            kGood, lights,
            R"("camera": { "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 1] }, "lights": [)"),
        "camera: 'up' is parallel to the viewing direction");
    ExpectError(Replace(kGood, lights, R"("camera": { "azimuth": 10, "height": 3 }, "lights": [)"),
                "camera.height: needs 'eye' and 'target'");
    ExpectError(Replace(kGood, lights, R"("output": { "png": false, "exr": false }, "lights": [)"),
                "output: png and exr are both false");
}

TEST_CASE("a scene whose volume file is missing fails at render time naming the file", "[error]") {
    Scene s = Parse(kGood);
    s.render_object = "c";
    Context ctx("cpu");
    CHECK_THROWS_WITH(RenderScene(ctx, s), Contains("/scenes/data/head.nrrd"));
    CHECK_THROWS_AS(LoadScene("/no/such/scene.json"), IoError);
}

TEST_CASE("render filters image planes and ray sets in scene files", "[pipeline]") {
    const std::string render =
        R"("render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16 })";
    const std::string with = Replace(
        kGood, render,
        R"js("controls": { "wave": { "expression": "0.5 + 0.5 * sin(x)" } },
           "render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16,
             "filters": [ { "type": "depth_cue", "amount": 0.5 },
                          { "type": "control", "control": "wave", "target": "opacity" },
                          { "type": "clip_plane", "point": [0, 0, 0], "normal": [1, 0, 0] } ],
             "image_plane": { "shape": "curve", "points": [[-0.3, 1], [0, 0.9], [0.3, 1]] },
             "rays": { "set": "random_pixels", "fraction": 0.5 } })js");
    const Scene s = Parse(with);
    REQUIRE(s.render_filters.size() == 3);
    CHECK(s.render_filters[1].kind == "control");
    CHECK(s.render_filters[1].controls == std::vector<std::string>{"wave"});
    CHECK(s.settings.image_plane.shape == ImagePlane::Shape::kCurve);
    CHECK(s.settings.image_plane.points.size() == 3);
    CHECK(s.settings.rays.kind == RaySet::Kind::kRandomPixels);
    // The filters are made, with their control volume, when the scene renders.
    Context& ctx = test::TestContext();
    const ImageBuffers img = RenderScene(ctx, s);
    CHECK(img.width() == 32);
}

TEST_CASE("macro-filters expand by name into their filters, passing attributes on",
          "[pipeline]") {
    const std::string text = Replace(
        Replace(kGood, R"("render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16 })",
                R"("render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16, )"
                R"("filters": [ { "type": "depth_cue" }, { "type": "ink" }, { "type": "ink" } ] })"),
        R"("lights": [)",
        R"("macros": { "ink": [ { "type": "npr_shade", "into": "light" }, { "type": "shade2" } ], )"
        R"("shade2": [ { "type": "expression", "expression": "1 - light", "target": "attribute", )"
        R"("into": "dark" }, { "type": "texture", "pattern": "rings", "target": "ink", )"
        R"("density_from": "dark" } ] }, "lights": [)");
    const Scene scene = Parse(text);
    std::vector<std::string> kinds;
    for (const auto& f : scene.render_filters) kinds.push_back(f.kind);
    CHECK(kinds == std::vector<std::string>{"depth_cue", "npr_shade", "expression", "texture",
                                            "npr_shade", "expression", "texture"});
    const auto none = [](const std::string&) -> ControlVolume { throw std::logic_error("none"); };
    const RenderFilter intensity = scene.render_filters[1].make(none);
    const RenderFilter dark = scene.render_filters[2].make(none);
    const RenderFilter ink = scene.render_filters[3].make(none);
    CHECK(std::get<NprIntensity>(intensity).into == 0);
    CHECK(std::get<ExpressionScale>(dark).into == 1);
    CHECK(std::get<ExpressionScale>(dark).attribute_inputs == std::vector<int>{0});
    CHECK(std::get<SolidTexture>(ink).density_attribute == 1);
    // The second use writes the same slots.
    CHECK(std::get<NprIntensity>(scene.render_filters[4].make(none)).into == 0);
}

TEST_CASE("the image stage runs its passes over the rendered buffers", "[pipeline]") {
    const std::string with = Replace(
        kGood, R"("lights": [)",
        R"("image": [ { "type": "outline", "color": [1, 0, 0], "width": 2 } ], "lights": [)");
    const Scene s = Parse(with);
    REQUIRE(s.image.size() == 1);
    CHECK(std::get<Outline>(s.image[0]).width == 2);
    Context& ctx = test::TestContext();
    const ImageBuffers plain = RenderScene(ctx, Parse(kGood)), lined = RenderScene(ctx, s);
    CHECK(lined.Has(BufferKind::kId));  // rendered for the pass though render.buffers omits it
    const auto a = plain.Download(BufferKind::kColor), b = lined.Download(BufferKind::kColor);
    std::size_t red = 0;
    for (std::size_t i = 0; i < a.size(); i += 4)
        red += a[i] != b[i] && b[i] == 1.0f && b[i + 1] == 0.0f && b[i + 2] == 0.0f;
    CHECK(red > 0);
}

TEST_CASE("an image stage over an EXR gives what the scene's own image stage gives", "[pipeline]") {
    // 2+D restyling: the render's EXR read back and repainted equals rendering with the passes.
    const std::string passes =
        R"([ { "type": "depth_curvature", "spacing": 2 },
             { "type": "repaint", "style": "pen_and_ink", "spacing": 2, "length": 8 },
             { "type": "outline", "ids": false } ])";
    const std::string with =
        Replace(kGood, R"("lights": [)", R"("image": )" + passes + R"(, "lights": [)");
    Context& ctx = test::TestContext();
    const ImageBuffers direct = RenderScene(ctx, Parse(with));
    Scene plain = Parse(kGood);
    plain.settings.buffers = {BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                              BufferKind::kShade};
    test::TempDir dir;
    WriteExr(dir / "plain.exr", RenderScene(ctx, plain));
    ImageBuffers restyled = ReadExr(ctx, dir / "plain.exr");
    ImageStage stage = ParseImageStage(
        R"({ "image": )" + passes + R"(, "output": { "buffer": "ink" } })", "p.json");
    CHECK(stage.output.png_buffer == BufferKind::kInk);
    CHECK(ParseImageStage(R"({ "image": )" + passes + "}", "p.json").output.name.empty());
    ApplyImagePasses(restyled, stage.passes);
    CHECK(restyled.Download(BufferKind::kColor) == direct.Download(BufferKind::kColor));
    CHECK(restyled.Download(BufferKind::kInk) == direct.Download(BufferKind::kInk));
    CHECK_THROWS_WITH(WriteOutputs(stage.output, restyled, dir.path()), Contains("output.name"));
    stage.output.name = "restyled";
    CHECK(WriteOutputs(stage.output, restyled, dir.path()).size() == 2);
    // A pass's error names the pass and what it needs.
    ImageBuffers bare(ctx, 4, 4);
    bare.Add(BufferKind::kColor);
    CHECK_THROWS_WITH(ApplyImagePasses(bare, stage.passes),
                      Contains("image[0]: depth_curvature: needs the 'depth' buffer"));
    OutputSpec stroke_png;
    stroke_png.png_buffer = BufferKind::kTone;
    CHECK_THROWS_WITH(WriteOutputs(stroke_png, bare, dir.path()),
                      Contains("output.buffer: there is no 'tone' buffer (written by NPR shading"));
    CHECK_THROWS_WITH(ParseImageStage(R"({ "image": [] })", "p.json"),
                      Contains("p.json: image: no passes"));
    CHECK_THROWS_WITH(ParseImageStage(R"({ "image": [], "render": {} })", "p.json"),
                      Contains("render"));
    CHECK_THROWS_WITH(
        ParseImageStage(R"({ "image": )" + passes + R"(, "output": { "buffer": "normal" } })",
                        "p.json"),
        Contains("output.buffer: a PNG shows the colour or a one-channel buffer"));
}

TEST_CASE("bad render filters image planes and ray sets name the key path", "[error]") {
    const std::string render =
        R"("render": { "object": "b", "transfer_function": "t", "width": 32, "height": 16 })";
    auto with = [&](const std::string& extra) {
        return Replace(kGood, render,
                       R"("render": { "object": "b", "transfer_function": "t", "width": 32, )"
                       R"("height": 16, )" + extra + " }");
    };
    ExpectError(with(R"("filters": [ { "type": "blur" } ])"),
                "render.filters[0].type: unknown filter 'blur' (expected one of: depth_cue");
    ExpectError(with(R"("filters": [ { "type": "depth_cue", "amount": 2 } ])"),
                "render.filters[0].amount: expected a number in [0, 1]");
    ExpectError(with(R"("filters": [ { "type": "tone", "warmth": 1 } ])"),
                "render.filters[0].warmth: unknown key");
    ExpectError(with(R"("filters": [ { "type": "bump", "control": "nope" } ])"),
                "render.filters[0].control: no control volume named 'nope'");
    ExpectError(with(R"("filters": [ { "type": "expression", "expression": "ndotl +" } ])"),
                "render.filters[0].expression");
    ExpectError(with(R"("filters": [ { "type": "clip_plane", "point": [0, 0, 0], "normal": [0, 0, 0] } ])"),
                "render.filters[0].normal: must be non-zero");
    ExpectError(with(R"("filters": [ { "type": "hypertexture", "kind": "shell" } ])"),
                "render.filters[0]: needs a 'distance' filter on the rendered object writing "
                "channel 'distance'");
    ExpectError(with(R"("filters": [ { "type": "hypertexture", "kind": "smoke" } ])"),
                "render.filters[0].kind: unknown value 'smoke'");
    ExpectError(with(R"("hypertexture": { "kind": "shell" })"),
                "render.hypertexture: is a render filter now");
    ExpectError(Replace(kGood, R"("lights": [)", R"("image": [ { "type": "sharpen" } ], "lights": [)"),
                "image[0].type: unknown image pass 'sharpen' (expected one of: outline, blur");
    ExpectError(Replace(kGood, R"("lights": [)",
                        R"("image": [ { "type": "blur", "buffer": "nope" } ], "lights": [)"),
                "image[0].buffer: unknown image buffer 'nope'");
    ExpectError(Replace(kGood, R"("lights": [)",
                        R"("image": [ { "type": "outline", "width": 9 } ], "lights": [)"),
                "image[0].width: expected an integer in [1, 8]");
    ExpectError(
        Replace(kGood, R"("lights": [)",
                R"("image": [ { "type": "outline", "near": 50, "far": 20 } ], "lights": [)"),
        "image[0].far: must be beyond near");
    ExpectError(with(R"("image_plane": { "shape": "sphere" })"),
                "render.image_plane.shape: unknown value 'sphere'");
    ExpectError(with(R"("image_plane": { "shape": "patch", "points": [] })"),
                "render.image_plane: missing key 'columns'");
    ExpectError(with(R"("rays": { "set": "random_points" })"), "render.rays: missing key 'count'");
    const auto macro = [&](const std::string& macros, const std::string& filters) {
        return Replace(with(R"("filters": )" + filters), R"("lights": [)",
                       R"("macros": )" + macros + R"(, "lights": [)");
    };
    ExpectError(macro(R"({ "ink": [ { "type": "inkk" } ] })", R"([ { "type": "ink" } ])"),
                "macros.ink[0].type: unknown filter 'inkk'");
    ExpectError(macro(R"({ "a": [ { "type": "b" } ], "b": [ { "type": "a" } ] })",
                      R"([ { "type": "a" } ])"),
                "macros.b[0].type: macro-filter 'a' uses itself (a -> b -> a)");
    ExpectError(macro(R"({ "tone": [] })", R"([])"),
                "macros.tone: a macro-filter may not take the name of a filter kind");
    ExpectError(macro(R"({ "m": [ { "type": "npr_shade", "into": "i" } ] })",
                      R"([ { "type": "m", "amount": 1 } ])"),
                "render.filters[0].amount: unknown key");
    ExpectError(with(R"("filters": [ { "type": "texture", "pattern": "stripes", "target": "ink", )"
                     R"("density_from": "d" } ])"),
                "render.filters[0].density_from: no attribute named 'd' is written by an earlier");
    ExpectError(with(R"("filters": [ { "type": "texture", "pattern": "expression", )"
                     R"("expression": "sin(x" } ])"),
                "render.filters[0].expression: col 6");
    ExpectError(with(R"("filters": [ { "type": "texture", "pattern": "stripes", "paper": [1, 1, 1] } ])"),
                "render.filters[0].paper: needs \"target\": \"ink\"");
    ExpectError(with(R"("filters": [ { "type": "npr_shade", "into": "a" }, )"
                     R"({ "type": "npr_shade", "into": "b" }, { "type": "npr_shade", "into": "c" }, )"
                     R"({ "type": "npr_shade", "into": "d" }, { "type": "npr_shade", "into": "e" } ])"),
                "render.filters[4].into: a render has at most 4 attributes");
    ExpectError(with(R"("filters": [ { "type": "expression", "expression": "1", "into": "a" } ])"),
                "render.filters[0].into: needs \"target\": \"attribute\"");
    ExpectError(with(R"("npr": { "spacing": 3 })"), "render.npr: missing key 'style'");
    ExpectError(with(R"("npr": { "style": "charcoal" })"),
                "render.npr.style: unknown value 'charcoal'");
    ExpectError(with(R"("npr": { "style": "hatching", "layers": 9 })"),
                "render.npr.layers: expected an integer in [1, 4]");
    ExpectError(with(R"("npr": { "style": "pencil", "length": 0 })"),
                "render.npr.length: expected a number in [0.5, 256]");
    ExpectError(with(R"("npr": { "style": "pencil", "world_direction": [0, 0, 1] })"),
                "render.npr.world_direction: needs \"direction\": \"world\"");
    ExpectError(with(R"("npr": { "style": "pencil", "ids": [1, 99] })"),
                "render.npr.ids[1]: expected an integer in [0, 31]");
    ExpectError(with(R"("buffers": ["color", "ink"])"), "'ink' comes from NPR shading");
    ExpectError(with(R"("rays": { "set": "random_pixels", "fraction": 0 })"),
                "render.rays.fraction: expected a number in");
}
