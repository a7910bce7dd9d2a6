// Scene files: the top level of parsing (sources, transfer functions, controls, objects, CVG
// terms, render, camera, lights, output; the modelling filters are parsed in model_parse.cpp and
// the render filters in render_parse.cpp, one table entry per kind), the built-in default scene,
// and running a scene's pipeline (sources -> objects -> filter chains -> render) on the device.
#include "volart/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/io/atomic_file.hpp"
#include "host/scene/image_parse.hpp"
#include "host/scene/json_node.hpp"
#include "host/scene/model_parse.hpp"
#include "host/scene/render_parse.hpp"
#include "host/scene/scene_json.hpp"
#include "volart/error.hpp"
#include "volart/io.hpp"
#include "volart/slices.hpp"
#include "volart/vdb.hpp"

namespace volart {
namespace {

using detail::json;
using detail::Node;

// Spacings: 3 positive numbers.
glm::vec3 PositiveVec3(const Node& n) {
    const glm::vec3 v = n.Vec<3>();
    for (int a = 0; a < 3; ++a)
        if (!(v[a] > 0.0f)) n.Fail("spacings must be positive");
    return v;
}

VolumeGeometry ParseGeometry(const Node& n) {
    VolumeGeometry g;
    const Node size = n.At("size");
    const auto dims = size.Array();
    if (dims.size() != 3) size.Fail("expected 3 integers");
    for (int a = 0; a < 3; ++a) g.size[a] = dims[a].Int(1, 4096);
    if (double(g.size.x) * g.size.y * g.size.z > double(1u << 31))
        size.Fail("more than 2^31 voxels");
    if (auto s = n.Get("spacing")) g.spacing = PositiveVec3(*s);
    if (auto o = n.Get("origin"))
        g.origin = o->Vec<3>();
    else
        g.origin = -0.5f * glm::vec3(g.size - 1) * g.spacing;  // centred on the world origin
    return g;
}

// A procedure: {"procedure": KIND, parameters of that kind...} (the defaults of Procedure for those
// not given, but blobs need their list), `extra` naming other keys the node may have.
Procedure ParseProcedure(const Node& n, std::vector<std::string> extra) {
    Procedure p;
    using K = Procedure::Kind;
    const Node kind = n.At("procedure");
    const auto k = ProcedureKindFromName(kind.String());
    if (!k) {
        std::string list;
        for (int i = 0; i <= int(K::kTurbulence); ++i)
            list += (list.empty() ? "" : ", ") + std::string(ProcedureKindName(K(i)));
        kind.Fail("unknown procedure '" + kind.String() + "' (expected one of: " + list + ")");
    }
    p.kind = *k;
    // Every kind but the noise family (which has `offset`) and constant has a centre.
    std::vector<std::string> keys = {"procedure"};
    const bool centred = p.kind != K::kNoise && p.kind != K::kFbm && p.kind != K::kTurbulence &&
                         p.kind != K::kConstant;
    if (centred) keys.push_back("center");
    auto allow = [&](std::initializer_list<const char*> more) {
        keys.insert(keys.end(), more.begin(), more.end());
    };
    auto axis = [&] {
        if (auto a = n.Get("axis")) {
            p.axis = a->Vec<3>();
            if (glm::length(p.axis) == 0.0f) a->Fail("axis must be non-zero");
        }
    };
    switch (p.kind) {
        case K::kSphere:
            allow({"radius"});
            if (auto v = n.Get("radius")) p.radius = v->Float(1e-9, 1e9);
            break;
        case K::kBox: {
            allow({"half_size"});
            if (auto h = n.Get("half_size")) {
                p.half_size = h->Vec<3>();
                for (int a = 0; a < 3; ++a)
                    if (!(p.half_size[a] > 0.0f)) h->Fail("half sizes must be positive");
            }
            break;
        }
        case K::kTorus:
            allow({"major", "minor", "axis"});
            if (auto v = n.Get("major")) p.major = v->Float(1e-9, 1e9);
            if (auto v = n.Get("minor")) p.minor = v->Float(1e-9, 1e9);
            axis();
            break;
        case K::kBlobs: {
            allow({"blobs"});
            const Node blobs = n.At("blobs");
            const auto list = blobs.Array();
            if (list.empty() || list.size() > std::size_t(Procedure::kMaxBlobs))
                blobs.Fail("expected 1 to " + std::to_string(Procedure::kMaxBlobs) + " blobs");
            for (const auto& b : list) {
                const glm::vec4 v = b.Vec<4>();
                if (!(v.w > 0.0f)) b.Fail("blob radius (4th number) must be positive");
                p.blobs.push_back(v);
            }
            break;
        }
        case K::kRings:
        case K::kChecker:
            if (p.kind == K::kRings) {
                allow({"period", "axis"});
                axis();
            } else {
                allow({"period"});
            }
            if (auto v = n.Get("period")) p.period = v->Float(1e-9, 1e9);
            break;
        case K::kGradient:
            allow({"axis"});
            axis();
            break;
        case K::kConstant:
            allow({"value"});
            if (auto v = n.Get("value")) p.value = v->Float();
            break;
        case K::kFbm:
        case K::kTurbulence:
            allow({"octaves", "lacunarity", "gain"});
            if (auto v = n.Get("octaves")) p.octaves = v->Int(1, Procedure::kMaxOctaves);
            if (auto v = n.Get("lacunarity")) p.lacunarity = v->Float(1e-3, 1e3);
            if (auto v = n.Get("gain")) p.gain = v->Float(1e-6, 1e3);
            [[fallthrough]];
        case K::kNoise:
            allow({"frequency", "offset"});
            if (auto v = n.Get("frequency")) p.frequency = v->Float(1e-9, 1e9);
            if (auto v = n.Get("offset")) p.offset = v->Vec<3>();
            break;
    }
    keys.insert(keys.end(), extra.begin(), extra.end());
    n.Object(keys);
    if (auto c = n.Get("center")) p.center = c->Vec<3>();
    return p;
}

VolumeSource ParseSource(const Node& n, const std::filesystem::path& base_dir) {
    VolumeSource src;
    if (n.Has("file")) {
        n.Object({"file", "grid"});
        const std::filesystem::path file = n.At("file").String();
        src.file = file.is_absolute() ? file : base_dir / file;
        if (auto grid = n.Get("grid")) {
            if (!IsVdbPath(src.file)) grid->Fail("'grid' is for OpenVDB (.vdb) files");
            src.grid = grid->String();
            if (src.grid.empty()) grid->Fail("expected a grid name");
        }
        return src;
    }
    if (n.Has("slices")) {
        n.Object({"slices", "spacing", "origin", "channel"});
        const std::filesystem::path stack = n.At("slices").String();
        src.file = stack.is_absolute() ? stack : base_dir / stack;
        src.slices = true;
        if (auto v = n.Get("spacing")) src.geometry.spacing = PositiveVec3(*v);
        if (auto v = n.Get("origin")) src.geometry.origin = v->Vec<3>();
        if (auto v = n.Get("channel")) src.channel = v->Int(0, 1023);
        return src;
    }
    if (!n.Has("procedure")) n.Fail("a volume needs 'file', 'slices' or 'procedure'");
    src.procedure = ParseProcedure(n, {"size", "spacing", "origin"});
    src.geometry = ParseGeometry(n);
    return src;
}

TransferFunction ParseTransferFunction(const Node& n) {
    n.Object({"color", "opacity"});
    std::vector<ColorPoint> color;
    std::vector<OpacityPoint> opacity;
    for (const auto& p : n.At("color").Array()) {
        const glm::vec4 v = p.Vec<4>();
        for (int i = 1; i < 4; ++i)
            if (v[i] < 0.0f || v[i] > 1.0f) p.Fail("colour components must be in [0, 1]");
        if (!color.empty() && v.x < color.back().value) p.Fail("values must not decrease");
        color.push_back({v.x, glm::vec3(v.y, v.z, v.w)});
    }
    for (const auto& p : n.At("opacity").Array()) {
        const glm::vec2 v = p.Vec<2>();
        if (v.y < 0.0f || v.y > 1.0f) p.Fail("opacity must be in [0, 1]");
        if (!opacity.empty() && v.x < opacity.back().value) p.Fail("values must not decrease");
        opacity.push_back({v.x, v.y});
    }
    if (color.empty()) n.At("color").Fail("expected at least one [value, r, g, b] point");
    if (opacity.empty()) n.At("opacity").Fail("expected at least one [value, opacity] point");
    return TransferFunction(std::move(color), std::move(opacity));
}

glm::mat4 ParseTransform(const Node& n) {
    n.Object({"translate", "rotate", "scale", "matrix"});
    if (auto m = n.Get("matrix")) {
        if (n.Has("translate") || n.Has("rotate") || n.Has("scale"))
            n.Fail("give either 'matrix' or translate/rotate/scale, not both");
        const auto rows = m->Array();
        if (rows.size() != 4) m->Fail("expected 4 rows of 4 numbers");
        glm::mat4 out;
        for (int r = 0; r < 4; ++r) {
            const glm::vec4 row = rows[r].Vec<4>();
            for (int c = 0; c < 4; ++c) out[c][r] = row[c];
        }
        if (rows[3].Vec<4>() != glm::vec4(0, 0, 0, 1))
            rows[3].Fail("the last row of an affine transform must be [0, 0, 0, 1]");
        if (std::abs(glm::determinant(glm::mat3(out))) < 1e-12f) m->Fail("the matrix is singular");
        return out;
    }
    // Applied to the object in the order scale, rotate, translate.
    glm::mat4 t(1.0f);
    if (auto tr = n.Get("translate")) t = glm::translate(t, tr->Vec<3>());
    if (auto r = n.Get("rotate")) {
        const glm::vec4 v = r->Vec<4>();
        if (glm::length(glm::vec3(v.y, v.z, v.w)) == 0.0f)
            r->Fail("rotation axis must be non-zero");
        t = glm::rotate(t, glm::radians(v.x), glm::vec3(v.y, v.z, v.w));
    }
    if (auto s = n.Get("scale")) {
        const glm::vec3 v = s->Vec<3>();
        if (v.x == 0.0f || v.y == 0.0f || v.z == 0.0f) s->Fail("scale factors must be non-zero");
        t = glm::scale(t, v);
    }
    return t;
}

// The components of a control spec (its arity).
int Arity(const ControlSpec& c) {
    switch (c.kind) {
        case ControlVolume::Kind::kStored:
            return int(c.channels.size());
        case ControlVolume::Kind::kExpression:
            return int(c.expressions.size());
        case ControlVolume::Kind::kProcedure:
            return int(c.procedures.size());
    }
    return 0;
}

ControlSpec ParseControl(const Node& n) {
    ControlSpec c;
    const int kinds = int(n.Has("expression")) + int(n.Has("procedure")) +
                      int(n.Has("procedures")) + int(n.Has("object"));
    if (kinds != 1)
        n.Fail(
            "a control volume needs exactly one of 'expression', 'procedure', "
            "'procedures' or 'object'");
    if (auto e = n.Get("expression")) {
        n.Object({"expression", "parameters"});
        c.kind = ControlVolume::Kind::kExpression;
        std::vector<std::string> names;
        if (auto params = n.Get("parameters")) {
            for (const auto& [name, v] : params->Items()) {
                names.push_back(name);
                c.parameters.push_back(v.Float());
            }
        }
        for (const Node& text : OneToFour(*e, "expressions")) {
            try {
                c.expressions.push_back(Expression::Parse(text.String(), names));
            } catch (const InvalidArgument& ex) {
                text.Fail(ex.what());
            }
        }
    } else if (n.Has("procedure")) {
        c.kind = ControlVolume::Kind::kProcedure;
        c.procedures.push_back(ParseProcedure(n, {}));
    } else if (auto list = n.Get("procedures")) {
        n.Object({"procedures"});
        c.kind = ControlVolume::Kind::kProcedure;
        const auto items = list->Array();
        if (items.empty() || items.size() > 4) list->Fail("expected 1 to 4 procedures");
        for (const Node& item : items) c.procedures.push_back(ParseProcedure(item, {}));
    } else {
        n.Object({"object", "channels", "boundary"});
        c.kind = ControlVolume::Kind::kStored;
        c.object = n.At("object").String();
        for (const Node& ch : OneToFour(n.At("channels"), "channel names"))
            c.channels.push_back(ch.String());
        if (auto b = n.Get("boundary")) c.boundary = detail::ParseBoundary(*b);
    }
    return c;
}

// A CVG term: an object name, or [operator, operand, operand].
CvgTermSpec ParseCvgTerm(const Node& n) {
    CvgTermSpec t;
    if (n.value().is_string()) {
        t.object = n.String();
        return t;
    }
    const auto items = n.Array();
    if (items.size() != 3) n.Fail("expected an object name or [operator, operand, operand]");
    t.op = items[0].Choice<CvgOp>({{"union", CvgOp::kUnion},
                                   {"intersection", CvgOp::kIntersection},
                                   {"difference", CvgOp::kDifference},
                                   {"blend", CvgOp::kBlend}});
    t.operands = {ParseCvgTerm(items[1]), ParseCvgTerm(items[2])};
    return t;
}

void ParseRender(const Node& n, const std::map<std::string, Node>& macros, Scene& scene) {
    n.Object({"object", "transfer_function", "mode", "classification", "width", "height", "step",
              "iso", "shading", "jitter", "seed", "background", "early_termination",
              "depth_threshold", "surface_color", "material", "buffers", "hypertexture",
              "normal_channel", "gradients", "filters", "image_plane", "rays", "npr"});
    RenderSettings& s = scene.settings;
    scene.render_object = n.At("object").String();
    if (auto v = n.Get("transfer_function")) scene.render_transfer_function = v->String();
    if (auto v = n.Get("mode"))
        s.mode = v->Choice<RenderMode>(
            {{"dvr", RenderMode::kDvr}, {"iso", RenderMode::kIso}, {"mip", RenderMode::kMip}});
    if (auto v = n.Get("classification"))
        s.classification = v->Choice<Classification>(
            {{"post", Classification::kPost}, {"pre", Classification::kPre}});
    if (auto v = n.Get("width")) s.width = v->Int(1, 16384);
    if (auto v = n.Get("height")) s.height = v->Int(1, 16384);
    if (auto v = n.Get("step")) s.step = v->Float(0.01, 64);
    if (auto v = n.Get("iso"))
        s.iso = v->Float();
    else if (s.mode == RenderMode::kIso)
        n.Fail("mode 'iso' needs 'iso', the iso-value");
    if (auto v = n.Get("shading")) s.shading = v->Bool();
    if (auto v = n.Get("jitter")) s.jitter = v->Bool();
    if (auto v = n.Get("seed")) s.seed = std::uint32_t(v->Int(0, 4294967295L));
    if (auto v = n.Get("background")) s.background = v->Color();
    if (auto v = n.Get("early_termination")) s.early_termination = v->Float(1e-6, 1);
    if (auto v = n.Get("depth_threshold")) s.depth_threshold = v->Float(1e-6, 1);
    if (auto v = n.Get("surface_color")) s.surface_color = v->Color();
    if (auto v = n.Get("normal_channel")) s.normal_channel = v->String();
    if (auto v = n.Get("gradients"))
        s.gradients = v->Choice<Gradients>(
            {{"central", Gradients::kCentral}, {"bspline", Gradients::kBSpline}});
    if (auto m = n.Get("material")) {
        m->Object({"ambient", "diffuse", "specular", "shininess"});
        if (auto v = m->Get("ambient")) s.material.ambient = v->Float(0, 100);
        if (auto v = m->Get("diffuse")) s.material.diffuse = v->Float(0, 100);
        if (auto v = m->Get("specular")) s.material.specular = v->Float(0, 100);
        if (auto v = m->Get("shininess")) s.material.shininess = v->Float(1, 10000);
    }
    if (n.Get("hypertexture"))
        n.At("hypertexture").Fail("is a render filter now: {\"type\": \"hypertexture\", ...} in 'filters'");
    if (auto list = n.Get("filters")) {
        detail::ParseRenderFilters(
            *list, macros,
            [&](const Node& f, const RenderFilterSpec& spec) {
                for (const auto& c : spec.controls)
                    if (!scene.controls.count(c))
                        f.At("control").Fail("no control volume named '" + c + "' in 'controls'");
            },
            scene.render_filters);
    }
    if (auto v = n.Get("image_plane")) s.image_plane = detail::ParseImagePlane(*v);
    if (auto v = n.Get("rays")) s.rays = detail::ParseRaySet(*v);
    if (auto v = n.Get("npr")) s.npr = detail::ParseNpr(*v);
    if (auto b = n.Get("buffers")) {
        s.buffers.clear();
        for (const auto& e : b->Array()) {
            try {
                s.buffers.push_back(ParseBufferKind(e.String()));
            } catch (const InvalidArgument& ex) {
                e.Fail(ex.what());
            }
            if (!MarchWrites(s.buffers.back()) &&
                !(s.npr && SourceOf(s.buffers.back()) == BufferSource::kNpr))
                e.Fail("'" + e.String() + "' comes from " + WrittenBy(s.buffers.back()));
        }
    }
}

CameraSpec ParseCamera(const Node& n) {
    n.Object(
        {"projection", "eye", "target", "up", "fov", "height", "azimuth", "elevation", "fill"});
    CameraSpec c;
    Camera& cam = c.camera;
    if (auto v = n.Get("projection"))
        cam.projection =
            v->Choice<Camera::Projection>({{"perspective", Camera::Projection::kPerspective},
                                           {"orthographic", Camera::Projection::kOrthographic}});
    if (auto v = n.Get("fov")) cam.fov_y = v->Float(0.01, 179.9);
    if (auto v = n.Get("height")) cam.ortho_height = v->Float(1e-9, 1e9);
    const bool explicit_eye = n.Has("eye");
    if (!explicit_eye && n.Has("height"))
        n.At("height").Fail("needs 'eye' and 'target': a framed camera computes its height");
    if (explicit_eye && (n.Has("azimuth") || n.Has("elevation") || n.Has("fill")))
        n.Fail("give either eye/target/up or azimuth/elevation/fill, not both");
    c.framing = !explicit_eye;
    if (explicit_eye) {
        cam.eye = n.At("eye").Vec<3>();
        cam.target = n.At("target").Vec<3>();
        if (auto v = n.Get("up"))
            cam.up = v->Vec<3>();
        else
            cam.up = glm::vec3(0, 0, 1);
        const glm::vec3 view = cam.target - cam.eye;
        if (glm::length(view) == 0.0f) n.At("target").Fail("the target equals the eye");
        if (glm::length(glm::cross(view, cam.up)) <=
            1e-6f * glm::length(view) * glm::length(cam.up))
            n.Fail("'up' is parallel to the viewing direction (or zero)");
    } else {
        if (n.Has("target") || n.Has("up")) n.Fail("'target' and 'up' need 'eye'");
        if (auto v = n.Get("azimuth")) c.azimuth = v->Float(-36000, 36000);
        if (auto v = n.Get("elevation")) c.elevation = v->Float(-90, 90);
        if (auto v = n.Get("fill")) c.fill = v->Float(0.01, 100);
    }
    return c;
}

std::vector<Light> ParseLights(const Node& n) {
    std::vector<Light> lights;
    const auto list = n.Array();
    if (list.size() > std::size_t(RenderSettings::kMaxLights))
        n.Fail("at most " + std::to_string(RenderSettings::kMaxLights) + " lights");
    for (const auto& e : list) {
        Light l;
        l.type = e.At("type").Choice<Light::Type>(
            {{"directional", Light::Type::kDirectional}, {"point", Light::Type::kPoint}});
        if (l.type == Light::Type::kDirectional) {
            e.Object({"type", "direction", "color", "intensity"});
            l.direction = e.At("direction").Vec<3>();
            if (glm::length(l.direction) == 0.0f) e.At("direction").Fail("must be non-zero");
        } else {
            e.Object({"type", "position", "color", "intensity"});
            l.position = e.At("position").Vec<3>();
        }
        if (auto v = e.Get("color")) l.color = v->Color();
        if (auto v = e.Get("intensity")) l.intensity = v->Float(0, 1e6);
        lights.push_back(l);
    }
    return lights;
}

void CheckCvgTerm(const Node& n, const CvgTermSpec& t, const Scene& scene) {
    if (!t.object.empty()) {
        if (!scene.objects.count(t.object)) n.Fail("no object named '" + t.object + "'");
        return;
    }
    const auto items = n.Array();
    CheckCvgTerm(items[1], t.operands[0], scene);
    CheckCvgTerm(items[2], t.operands[1], scene);
}

void CheckReferences(const Node& root, const Scene& scene) {
    for (const auto& [name, c] : scene.controls) {
        if (c.kind == ControlVolume::Kind::kStored && !scene.objects.count(c.object))
            root.At("controls").At(name).At("object").Fail("no object named '" + c.object + "'");
    }
    for (const auto& [name, obj] : scene.objects) {
        const Node node = root.At("objects").At(name);
        if (obj.cvg)
            CheckCvgTerm(node.At("cvg"), *obj.cvg, scene);
        else if (!scene.volumes.count(obj.volume))
            node.At("volume").Fail("no volume named '" + obj.volume + "'");
        for (std::size_t i = 0; i < obj.filters.size(); ++i) {
            const FilterSpec& f = obj.filters[i];
            const Node fn = node.At("filters").Array()[i];
            if (f.kind == FilterSpec::Kind::kLookup &&
                !scene.transfer_functions.count(f.transfer_function)) {
                fn.At("transfer_function")
                    .Fail("no transfer function named '" + f.transfer_function + "'");
            }
            const int want = detail::WantedArity(f);
            if (want == 0) continue;
            const char* key = detail::ControlKey(f);
            const auto c = scene.controls.find(f.control);
            if (c == scene.controls.end())
                fn.At(key).Fail("no control volume named '" + f.control + "'");
            if (Arity(c->second) != want) {
                fn.At(key).Fail("control volume '" + f.control + "' has " +
                                std::to_string(Arity(c->second)) + " components, this " +
                                "filter needs " + std::to_string(want));
            }
        }
    }
    const Node render = root.At("render");
    if (!scene.objects.count(scene.render_object))
        render.At("object").Fail("no object named '" + scene.render_object + "'");
    if (scene.objects.at(scene.render_object).deferred &&
        (scene.settings.mode != RenderMode::kDvr ||
         scene.settings.classification != Classification::kPre)) {
        render.Fail(
            "a deferred CVG object renders with mode 'dvr' and classification 'pre' "
            "(or make it \"evaluation\": \"materialised\")");
    }
    if (!scene.render_transfer_function.empty() &&
        !scene.transfer_functions.count(scene.render_transfer_function)) {
        render.At("transfer_function")
            .Fail("no transfer function named '" + scene.render_transfer_function + "'");
    }
    if (scene.settings.mode == RenderMode::kDvr &&
        scene.settings.classification == Classification::kPost &&
        scene.render_transfer_function.empty() &&
        std::none_of(scene.render_filters.begin(), scene.render_filters.end(),
                     [](const RenderFilterSpec& f) { return f.kind == "tf2d"; })) {
        render.Fail("DVR with post-classification needs 'transfer_function' (or a tf2d filter)");
    }
    const auto& filter_nodes = render.Get("filters");
    for (std::size_t i = 0; i < scene.render_filters.size(); ++i) {
        const RenderFilterSpec& spec = scene.render_filters[i];
        if (spec.kind != "hypertexture") continue;
        const auto h = std::get<Hypertexture>(spec.make({}));
        bool made = false;
        for (const auto& f : scene.objects.at(scene.render_object).filters)
            made = made || (f.kind == FilterSpec::Kind::kDistance && f.output == h.distance_channel);
        if (!made) {
            filter_nodes->Array()[i].Fail(
                "needs a 'distance' filter on the rendered object writing channel '" +
                h.distance_channel + "'");
        }
    }
    if (scene.settings.mode == RenderMode::kMip && scene.render_transfer_function.empty()) {
        render.Fail("MIP needs 'transfer_function' to map the maximum to colour and opacity");
    }
    if (scene.settings.classification == Classification::kPre &&
        scene.settings.mode != RenderMode::kDvr) {
        render.At("classification").Fail("'pre' applies to mode 'dvr' only");
    }
    if (scene.settings.mode == RenderMode::kDvr &&
        scene.settings.classification == Classification::kPre) {
        if (!scene.render_transfer_function.empty()) {
            render.At("transfer_function")
                .Fail("pre-classified DVR takes colour from the object's lookup filter: remove it");
        }
        const ObjectSpec& shown = scene.objects.at(scene.render_object);
        bool classified = bool(shown.cvg);  // CVG terms carry the leaves' classified channels
        for (const auto& f : shown.filters)
            classified = classified || f.kind == FilterSpec::Kind::kLookup;
        if (!classified)
            render.At("classification").Fail("'pre' needs a lookup filter on the rendered object");
    }
}

const char* const kDefaultSceneJson = R"json({
  "volumes": {
    "blobs": {
      "procedure": "blobs",
      "size": [160, 160, 160],
      "spacing": [0.0125, 0.0125, 0.0125],
      "blobs": [
        [0.0, 0.0, 0.0, 0.42],
        [0.620, 0.000, -0.18, 0.24], [0.310, 0.537, 0.18, 0.24], [-0.310, 0.537, -0.18, 0.24],
        [-0.620, 0.000, 0.18, 0.24], [-0.310, -0.537, -0.18, 0.24], [0.310, -0.537, 0.18, 0.24],
        [0.0, 0.0, 0.66, 0.2], [0.0, 0.0, -0.66, 0.2]
      ]
    }
  },
  "transfer_functions": {
    "shells": {
      "color": [[0.2, 0.15, 0.35, 0.85], [0.45, 0.2, 0.75, 0.8], [0.75, 0.95, 0.75, 0.3],
                [1.0, 0.95, 0.35, 0.15]],
      "opacity": [[0.25, 0.0], [0.32, 0.08], [0.4, 0.0], [0.6, 0.0], [0.7, 0.45], [0.8, 0.0],
                  [0.9, 0.0], [0.95, 0.9]]
    }
  },
  "objects": {
    "blobs": { "volume": "blobs" }
  },
  "render": {
    "object": "blobs",
    "transfer_function": "shells",
    "mode": "dvr",
    "width": 512,
    "height": 512,
    "step": 0.5,
    "background": [0.07, 0.07, 0.09]
  },
  "camera": { "azimuth": 30, "elevation": 25, "fov": 30, "fill": 1.3 },
  "lights": [
    { "type": "directional", "direction": [-0.4, 0.6, -0.7], "intensity": 0.9 },
    { "type": "directional", "direction": [0.6, -0.2, 0.3], "color": [0.6, 0.7, 1.0], "intensity": 0.3 }
  ],
  "output": { "name": "default" }
}
)json";

std::vector<ImagePass> ParseImagePasses(const Node& passes) {
    std::vector<ImagePass> out;
    for (const Node& pass : passes.Array()) out.push_back(detail::ParseImagePass(pass));
    return out;
}

// The output key over `output`'s defaults.
OutputSpec ParseOutput(const Node& o, OutputSpec output) {
    o.Object({"name", "png", "exr", "buffer"});
    if (auto v = o.Get("name")) {
        output.name = v->String();
        if (output.name.empty() || output.name.find_first_of("/\\") != std::string::npos)
            v->Fail("expected a file name without folders");
    }
    if (auto v = o.Get("png")) output.png = v->Bool();
    if (auto v = o.Get("exr")) output.exr = v->Bool();
    if (!output.png && !output.exr) o.Fail("png and exr are both false: nothing to write");
    if (auto v = o.Get("buffer")) {
        try {
            output.png_buffer = ParseBufferKind(v->String());
        } catch (const InvalidArgument& e) {
            v->Fail(e.what());
        }
        if (output.png_buffer != BufferKind::kColor && BufferChannels(output.png_buffer) != 1)
            v->Fail(
                "a PNG shows the colour or a one-channel buffer (shade, mask, id, ink, tone, ...)");
    }
    return output;
}

}  // namespace

namespace detail {

json ParseJson(const std::string& text, const std::string& origin) {
    struct Level {
        bool array;
        std::string key;
        std::size_t index = 0;
    };
    std::vector<Level> levels;
    auto path = [&] {
        std::string out;
        for (const Level& l : levels) {
            if (l.array)
                out += "[" + std::to_string(l.index) + "]";
            else if (!l.key.empty())
                out += (out.empty() ? "" : ".") + l.key;
        }
        return out.empty() ? std::string("(top level)") : out;
    };
    // Keeps the path of the value being read: a key names it in an object, a count in an array.
    const json::parser_callback_t track = [&](int, json::parse_event_t event, json& parsed) {
        using E = json::parse_event_t;
        const bool ends_value = event == E::value || event == E::object_end || event == E::array_end;
        if (event == E::object_end || event == E::array_end) levels.pop_back();
        if (ends_value && !levels.empty() && levels.back().array) ++levels.back().index;
        if (event == E::object_start) levels.push_back({false, ""});
        if (event == E::array_start) levels.push_back({true, ""});
        if (event == E::key) levels.back().key = parsed.get<std::string>();
        return true;
    };
    try {
        return json::parse(text, track);
    } catch (const json::parse_error& e) {
        throw InvalidArgument(origin + ": not valid JSON: " + e.what());
    } catch (const json::exception& e) {
        throw InvalidArgument(origin + ": " + path() + ": " +
                              (e.id == 406 ? "a number beyond the range of a double" : e.what()));
    }
}

std::string ReadTextFile(const std::filesystem::path& path, const char* what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open the " + what);
    std::stringstream text;
    text << in.rdbuf();
    if (in.bad()) throw IoError(path.string() + ": reading the " + what + " failed");
    return text.str();
}

}  // namespace detail

ImageStage ParseImageStage(const std::string& json_text, const std::string& origin) {
    const json doc = detail::ParseJson(json_text, origin);
    const Node root(doc, "", origin);
    root.Object({"image", "output"});
    ImageStage stage;
    stage.passes = ParseImagePasses(root.At("image"));
    if (stage.passes.empty()) root.At("image").Fail("no passes: nothing to do");
    stage.output.name.clear();  // unless the file names it: `volart image` names after its inputs
    if (auto o = root.Get("output")) stage.output = ParseOutput(*o, stage.output);
    return stage;
}

ImageStage LoadImageStage(const std::filesystem::path& path) {
    return ParseImageStage(detail::ReadTextFile(path, "image stage file"),
                           path.filename().string());
}

Scene ParseScene(const std::string& json_text, const std::filesystem::path& base_dir,
                 const std::string& origin) {
    return detail::ParseScene(detail::ParseJson(json_text, origin), base_dir, origin);
}

Scene detail::ParseScene(const json& doc, const std::filesystem::path& base_dir,
                         const std::string& origin) {
    const Node root(doc, "", origin);
    // "animation" is for volart animate (animation.cpp), which checks it; a render is the still.
    root.Object({"volumes", "transfer_functions", "controls", "macros", "objects", "render",
                 "image", "camera", "lights", "ambient", "output", "animation"});
    Scene scene;
    for (const auto& [name, n] : root.At("volumes").Items())
        scene.volumes.emplace(name, ParseSource(n, base_dir));
    if (auto tfs = root.Get("transfer_functions")) {
        for (const auto& [name, n] : tfs->Items()) {
            try {
                scene.transfer_functions.emplace(name, ParseTransferFunction(n));
            } catch (const InvalidArgument& e) {
                const std::string msg = e.what();
                // Node errors already carry their path; others come from TransferFunction.
                if (msg.rfind(origin + ":", 0) == 0) throw;
                n.Fail(msg);
            }
        }
    }
    if (auto controls = root.Get("controls")) {
        for (const auto& [name, n] : controls->Items())
            scene.controls.emplace(name, ParseControl(n));
    }
    for (const auto& [name, n] : root.At("objects").Items()) {
        ObjectSpec obj;
        if (n.Has("cvg")) {
            // No transform: the term is in world space.
            n.Object({"cvg", "evaluation", "grid", "filters", "temporary"});
            obj.cvg = ParseCvgTerm(n.At("cvg"));
            if (auto e = n.Get("evaluation"))
                obj.deferred = e->Choice<bool>({{"materialised", false}, {"deferred", true}});
            if (auto g = n.Get("grid")) {
                if (g->Has("size")) {
                    g->Object({"size", "spacing", "origin"});
                    if (!g->Has("origin") || !g->Has("spacing"))
                        g->Fail("a grid with 'size' needs 'spacing' and 'origin' too");
                    obj.grid = ParseGeometry(*g);
                } else {
                    g->Object({"spacing"});
                    obj.grid_spacing = g->At("spacing").Float(1e-6, 1e6);
                }
            }
            if (obj.deferred && n.Has("filters"))
                n.At("filters").Fail(
                    "a deferred CVG object has no voxels to filter: make it "
                    "\"evaluation\": \"materialised\"");
        } else {
            n.Object({"volume", "transform", "filters", "temporary"});
            obj.volume = n.At("volume").String();
        }
        if (auto t = n.Get("transform")) obj.transform = ParseTransform(*t);
        if (auto f = n.Get("filters"))
            for (const auto& e : f->Array()) obj.filters.push_back(detail::ParseModelFilter(e));
        if (auto t = n.Get("temporary")) {
            for (const auto& c : t->Array()) {
                obj.temporary.push_back(c.String());
                const std::string& channel = obj.temporary.back();
                if (channel.empty()) c.Fail("expected a channel name");
                // A name no filter writes is a slip (a misspelt channel would otherwise be kept).
                if (std::none_of(obj.filters.begin(), obj.filters.end(), [&](const FilterSpec& f) {
                        return detail::NamesChannel(f, channel);
                    }))
                    c.Fail("'" + channel + "' is named by none of the object's filters");
            }
        }
        scene.objects.emplace(name, std::move(obj));
    }
    // Macro-filters: named lists of render filters (render.filters may name them).
    std::map<std::string, Node> macros;
    if (auto m = root.Get("macros")) {
        for (const auto& [name, list] : m->Items()) {
            list.Array();  // a list, else an error naming it
            if (detail::IsRenderFilterKind(name))
                list.Fail("a macro-filter may not take the name of a filter kind");
            macros.emplace(name, list);
        }
    }
    ParseRender(root.At("render"), macros, scene);
    if (auto c = root.Get("camera")) scene.camera = ParseCamera(*c);
    if (auto l = root.Get("lights")) scene.settings.lights = ParseLights(*l);
    if (auto a = root.Get("ambient")) {
        if (a->value().is_number())
            scene.settings.ambient_light = glm::vec3(a->Float(0, 100));
        else
            scene.settings.ambient_light = a->Color();
    }
    if (auto passes = root.Get("image")) scene.image = ParseImagePasses(*passes);
    if (auto o = root.Get("output")) scene.output = ParseOutput(*o, scene.output);
    CheckReferences(root, scene);
    return scene;
}

Procedure ParseProcedureJson(const std::string& text, const std::string& origin) {
    const bool bare = text.find('{') == std::string::npos;
    const json doc = bare ? json{{"procedure", text}} : detail::ParseJson(text, origin);
    return ParseProcedure(Node(doc, "", origin), {});
}

Scene LoadScene(const std::filesystem::path& path) {
    return ParseScene(detail::ReadTextFile(path, "scene file"), path.parent_path(),
                      path.filename().string());
}

const std::string& DefaultSceneJson() {
    static const std::string text = kDefaultSceneJson;
    return text;
}

Scene DefaultScene() { return ParseScene(DefaultSceneJson(), ".", "default scene"); }

namespace {

// The voxels of a source that is not a procedure: a slice stack, a .vdb file's named grid, or a
// volume file.
HostVolume ReadSource(const VolumeSource& src) {
    if (src.slices)
        return ReadSliceStack(src.file, {src.geometry.spacing, src.geometry.origin, src.channel});
    if (!src.grid.empty()) return ReadVdb(src.file, src.grid).volume;
    return ReadVolumeFile(src.file);
}

// Builds the scene's objects on demand, each once, after the objects its control volumes read.
class SceneBuilder {
  public:
    SceneBuilder(Context& context, const Scene& scene) : context_(context), scene_(scene) {}

    Volume& Object(const std::string& name) {
        // Objects being built are in built_ already: look for cycles first.
        for (const auto& b : building_) {
            if (b == name) {
                std::string cycle;
                for (const auto& c : building_) cycle += c + " -> ";
                throw InvalidArgument("objects " + cycle + name +
                                      ": a control volume reads an object that needs it");
            }
        }
        if (auto it = built_.find(name); it != built_.end()) return it->second;
        building_.push_back(name);
        const ObjectSpec& obj = scene_.objects.at(name);
        // A CVG object's term is the first step of its filters' chain, on its grid.
        std::optional<CvgTree> term;
        if (obj.cvg) term.emplace(Term(*obj.cvg));
        Volume& volume = built_.emplace(name, term ? Volume(context_, Grid(obj, *term)) : Make(obj))
                             .first->second;
        ApplyFilters(volume, name, obj, term ? &*term : nullptr);
        building_.pop_back();
        return volume;
    }

    // The CVG term of a CVG object, with its grid: deferred CVG operands are inlined, other
    // operands are built.
    CvgTree Term(const CvgTermSpec& t) {
        if (t.object.empty()) {
            CvgTree a = Term(t.operands[0]);  // left to right, so errors come in term order
            CvgTree b = Term(t.operands[1]);
            return CvgTree::Apply(t.op, std::move(a), std::move(b));
        }
        const ObjectSpec& leaf = scene_.objects.at(t.object);
        if (leaf.deferred) return Term(*leaf.cvg);
        return CvgTree::Leaf(Object(t.object), t.object);
    }

    static VolumeGeometry Grid(const ObjectSpec& obj, const CvgTree& tree) {
        if (obj.grid) return *obj.grid;
        if (!obj.grid_spacing) return tree.DefaultGrid();
        const Bounds b = tree.WorldBounds();
        VolumeGeometry g;
        g.spacing = glm::vec3(*obj.grid_spacing);
        for (int a = 0; a < 3; ++a) {
            g.size[a] = std::max(1, int(std::ceil(b.Extent()[a] / *obj.grid_spacing)));
        }
        g.origin = b.Center() - 0.5f * glm::vec3(g.size - 1) * g.spacing;
        return g;
    }

    // Renders `frame.render_object` with `frame`'s view, render settings and image passes: a
    // deferred CVG object by evaluating its term per sample.
    ImageBuffers Render(const Scene& frame) {
        const std::string& name = frame.render_object;
        const ObjectSpec& obj = scene_.objects.at(name);
        std::optional<CvgTree> term;
        const Volume* volume = nullptr;
        if (obj.deferred) {
            building_.push_back(name);
            term.emplace(Term(*obj.cvg));
            building_.pop_back();
        } else {
            volume = &Object(name);
        }
        RenderSettings settings = frame.settings;
        const Camera camera = frame.camera.View(term ? term->WorldBounds() : volume->WorldBounds(),
                                                float(settings.width) / float(settings.height));
        settings.lights = frame.camera.TurnLights(settings.lights, camera);
        // The render filters, with the control volumes they name as the frame defines them
        // (stored ones read objects as built).
        for (const RenderFilterSpec& f : frame.render_filters) {
            settings.filters.push_back(f.make([&](const std::string& control) {
                return Control(frame.controls.at(control), "", nullptr);
            }));
        }
        // The buffers the image passes read, and the PNG's, are rendered too.
        std::vector<BufferKind> needed = {frame.output.png_buffer};
        for (const ImagePass& pass : frame.image)
            for (BufferKind k : detail::ImagePassBuffers(pass)) needed.push_back(k);
        for (BufferKind k : needed)
            if (MarchWrites(k) && std::find(settings.buffers.begin(), settings.buffers.end(), k) ==
                                      settings.buffers.end())
                settings.buffers.push_back(k);
        // The render's table is the frame's own (an animation may move its points); a table is
        // one small upload.
        std::optional<DeviceTransferFunction> tf;
        if (!frame.render_transfer_function.empty())
            tf.emplace(context_, frame.transfer_functions.at(frame.render_transfer_function));
        ImageBuffers image = term ? RenderCvg(*term, Grid(obj, *term), camera, settings)
                                  : volart::Render(*volume, tf ? &*tf : nullptr, camera, settings);
        ApplyImagePasses(image, frame.image);
        return image;
    }

    Volume Take(const std::string& name) {
        Object(name);
        auto node = built_.extract(name);
        return std::move(node.mapped());
    }

    const DeviceTransferFunction& Table(const std::string& name) {
        auto it = tables_.find(name);
        if (it == tables_.end())
            it = tables_
                     .emplace(name,
                              DeviceTransferFunction(context_, scene_.transfer_functions.at(name)))
                     .first;
        return it->second;
    }

  private:
    // The voxels of an object made from a volume source before its filters: loaded or generated.
    Volume Make(const ObjectSpec& obj) {
        const VolumeSource& src = scene_.volumes.at(obj.volume);
        Volume volume = src.procedure ? Volume(context_, src.geometry)
                                      : Volume::FromHost(context_, ReadSource(src));
        volume.set_transform(obj.transform);
        if (src.procedure) Generate(volume, *src.procedure);
        return volume;
    }

    // Control volume `name`; a stored one reads object `self` (`volume`, as it is now) if it names
    // it.
    ControlVolume Control(const ControlSpec& c, const std::string& self, Volume* volume) {
        switch (c.kind) {
            case ControlVolume::Kind::kExpression:
                return ControlVolume::Expressions(context_, c.expressions, c.parameters);
            case ControlVolume::Kind::kProcedure:
                return ControlVolume::Procedures(context_, c.procedures);
            case ControlVolume::Kind::kStored:
                return ControlVolume::Stored(volume && c.object == self ? *volume : Object(c.object),
                                             c.channels, c.boundary);
        }
        throw InvalidArgument("control volume: unknown kind");
    }

    void ApplyFilters(Volume& volume, const std::string& self, const ObjectSpec& obj,
                      const CvgTree* term) {
        const auto reads_self = [&](const ControlSpec& c) {
            return c.kind == ControlVolume::Kind::kStored && c.object == self;
        };
        detail::ApplyModelFilters(
            volume, obj.filters, obj.temporary,
            [&](const std::string& name) {
                const auto it = scene_.controls.find(name);
                return it != scene_.controls.end() && reads_self(it->second)
                           ? it->second.channels
                           : std::vector<std::string>{};
            },
            {[&](const std::string& name) -> const DeviceTransferFunction& { return Table(name); },
             [&](const std::string& name) {
                 return Control(scene_.controls.at(name), self, &volume);
             },
             [&](const std::string& name) {
                 const ControlSpec& c = scene_.controls.at(name);
                 return reads_self(c) ? ChainControl::Own(c.channels)
                                      : ChainControl(Control(c, self, &volume));
             }},
            term);
    }

    Context& context_;
    const Scene& scene_;
    std::map<std::string, Volume> built_;  // node-based: references stay valid as it grows
    std::vector<std::string> building_;
    std::map<std::string, DeviceTransferFunction> tables_;
};

}  // namespace

Volume ModelScene(Context& context, const Scene& scene, const std::string& object) {
    if (!scene.objects.count(object)) {
        std::string names;
        for (const auto& [name, o] : scene.objects) names += (names.empty() ? "" : ", ") + name;
        throw InvalidArgument("no object named '" + object + "' (the scene has: " + names + ")");
    }
    return SceneBuilder(context, scene).Take(object);
}

ImageBuffers RenderScene(Context& context, const Scene& scene) {
    return SceneBuilder(context, scene).Render(scene);
}

struct SceneRenderer::Impl {
    Impl(Context& context, Scene scene)
        : modelling(std::move(scene)), builder(context, modelling) {}
    Scene modelling;
    SceneBuilder builder;  // reads `modelling`
};

SceneRenderer::SceneRenderer(Context& context, Scene modelling)
    : impl_(std::make_unique<Impl>(context, std::move(modelling))) {}
SceneRenderer::~SceneRenderer() = default;
ImageBuffers SceneRenderer::Render(const Scene& scene) { return impl_->builder.Render(scene); }

void ApplyImagePasses(ImageBuffers& image, const std::vector<ImagePass>& passes) {
    struct Apply {
        ImageBuffers& image;
        void operator()(const Outline& o) const { ApplyOutline(image, o); }
        void operator()(const Blur& b) const { ApplyBlur(image, b); }
        void operator()(const Posterize& p) const { ApplyPosterize(image, p); }
        void operator()(const Composite& c) const { ApplyComposite(image, c); }
        void operator()(const DepthCurvature& c) const { ApplyDepthCurvature(image, c); }
        void operator()(const Repaint& r) const { ApplyRepaint(image, r); }
        void operator()(const Sobel& s) const { ApplySobel(image, s); }
        void operator()(const Unsharp& u) const { ApplyUnsharp(image, u); }
        void operator()(const Adjust& a) const { ApplyAdjust(image, a); }
    };
    for (std::size_t i = 0; i < passes.size(); ++i) {
        try {
            std::visit(Apply{image}, passes[i]);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument("image[" + std::to_string(i) + "]: " + e.what());
        }
    }
}

std::vector<std::filesystem::path> WriteOutputs(const OutputSpec& output,
                                                const ImageBuffers& images,
                                                const std::filesystem::path& directory) {
    if (output.name.empty() || output.name.find_first_of("/\\") != std::string::npos)
        throw InvalidArgument("output.name: '" + output.name +
                              "' is not a file name without folders");
    if (output.png && !images.Has(output.png_buffer))
        throw InvalidArgument(std::string("output.buffer: there is no '") +
                              BufferName(output.png_buffer) + "' buffer (written by " +
                              WrittenBy(output.png_buffer) + ")");
    std::error_code ec;
    std::filesystem::create_directories(directory, ec);
    if (ec)
        throw IoError(directory.string() + ": cannot create the output folder: " + ec.message());
    std::vector<std::filesystem::path> written;
    if (output.png) written.push_back(directory / (output.name + ".png"));
    if (output.exr) written.push_back(directory / (output.name + ".exr"));
    // One result: if the EXR fails (a full disk), the PNG of the failed run does not stay either.
    WriteFilesAtomically(written, [&](const std::vector<std::filesystem::path>& temps) {
        std::size_t i = 0;
        if (output.png) WritePng(temps[i++], images, output.png_buffer);
        if (output.exr) WriteExr(temps[i++], images);
    });
    return written;
}

std::vector<std::filesystem::path> WriteSceneOutputs(const Scene& scene, const ImageBuffers& images,
                                                     const std::filesystem::path& directory) {
    return WriteOutputs(scene.output, images, directory);
}

}  // namespace volart
