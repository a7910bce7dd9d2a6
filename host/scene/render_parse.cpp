// Scene-file parsers of the rendering space: render.filters (one table entry per filter kind, its
// keys beside it), render.image_plane and render.rays. The library checks the values again when it
// renders; the messages then name the filter's index.
#include "host/scene/render_parse.hpp"

#include <functional>
#include <map>

namespace volart::detail {
namespace {

using Resolve = std::function<ControlVolume(const std::string&)>;

std::optional<glm::vec3> OptionalVec(const Node& n, const char* key) {
    if (auto v = n.Get(key)) return v->Vec<3>();
    return std::nullopt;
}

ScaleTarget Target(const Node& n) {
    if (auto v = n.Get("target"))
        return v->Choice<ScaleTarget>({{"opacity", ScaleTarget::kOpacity}, {"color", ScaleTarget::kColor}});
    return ScaleTarget::kOpacity;
}

// A filter kind: its keys (besides "type") and how its filter is made from a node.
struct Kind {
    const char* name;
    std::vector<std::string> keys;
    std::function<RenderFilter(const Node&, const Resolve&)> make;
};

const std::vector<Kind>& Kinds() {
    static const std::vector<Kind> kKinds = {
        {"depth_cue", {"near", "far", "amount", "desaturation", "exponent", "color"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             DepthCue f;
             if (auto v = n.Get("near")) f.near = v->Float(0, 1e9);
             if (auto v = n.Get("far")) f.far = v->Float(0, 1e9);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             if (auto v = n.Get("desaturation")) f.desaturation = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             if (auto v = n.Get("color")) f.color = v->Color();
             return f;
         }},
        {"boundary", {"constant", "scale", "exponent", "gradient_scale"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             BoundaryEnhance f;
             if (auto v = n.Get("constant")) f.constant = v->Float(0, 1e6);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1e6);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             if (auto v = n.Get("gradient_scale")) f.gradient_scale = v->Float(0, 1e9);
             return f;
         }},
        {"silhouette", {"constant", "scale", "exponent"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             SilhouetteEnhance f;
             if (auto v = n.Get("constant")) f.constant = v->Float(0, 1e6);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1e6);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"oriented_fade", {"direction", "amount", "exponent"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             OrientedFade f;
             f.direction = OptionalVec(n, "direction");
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"distance_color", {"color", "near", "far", "scale", "exponent"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             DistanceColor f;
             if (auto v = n.Get("color")) f.color = v->Color();
             if (auto v = n.Get("near")) f.near = v->Float(0, 1e9);
             if (auto v = n.Get("far")) f.far = v->Float(0, 1e9);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"tone", {"warm", "cool", "alpha", "beta"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             ToneShading f;
             if (auto v = n.Get("warm")) f.warm = v->Color();
             if (auto v = n.Get("cool")) f.cool = v->Color();
             if (auto v = n.Get("alpha")) f.alpha = v->Float(0, 10);
             if (auto v = n.Get("beta")) f.beta = v->Float(0, 10);
             return f;
         }},
        {"control", {"control", "target", "amount"},
         [](const Node& n, const Resolve& resolve) -> RenderFilter {
             ControlScale f{resolve(n.At("control").String())};
             f.target = Target(n);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             return f;
         }},
        {"expression", {"expression", "parameters", "target", "amount"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             ExpressionScale f;
             std::vector<std::string> names;
             if (auto params = n.Get("parameters")) {
                 for (const auto& [name, v] : params->Items()) {
                     names.push_back(name);
                     f.parameters.push_back(v.Float());
                 }
             }
             const Node e = n.At("expression");
             std::vector<Node> texts = e.value().is_string() ? std::vector<Node>{e} : e.Array();
             for (const Node& t : texts) {
                 try {
                     f.expressions.push_back(ParseRenderExpression(t.String(), names));
                 } catch (const InvalidArgument& ex) {
                     t.Fail(ex.what());
                 }
             }
             f.target = Target(n);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             return f;
         }},
        {"tf2d", {"widgets", "value_range", "gradient_max", "value_bins", "gradient_bins"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             TransferFunction2D f;
             const glm::vec2 range = n.At("value_range").Vec<2>();
             f.value_min = range.x;
             f.value_max = range.y;
             f.gradient_max = n.At("gradient_max").Float(1e-9, 1e12);
             if (auto v = n.Get("value_bins")) f.value_bins = v->Int(2, 4096);
             if (auto v = n.Get("gradient_bins")) f.gradient_bins = v->Int(2, 1024);
             for (const Node& w : n.At("widgets").Array()) {
                 w.Object({"value", "gradient", "color", "opacity", "softness"});
                 TransferFunction2D::Widget g;
                 const glm::vec2 v = w.At("value").Vec<2>(), gr = w.At("gradient").Vec<2>();
                 g.value_min = v.x;
                 g.value_max = v.y;
                 g.gradient_min = gr.x;
                 g.gradient_max = gr.y;
                 if (auto c = w.Get("color")) g.color = c->Color();
                 if (auto o = w.Get("opacity")) g.opacity = o->Float(0, 1);
                 if (auto o = w.Get("softness")) g.softness = o->Float(0, 1);
                 f.widgets.push_back(g);
             }
             return f;
         }},
        {"hypertexture",
         {"kind", "distance", "reach", "frequency", "octaves", "lacunarity", "noise_gain",
          "amplitude", "bias", "gain", "density", "displacement", "up", "color_inner",
          "color_outer"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             Hypertexture h;
             h.kind = n.At("kind").Choice<Hypertexture::Kind>({{"shell", Hypertexture::Kind::kShell},
                                                               {"melt", Hypertexture::Kind::kMelt},
                                                               {"fire", Hypertexture::Kind::kFire}});
             if (auto v = n.Get("distance")) h.distance_channel = v->String();
             if (auto v = n.Get("reach")) h.reach = v->Float(1e-6, 1e6);
             if (auto v = n.Get("frequency")) h.frequency = v->Float(1e-9, 1e6);
             if (auto v = n.Get("octaves")) h.octaves = v->Int(1, 16);
             if (auto v = n.Get("lacunarity")) h.lacunarity = v->Float(1e-3, 100);
             if (auto v = n.Get("noise_gain")) h.noise_gain = v->Float(1e-3, 10);
             if (auto v = n.Get("amplitude")) h.amplitude = v->Float(0, 100);
             if (auto v = n.Get("bias")) h.bias = v->Float(1e-3, 0.999);
             if (auto v = n.Get("gain")) h.gain = v->Float(1e-3, 0.999);
             if (auto v = n.Get("density")) h.density = v->Float(0, 1);
             if (auto v = n.Get("displacement")) h.displacement = v->Float(0, 1e6);
             if (auto v = n.Get("up")) {
                 h.up = v->Vec<3>();
                 if (glm::length(h.up) == 0.0f) v->Fail("must be non-zero");
             }
             if (auto v = n.Get("color_inner")) h.color_inner = v->Color();
             if (auto v = n.Get("color_outer")) h.color_outer = v->Color();
             return h;
         }},
        {"clip_plane", {"point", "normal", "thickness"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             ClipPlane f;
             f.point = n.At("point").Vec<3>();
             f.normal = n.At("normal").Vec<3>();
             if (glm::length(f.normal) == 0.0f) n.At("normal").Fail("must be non-zero");
             if (auto v = n.Get("thickness")) f.thickness = v->Float(0, 1e9);
             return f;
         }},
        {"crop_box", {"min", "max", "thickness"},
         [](const Node& n, const Resolve&) -> RenderFilter {
             CropBox f;
             f.min = n.At("min").Vec<3>();
             f.max = n.At("max").Vec<3>();
             if (auto v = n.Get("thickness")) f.thickness = v->Float(0, 1e9);
             return f;
         }},
        {"displace", {"control", "amount"},
         [](const Node& n, const Resolve& resolve) -> RenderFilter {
             Displace f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             return f;
         }},
        {"normal_distort", {"control", "amount"},
         [](const Node& n, const Resolve& resolve) -> RenderFilter {
             NormalDistort f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             return f;
         }},
        {"bump", {"control", "amount", "step"},
         [](const Node& n, const Resolve& resolve) -> RenderFilter {
             Bump f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             if (auto v = n.Get("step")) f.step = v->Float(0, 1e9);
             return f;
         }},
    };
    return kKinds;
}

}  // namespace

RenderFilterSpec ParseRenderFilter(const Node& n) {
    const Kind* kind = &TypedEntry(n, Kinds(), "filter");
    RenderFilterSpec spec;
    spec.kind = kind->name;
    if (auto c = n.Get("control")) spec.controls.push_back(c->String());
    // Parse now (errors at load time, with key paths), make again when rendering: the node's
    // JSON is kept by value, so the spec outlives the document.
    const json value = n.value();
    const std::string path = n.path(), origin = n.origin();
    const auto make = kind->make;
    const Resolve check = [&](const std::string&) -> ControlVolume {
        throw std::logic_error("resolved later");
    };
    if (spec.controls.empty()) make(n, check);
    spec.make = [value, path, origin, make](const Resolve& resolve) {
        return make(Node(value, path, origin), resolve);
    };
    return spec;
}

ImagePlane ParseImagePlane(const Node& n) {
    n.Object({"shape", "rays", "vertical", "columns", "points"});
    ImagePlane p;
    p.shape = n.At("shape").Choice<ImagePlane::Shape>({{"flat", ImagePlane::Shape::kFlat},
                                                       {"curve", ImagePlane::Shape::kCurve},
                                                       {"patch", ImagePlane::Shape::kPatch}});
    if (auto v = n.Get("rays"))
        p.rays = v->Choice<ImagePlane::Rays>(
            {{"from_eye", ImagePlane::Rays::kFromEye}, {"along_normal", ImagePlane::Rays::kAlongNormal}});
    if (auto v = n.Get("vertical")) p.vertical = v->Bool();
    if (p.shape == ImagePlane::Shape::kPatch) p.columns = n.At("columns").Int(2, 8);
    if (p.shape == ImagePlane::Shape::kFlat) return p;
    for (const Node& e : n.At("points").Array()) {
        if (p.shape == ImagePlane::Shape::kCurve) {
            const glm::vec2 q = e.Vec<2>();
            p.points.push_back({q.x, q.y, 0.0f});
        } else {
            p.points.push_back(e.Vec<3>());
        }
    }
    return p;
}

NprShading ParseNpr(const Node& n) {
    n.Object({"style", "spacing", "length", "width", "darkness", "wobble", "angle", "density",
              "light", "layers", "direction", "world_direction", "paper", "ink", "grain", "ids"});
    NprShading p;
    p.style = n.At("style").Choice<NprShading::Style>(
        {{"pencil", NprShading::Style::kPencil}, {"hatching", NprShading::Style::kHatching}});
    if (auto v = n.Get("spacing")) p.spacing = v->Float(1, 64);
    if (auto v = n.Get("length")) p.length = v->Float(0.5, 256);
    if (auto v = n.Get("width")) p.width = v->Float(0.25, 32);
    if (auto v = n.Get("darkness")) p.darkness = v->Float(0, 1);
    if (auto v = n.Get("wobble")) p.wobble = v->Float(0, 0.5);
    if (auto v = n.Get("angle")) p.angle = v->Float(-3600, 3600);
    if (auto v = n.Get("density")) p.density = v->Float(0, 4);
    if (auto v = n.Get("light")) p.light = v->Float(0, 1);
    if (auto v = n.Get("layers")) p.layers = v->Int(1, NprShading::kMaxLayers);
    if (auto v = n.Get("direction"))
        p.direction = v->Choice<NprShading::Direction>(
            {{"normal", NprShading::Direction::kNormal}, {"world", NprShading::Direction::kWorld}});
    if (auto v = n.Get("world_direction")) {
        p.world_direction = v->Vec<3>();
        if (glm::length(p.world_direction) == 0.0f) v->Fail("must be non-zero");
    }
    if (p.direction != NprShading::Direction::kWorld && n.Has("world_direction"))
        n.At("world_direction").Fail("needs \"direction\": \"world\"");
    if (auto v = n.Get("paper")) p.paper = v->Color();
    if (auto v = n.Get("ink")) p.ink = v->Color();
    if (auto v = n.Get("grain")) p.grain = v->Float(0, 1);
    if (auto v = n.Get("ids"))
        for (const Node& e : v->Array()) p.ids.push_back(e.Int(0, 31));
    return p;
}

RaySet ParseRaySet(const Node& n) {
    n.Object({"set", "fraction", "count", "footprint"});
    RaySet r;
    r.kind = n.At("set").Choice<RaySet::Kind>({{"pixels", RaySet::Kind::kPixels},
                                               {"random_pixels", RaySet::Kind::kRandomPixels},
                                               {"random_points", RaySet::Kind::kRandomPoints}});
    if (auto v = n.Get("fraction")) r.fraction = v->Float(1e-6, 1);
    if (r.kind == RaySet::Kind::kRandomPoints) r.count = n.At("count").Int(1, RaySet::kMaxPoints);
    if (auto v = n.Get("footprint")) r.footprint = v->Float(0, 256);
    return r;
}

}  // namespace volart::detail
