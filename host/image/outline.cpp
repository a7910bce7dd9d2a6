// ApplyOutline: checks the parameters and buffers, then kernels/image/outline.cl over the image.
#include <algorithm>
#include <cmath>

#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

namespace volart {

void ApplyOutline(ImageBuffers& image, const Outline& o) {
    auto require = [](bool ok, const std::string& what) {
        if (!ok) throw InvalidArgument("outline: " + what);
    };
    require(std::isfinite(o.depth_jump) && o.depth_jump > 0.0f, "depth_jump must be positive");
    require(o.crease_angle >= 0.0f && o.crease_angle <= 180.0f,
            "crease_angle must be 0 to 180 degrees");
    require(o.width >= 1 && o.width <= 8, "width must be 1 to 8 pixels");
    require(std::isfinite(o.color.x) && std::isfinite(o.color.y) && std::isfinite(o.color.z),
            "color must be finite");
    require(o.darkness >= 0.0f && o.darkness <= 1.0f, "darkness must be in [0, 1]");
    require(std::isfinite(o.near) && std::isfinite(o.far) && o.near >= 0.0f && o.far >= 0.0f,
            "near and far must be finite distances, 0 or more");
    require(o.width_far >= 1 && o.width_far <= 8, "width_far must be 1 to 8 pixels");
    require(o.darkness_far >= 0.0f && o.darkness_far <= 1.0f, "darkness_far must be in [0, 1]");
    for (BufferKind k : {BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal})
        require(image.Has(k), std::string("needs the '") + BufferName(k) + "' buffer");
    require(!o.ids || image.Has(BufferKind::kId),
            "needs the 'id' buffer (render it, or set ids to false)");
    const Buffer& depth = image.Get(BufferKind::kDepth);
    const Buffer& id = o.ids ? image.Get(BufferKind::kId) : depth;
    const float cos_crease =
        float(std::cos(double(o.crease_angle) * 3.14159265358979323846 / 180.0));
    Context& ctx = image.context();
    const float crease = o.crease_angle >= 180.0f ? -2.0f : cos_crease;
    const int lanes = ctx.filter_lanes();
    const int reach = std::max(o.width, o.far > o.near ? o.width_far : 1);
    const std::string options =
        " -DLANES=" + std::to_string(lanes) + " -DREACH=" + std::to_string(reach);
    const glm::ivec3 size{image.width(), image.height(), 1};
    const Buffer planes = ctx.Scratch(image.Get(BufferKind::kNormal).bytes());
    detail::Kernel(ctx, "image/outline", "outline_planes", options)
        .Args(image.Get(BufferKind::kNormal), cl_int(image.width()), cl_int(image.height()), planes)
        .LaunchRows(size, lanes);
    detail::Kernel(ctx, "image/outline", "outline", options)
        .Args(depth, planes, id, cl_int(o.ids ? 1 : 0), cl_int(image.width()),
              cl_int(image.height()), o.depth_jump, crease, cl_int(o.width),
              detail::Float4(o.color, o.darkness), o.near, o.far, cl_int(o.width_far),
              o.darkness_far, image.Add(BufferKind::kColor))
        .LaunchRows(size, lanes);
}

}  // namespace volart
