// Scene-file parsers of the rendering space: render.filters (one table entry per filter kind, its
// keys beside it), render.image_plane and render.rays. The library checks the values again when it
// renders; the messages then name the filter's index.
#include "host/scene/render_parse.hpp"

#include <algorithm>
#include <functional>
#include <map>

namespace volart::detail {
namespace {

using Resolve = std::function<ControlVolume(const std::string&)>;

// The slot of attribute `name` that a filter writes ("into"), new or already written.
int WrittenAttribute(const Node& n, RenderAttributes& a) {
    const std::string name = n.String();
    for (std::size_t i = 0; i < a.names.size(); ++i)
        if (a.names[i] == name) return int(i);
    if (a.names.size() >= std::size_t(kAttributes))
        n.Fail("a render has at most " + std::to_string(kAttributes) + " attributes");
    if (name.empty()) n.Fail("expected an attribute name");
    a.names.push_back(name);
    return int(a.names.size() - 1);
}

// The slot of attribute `name` that a filter reads: an earlier filter must write it.
int ReadAttribute(const Node& n, const RenderAttributes& a) {
    const std::string name = n.String();
    for (std::size_t i = 0; i < a.names.size(); ++i)
        if (a.names[i] == name) return int(i);
    n.Fail("no attribute named '" + name + "' is written by an earlier filter (\"into\")");
}

// A render expression with parameters `parameters` (name: value) and the attributes written so
// far, which it may read by name.
struct ParsedExpression {
    std::vector<std::string> names;
    std::vector<float> values;
    std::vector<int> attributes;
};
ParsedExpression ExpressionNames(const Node& n, const RenderAttributes& a) {
    ParsedExpression e;
    if (auto params = n.Get("parameters")) {
        for (const auto& [name, v] : params->Items()) {
            e.names.push_back(name);
            e.values.push_back(v.Float());
        }
    }
    for (std::size_t i = 0; i < a.names.size(); ++i) {
        e.names.push_back(a.names[i]);
        e.attributes.push_back(int(i));
    }
    return e;
}
Expression ParseExpressionNode(const Node& t, const ParsedExpression& e) {
    try {
        return ParseRenderExpression(t.String(), e.names);
    } catch (const InvalidArgument& ex) {
        t.Fail(ex.what());
    }
}

std::optional<glm::vec3> OptionalVec(const Node& n, const char* key) {
    if (auto v = n.Get(key)) return v->Vec<3>();
    return std::nullopt;
}

// The target of a control or expression filter, and the attribute it sets ("into") if that.
ScaleTarget Target(const Node& n, RenderAttributes& a, int* into) {
    ScaleTarget t = ScaleTarget::kOpacity;
    if (auto v = n.Get("target"))
        t = v->Choice<ScaleTarget>({{"opacity", ScaleTarget::kOpacity},
                                    {"color", ScaleTarget::kColor},
                                    {"attribute", ScaleTarget::kAttribute}});
    if (t == ScaleTarget::kAttribute)
        *into = WrittenAttribute(n.At("into"), a);
    else if (n.Has("into"))
        n.At("into").Fail("needs \"target\": \"attribute\"");
    return t;
}

// A filter kind: its keys (besides "type") and how its filter is made from a node, with the
// render's attributes as the filters before it left them.
struct Kind {
    const char* name;
    std::vector<std::string> keys;
    std::function<RenderFilter(const Node&, const Resolve&, RenderAttributes&)> make;
};

const std::vector<Kind>& Kinds() {
    static const std::vector<Kind> kKinds = {
        {"depth_cue",
         {"near", "far", "amount", "desaturation", "exponent", "color"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             DepthCue f;
             if (auto v = n.Get("near")) f.near = v->Float(0, 1e9);
             if (auto v = n.Get("far")) f.far = v->Float(0, 1e9);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             if (auto v = n.Get("desaturation")) f.desaturation = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             if (auto v = n.Get("color")) f.color = v->Color();
             return f;
         }},
        {"boundary",
         {"constant", "scale", "exponent", "gradient_scale"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             BoundaryEnhance f;
             if (auto v = n.Get("constant")) f.constant = v->Float(0, 1e6);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1e6);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             if (auto v = n.Get("gradient_scale")) f.gradient_scale = v->Float(0, 1e9);
             return f;
         }},
        {"silhouette",
         {"constant", "scale", "exponent"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             SilhouetteEnhance f;
             if (auto v = n.Get("constant")) f.constant = v->Float(0, 1e6);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1e6);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"oriented_fade",
         {"direction", "amount", "exponent"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             OrientedFade f;
             f.direction = OptionalVec(n, "direction");
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"distance_color",
         {"color", "near", "far", "scale", "exponent"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             DistanceColor f;
             if (auto v = n.Get("color")) f.color = v->Color();
             if (auto v = n.Get("near")) f.near = v->Float(0, 1e9);
             if (auto v = n.Get("far")) f.far = v->Float(0, 1e9);
             if (auto v = n.Get("scale")) f.scale = v->Float(0, 1);
             if (auto v = n.Get("exponent")) f.exponent = v->Float(0, 100);
             return f;
         }},
        {"tone",
         {"warm", "cool", "alpha", "beta"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             ToneShading f;
             if (auto v = n.Get("warm")) f.warm = v->Color();
             if (auto v = n.Get("cool")) f.cool = v->Color();
             if (auto v = n.Get("alpha")) f.alpha = v->Float(0, 10);
             if (auto v = n.Get("beta")) f.beta = v->Float(0, 10);
             return f;
         }},
        {"control",
         {"control", "target", "amount", "into"},
         [](const Node& n, const Resolve& resolve, RenderAttributes& a) -> RenderFilter {
             ControlScale f{resolve(n.At("control").String())};
             f.target = Target(n, a, &f.into);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             return f;
         }},
        {"expression",
         {"expression", "parameters", "target", "amount", "into"},
         [](const Node& n, const Resolve&, RenderAttributes& a) -> RenderFilter {
             ExpressionScale f;
             const ParsedExpression e = ExpressionNames(n, a);
             f.parameters = e.values;
             f.attribute_inputs = e.attributes;
             const Node x = n.At("expression");
             for (const Node& t : x.value().is_string() ? std::vector<Node>{x} : x.Array())
                 f.expressions.push_back(ParseExpressionNode(t, e));
             f.target = Target(n, a, &f.into);
             if (auto v = n.Get("amount")) f.amount = v->Float(0, 1);
             return f;
         }},
        {"npr_shade",
         {"into"},
         [](const Node& n, const Resolve&, RenderAttributes& a) -> RenderFilter {
             return NprIntensity{WrittenAttribute(n.At("into"), a)};
         }},
        {"texture",
         {"pattern", "target", "axis", "center", "period", "turbulence", "octaves", "expression",
          "parameters", "color_a", "color_b", "paper", "ink", "density", "density_from", "softness",
          "value_range"},
         [](const Node& n, const Resolve&, RenderAttributes& a) -> RenderFilter {
             using Pattern = SolidTexture::Pattern;
             using Target = SolidTexture::Target;
             SolidTexture f;
             f.pattern = n.At("pattern").Choice<Pattern>(
                 {{"stripes", Pattern::kStripes}, {"rings", Pattern::kRings},
                  {"checker", Pattern::kChecker}, {"noise", Pattern::kNoise},
                  {"marble", Pattern::kMarble}, {"expression", Pattern::kExpression}});
             if (auto v = n.Get("target"))
                 f.target = v->Choice<Target>({{"color", Target::kColor},
                                               {"opacity", Target::kOpacity},
                                               {"ink", Target::kInk}});
             if (auto v = n.Get("axis")) {
                 f.axis = v->Vec<3>();
                 if (glm::length(f.axis) == 0.0f) v->Fail("must be non-zero");
             }
             if (auto v = n.Get("center")) f.center = v->Vec<3>();
             if (auto v = n.Get("period")) f.period = v->Float(1e-6, 1e9);
             if (auto v = n.Get("turbulence")) f.turbulence = v->Float(0, 1e3);
             if (auto v = n.Get("octaves")) f.octaves = v->Int(1, 16);
             if (f.pattern == Pattern::kExpression) {
                 const ParsedExpression e = ExpressionNames(n, a);
                 f.expression = ParseExpressionNode(n.At("expression"), e);
                 f.parameters = e.values;
                 f.attribute_inputs = e.attributes;
             } else if (n.Has("expression")) {
                 n.At("expression").Fail("needs \"pattern\": \"expression\"");
             }
             const bool ink = f.target == Target::kInk;
             if (ink) {
                 f.color_a = glm::vec3(1.0f);  // paper
                 f.color_b = glm::vec3(0.1f);  // ink
             }
             for (const char* k : {"paper", "ink", "density", "density_from", "softness"})
                 if (!ink && n.Has(k)) n.At(k).Fail("needs \"target\": \"ink\"");
             for (const char* k : {"color_a", "color_b"})
                 if (f.target != Target::kColor && n.Has(k))
                     n.At(k).Fail("needs \"target\": \"color\"");
             if (auto v = n.Get("color_a")) f.color_a = v->Color();
             if (auto v = n.Get("color_b")) f.color_b = v->Color();
             if (auto v = n.Get("paper")) f.color_a = v->Color();
             if (auto v = n.Get("ink")) f.color_b = v->Color();
             if (auto v = n.Get("density")) f.density = v->Float(0, 4);
             if (auto v = n.Get("density_from")) f.density_attribute = ReadAttribute(*v, a);
             if (auto v = n.Get("softness")) f.softness = v->Float(0, 1);
             if (auto v = n.Get("value_range")) {
                 f.value_range = v->Vec<2>();
                 if (f.value_range->x > f.value_range->y) v->Fail("expected [low, high]");
             }
             return f;
         }},
        {"tf2d",
         {"widgets", "value_range", "gradient_max", "value_bins", "gradient_bins"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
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
          "amplitude", "bias", "gain", "density", "displacement", "phase", "up", "color_inner",
          "color_outer"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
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
             if (auto v = n.Get("phase")) h.phase = v->Float(-1e6, 1e6);
             if (auto v = n.Get("up")) {
                 h.up = v->Vec<3>();
                 if (glm::length(h.up) == 0.0f) v->Fail("must be non-zero");
             }
             if (auto v = n.Get("color_inner")) h.color_inner = v->Color();
             if (auto v = n.Get("color_outer")) h.color_outer = v->Color();
             return h;
         }},
        {"clip_plane",
         {"point", "normal", "thickness"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             ClipPlane f;
             f.point = n.At("point").Vec<3>();
             f.normal = n.At("normal").Vec<3>();
             if (glm::length(f.normal) == 0.0f) n.At("normal").Fail("must be non-zero");
             if (auto v = n.Get("thickness")) f.thickness = v->Float(0, 1e9);
             return f;
         }},
        {"crop_box",
         {"min", "max", "thickness"},
         [](const Node& n, const Resolve&, RenderAttributes&) -> RenderFilter {
             CropBox f;
             f.min = n.At("min").Vec<3>();
             f.max = n.At("max").Vec<3>();
             if (auto v = n.Get("thickness")) f.thickness = v->Float(0, 1e9);
             return f;
         }},
        {"displace",
         {"control", "amount"},
         [](const Node& n, const Resolve& resolve, RenderAttributes&) -> RenderFilter {
             Displace f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             return f;
         }},
        {"normal_distort",
         {"control", "amount"},
         [](const Node& n, const Resolve& resolve, RenderAttributes&) -> RenderFilter {
             NormalDistort f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             return f;
         }},
        {"bump",
         {"control", "amount", "step"},
         [](const Node& n, const Resolve& resolve, RenderAttributes&) -> RenderFilter {
             Bump f{resolve(n.At("control").String())};
             if (auto v = n.Get("amount")) f.amount = v->Float(-1e6, 1e6);
             if (auto v = n.Get("step")) f.step = v->Float(0, 1e9);
             return f;
         }},
    };
    return kKinds;
}

}  // namespace

RenderFilterSpec ParseRenderFilter(const Node& n, RenderAttributes& attributes) {
    const Kind* kind = &TypedEntry(n, Kinds(), "filter");
    RenderFilterSpec spec;
    spec.kind = kind->name;
    if (auto c = n.Get("control")) spec.controls.push_back(c->String());
    // Parse now (errors at load time, with key paths), make again when rendering: the node's
    // JSON is kept by value, so the spec outlives the document; so are the attributes the
    // filters before it wrote.
    const json value = n.value();
    const std::string path = n.path(), origin = n.origin();
    const auto make = kind->make;
    const RenderAttributes before = attributes;
    const Resolve check = [&](const std::string&) -> ControlVolume {
        throw std::logic_error("resolved later");
    };
    if (spec.controls.empty()) {
        make(n, check, attributes);
    } else if (n.Has("into")) {
        // the attribute is named without the control volume (resolved later)
        if (n.Has("target") && n.At("target").String() == "attribute")
            WrittenAttribute(n.At("into"), attributes);
    }
    spec.make = [value, path, origin, make, before](const Resolve& resolve) {
        RenderAttributes a = before;
        return make(Node(value, path, origin), resolve, a);
    };
    return spec;
}

bool IsRenderFilterKind(const std::string& name) {
    for (const Kind& k : Kinds())
        if (name == k.name) return true;
    return false;
}

void ParseRenderFilters(const Node& list, const std::map<std::string, Node>& macros,
                        const std::function<void(const Node&, const RenderFilterSpec&)>& check,
                        std::vector<RenderFilterSpec>& out) {
    RenderAttributes attributes;
    std::vector<std::string> open;  // the macros being expanded, outermost first
    const std::function<void(const Node&)> expand = [&](const Node& filters) {
        for (const Node& f : filters.Array()) {
            const auto macro = f.value().is_object() && f.Has("type")
                                   ? macros.find(f.At("type").String())
                                   : macros.end();
            if (macro == macros.end()) {
                out.push_back(ParseRenderFilter(f, attributes));
                check(f, out.back());
                continue;
            }
            f.Object({"type"});
            const std::string& name = macro->first;
            if (std::find(open.begin(), open.end(), name) != open.end()) {
                std::string chain;
                for (const auto& m : open) chain += m + " -> ";
                f.At("type").Fail("macro-filter '" + name + "' uses itself (" + chain + name + ")");
            }
            open.push_back(name);
            expand(macro->second);
            open.pop_back();
        }
    };
    expand(list);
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
            {{"normal", NprShading::Direction::kNormal},
             {"world", NprShading::Direction::kWorld},
             {"curvature", NprShading::Direction::kCurvature}});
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
