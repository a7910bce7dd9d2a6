// Scene-file parsers of the image stage: one table entry per pass kind, its keys beside it. The
// library checks the values again when the pass runs.
#include "host/scene/image_parse.hpp"

#include <functional>

#include "volart/error.hpp"

namespace volart::detail {
namespace {

struct Kind {
    const char* name;
    std::vector<std::string> keys;
    std::function<ImagePass(const Node&)> make;
};

BufferKind Buffer(const Node& n, const char* key, BufferKind fallback) {
    if (auto v = n.Get(key)) {
        try {
            return ParseBufferKind(v->String());
        } catch (const InvalidArgument& e) {
            v->Fail(e.what());
        }
    }
    return fallback;
}

const std::vector<Kind>& Kinds() {
    static const std::vector<Kind> kKinds = {
        {"outline",
         {"depth_jump", "crease_angle", "ids", "width", "color", "darkness", "near", "far",
          "width_far", "darkness_far"},
         [](const Node& n) -> ImagePass {
             Outline o;
             if (auto v = n.Get("depth_jump")) o.depth_jump = v->Float(1e-6, 1e6);
             if (auto v = n.Get("crease_angle")) o.crease_angle = v->Float(0, 180);
             if (auto v = n.Get("ids")) o.ids = v->Bool();
             if (auto v = n.Get("width")) o.width = v->Int(1, 8);
             if (auto v = n.Get("color")) o.color = v->Color();
             if (auto v = n.Get("darkness")) o.darkness = v->Float(0, 1);
             if (auto v = n.Get("near")) o.near = v->Float(0, 1e9);
             if (auto v = n.Get("far")) o.far = v->Float(0, 1e9);
             if (auto v = n.Get("width_far")) o.width_far = v->Int(1, 8);
             if (auto v = n.Get("darkness_far")) o.darkness_far = v->Float(0, 1);
             if (o.far > 0 && o.far <= o.near) n.At("far").Fail("must be beyond near");
             return o;
         }},
        {"blur",
         {"buffer", "sigma"},
         [](const Node& n) -> ImagePass {
             Blur b;
             b.buffer = Buffer(n, "buffer", b.buffer);
             if (auto v = n.Get("sigma")) b.sigma = v->Float(0.3, 32);
             return b;
         }},
        {"posterize",
         {"buffer", "levels"},
         [](const Node& n) -> ImagePass {
             Posterize p;
             p.buffer = Buffer(n, "buffer", p.buffer);
             if (auto v = n.Get("levels")) p.levels = v->Int(2, 256);
             return p;
         }},
        {"composite",
         {"mode", "source", "target", "amount", "color"},
         [](const Node& n) -> ImagePass {
             Composite c;
             if (auto v = n.Get("mode"))
                 c.mode = v->Choice<Composite::Mode>({{"multiply", Composite::Mode::kMultiply},
                                                      {"screen", Composite::Mode::kScreen},
                                                      {"over", Composite::Mode::kOver}});
             c.source = Buffer(n, "source", c.source);
             c.target = Buffer(n, "target", c.target);
             if (auto v = n.Get("amount")) c.amount = v->Float(0, 1);
             if (auto v = n.Get("color")) c.color = v->Color();
             return c;
         }},
        {"sobel",
         {"buffer"},
         [](const Node& n) -> ImagePass { return Sobel{Buffer(n, "buffer", Sobel{}.buffer)}; }},
        {"unsharp",
         {"buffer", "sigma", "amount", "threshold"},
         [](const Node& n) -> ImagePass {
             Unsharp u;
             u.buffer = Buffer(n, "buffer", u.buffer);
             if (auto v = n.Get("sigma")) u.sigma = v->Float(0.3, 32);
             if (auto v = n.Get("amount")) u.amount = v->Float(0, 10);
             if (auto v = n.Get("threshold")) u.threshold = v->Float(0, 1e6);
             return u;
         }},
        {"adjust",
         {"buffer", "brightness", "contrast", "saturation", "gamma"},
         [](const Node& n) -> ImagePass {
             Adjust a;
             a.buffer = Buffer(n, "buffer", a.buffer);
             if (auto v = n.Get("brightness")) a.brightness = v->Float(-1, 1);
             if (auto v = n.Get("contrast")) a.contrast = v->Float(0, 10);
             if (auto v = n.Get("saturation")) a.saturation = v->Float(0, 10);
             if (auto v = n.Get("gamma")) a.gamma = v->Float(0.1, 10);
             return a;
         }},
        {"depth_curvature",
         {"max_jump", "spacing"},
         [](const Node& n) -> ImagePass {
             DepthCurvature c;
             if (auto v = n.Get("max_jump")) c.max_jump = v->Float(1e-6, 1e6);
             if (auto v = n.Get("spacing")) c.spacing = v->Int(1, 16);
             return c;
         }},
        {"repaint",
         {"style", "direction", "angle", "spacing", "length", "width", "darkness", "density",
          "gamma", "max_jump", "paper", "ink", "seed"},
         [](const Node& n) -> ImagePass {
             Repaint r;
             r.style =
                 n.At("style").Choice<Repaint::Style>({{"pen_and_ink", Repaint::Style::kPenAndInk},
                                                       {"stipple", Repaint::Style::kStipple}});
             if (auto v = n.Get("direction"))
                 r.direction = v->Choice<Repaint::Direction>(
                     {{"curvature", Repaint::Direction::kCurvature},
                      {"depth_isolines", Repaint::Direction::kDepthIsolines},
                      {"fixed", Repaint::Direction::kFixed}});
             if (auto v = n.Get("angle")) r.angle = v->Float(-3600, 3600);
             if (auto v = n.Get("spacing")) r.spacing = v->Float(1, 64);
             if (auto v = n.Get("length")) r.length = v->Float(1, 256);
             if (auto v = n.Get("width")) r.width = v->Float(0.25, 16);
             if (auto v = n.Get("darkness")) r.darkness = v->Float(0, 1);
             if (auto v = n.Get("density")) r.density = v->Float(0, 4);
             if (auto v = n.Get("gamma")) r.gamma = v->Float(0.1, 10);
             if (auto v = n.Get("max_jump")) r.max_jump = v->Float(1e-6, 1e6);
             if (auto v = n.Get("paper")) r.paper = v->Color();
             if (auto v = n.Get("ink")) r.ink = v->Color();
             if (auto v = n.Get("seed")) r.seed = std::uint32_t(v->Int(0, 4294967295L));
             return r;
         }},
    };
    return kKinds;
}

}  // namespace

ImagePass ParseImagePass(const Node& n) { return TypedEntry(n, Kinds(), "image pass").make(n); }

std::vector<BufferKind> ImagePassBuffers(const ImagePass& pass) {
    struct Reads {
        std::vector<BufferKind> operator()(const Outline& o) const {
            std::vector<BufferKind> kinds = {BufferKind::kDepth, BufferKind::kNormal};
            if (o.ids) kinds.push_back(BufferKind::kId);
            return kinds;
        }
        std::vector<BufferKind> operator()(const Blur& b) const { return {b.buffer}; }
        std::vector<BufferKind> operator()(const Posterize& p) const { return {p.buffer}; }
        std::vector<BufferKind> operator()(const Composite& c) const { return {c.source, c.target}; }
        std::vector<BufferKind> operator()(const DepthCurvature&) const { return {BufferKind::kDepth}; }
        std::vector<BufferKind> operator()(const Sobel& s) const { return {s.buffer}; }
        std::vector<BufferKind> operator()(const Unsharp& u) const { return {u.buffer}; }
        std::vector<BufferKind> operator()(const Adjust& a) const { return {a.buffer}; }
        std::vector<BufferKind> operator()(const Repaint& r) const {
            std::vector<BufferKind> kinds = {BufferKind::kDepth, BufferKind::kShade};
            if (r.direction == Repaint::Direction::kCurvature)
                kinds.push_back(BufferKind::kCurvature);
            return kinds;
        }
    };
    return std::visit(Reads{}, pass);
}

}  // namespace volart::detail
