// ApplyRepaint (f_repaint): checks the parameters and buffers, then kernels/image/repaint.cl's
// two passes over the image (draw the candidates' strokes into ink sums that start at 0, put the
// ink on paper).
#include <cmath>

#include "host/core/cl.hpp"
#include "host/image/blue_noise.hpp"
#include "kernels/image/repaint_layout.h"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

namespace volart {

void ApplyRepaint(ImageBuffers& image, const Repaint& r) {
    auto require = [](bool ok, const std::string& what) {
        if (!ok) throw InvalidArgument("repaint: " + what);
    };
    auto in = [](float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    require(in(r.spacing, 1, 64), "spacing must be 1 to 64 pixels");
    require(in(r.length, 1, 256), "length must be 1 to 256 pixels");
    require(in(r.width, 0.25f, 16), "width must be 0.25 to 16 pixels");
    require(in(r.darkness, 0, 1), "darkness must be 0 to 1");
    require(in(r.density, 0, 4), "density must be 0 to 4");
    require(in(r.gamma, 0.1f, 10), "gamma must be 0.1 to 10");
    require(std::isfinite(r.max_jump) && r.max_jump > 0, "max_jump must be positive");
    require(in(r.angle, -3600, 3600), "angle must be finite degrees");
    const auto colour = [&](glm::vec3 c) {
        return in(c.x, 0, 1) && in(c.y, 0, 1) && in(c.z, 0, 1);
    };
    require(colour(r.paper) && colour(r.ink), "paper and ink must be colours in [0, 1]");
    const bool curvature =
        r.style == Repaint::Style::kPenAndInk && r.direction == Repaint::Direction::kCurvature;
    for (BufferKind k : {BufferKind::kDepth, BufferKind::kShade})
        require(image.Has(k), std::string("needs the '") + BufferName(k) + "' buffer");
    require(!curvature || image.Has(BufferKind::kCurvature),
            "direction 'curvature' needs the 'curvature' buffer");
    const ImageView& view = image.view();
    RepaintParams p{};
    p.paper = detail::Float4(r.paper, 1.0f);
    p.ink = detail::Float4(r.ink, 1.0f);
    p.right = detail::Float4(view.right);
    p.up = detail::Float4(view.up);
    p.spacing = r.spacing;
    p.length = r.length;
    p.width = r.width;
    p.darkness = r.darkness;
    p.density = r.density;
    p.gamma = r.gamma;
    p.max_jump = r.max_jump;
    p.turn_cos = std::cos(glm::radians(r.angle));
    p.turn_sin = std::sin(glm::radians(r.angle));
    p.width_px = image.width();
    p.height_px = image.height();
    p.cells_x = int(std::ceil(float(image.width()) / r.spacing));
    const int cells_y = int(std::ceil(float(image.height()) / r.spacing));
    p.cells = p.cells_x * cells_y;
    p.seed = r.seed;
    // The mask tiles the grid of cells from an offset of the seed's.
    const glm::ivec2 mask = detail::BlueNoiseOffset(r.seed);
    p.mask_x = mask.x;
    p.mask_y = mask.y;
    const int direction = r.direction == Repaint::Direction::kCurvature       ? 0
                          : r.direction == Repaint::Direction::kDepthIsolines ? 1
                                                                              : 2;
    const std::string options =
        " -DREPAINT_STIPPLE=" + std::to_string(int(r.style == Repaint::Style::kStipple)) +
        " -DREPAINT_DIRECTION=" + std::to_string(direction);
    Context& ctx = image.context();
    const Buffer params = ctx.Upload(&p, sizeof p);
    const int pixels = image.width() * image.height();
    const std::vector<float>& ranks = detail::BlueNoiseRanks();
    const Buffer priorities = ctx.Upload(ranks.data(), ranks.size() * sizeof(float));
    Buffer ink = ctx.Scratch(std::size_t(pixels) * sizeof(cl_uint));
    const Buffer& depth = image.Get(BufferKind::kDepth);
    ctx.FillFloat(ink, 0.0f);  // the ink sums: 0.0f's bits are those of 0u
    detail::Kernel(ctx, "image/repaint", "repaint_strokes", options)
        .Args(params, depth, image.Get(BufferKind::kShade),
              curvature ? image.Get(BufferKind::kCurvature) : depth, priorities, ink)
        .Launch1D(std::size_t(p.cells), 64);
    detail::Kernel(ctx, "image/repaint", "repaint_resolve", options)
        .Args(params, ink, image.Add(BufferKind::kColor), image.Add(BufferKind::kInk))
        .Launch2D(std::size_t(image.width()), std::size_t(image.height()), 8, 8);
}

}  // namespace volart
