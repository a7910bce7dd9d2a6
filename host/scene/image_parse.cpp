// Scene-file parsers of the image stage: one table entry per pass kind, its keys beside it. The
// library checks the values again when the pass runs.
#include "host/scene/image_parse.hpp"

#include <functional>

namespace volart::detail {
namespace {

struct Kind {
    const char* name;
    std::vector<std::string> keys;
    std::function<ImagePass(const Node&)> make;
};

const std::vector<Kind>& Kinds() {
    static const std::vector<Kind> kKinds = {
        {"outline", {"depth_jump", "crease_angle", "ids", "width", "color", "darkness"},
         [](const Node& n) -> ImagePass {
             Outline o;
             if (auto v = n.Get("depth_jump")) o.depth_jump = v->Float(1e-6, 1e6);
             if (auto v = n.Get("crease_angle")) o.crease_angle = v->Float(0, 180);
             if (auto v = n.Get("ids")) o.ids = v->Bool();
             if (auto v = n.Get("width")) o.width = v->Int(1, 8);
             if (auto v = n.Get("color")) o.color = v->Color();
             if (auto v = n.Get("darkness")) o.darkness = v->Float(0, 1);
             return o;
         }},
    };
    return kKinds;
}

}  // namespace

ImagePass ParseImagePass(const Node& n) { return TypedEntry(n, Kinds(), "image pass").make(n); }

std::vector<BufferKind> ImagePassBuffers(const ImagePass& pass) {
    const Outline& o = std::get<Outline>(pass);
    std::vector<BufferKind> kinds = {BufferKind::kDepth, BufferKind::kNormal};
    if (o.ids) kinds.push_back(BufferKind::kId);
    return kinds;
}

}  // namespace volart::detail
