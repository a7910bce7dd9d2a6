// ApplyDepthCurvature: checks the parameters, buffers and view, then kernels/image/depth_curvature.cl.
#include <cmath>

#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

namespace volart {

void ApplyDepthCurvature(ImageBuffers& image, const DepthCurvature& c) {
    if (!(std::isfinite(c.max_jump) && c.max_jump > 0.0f))
        throw InvalidArgument("depth_curvature: max_jump must be positive");
    if (c.spacing < 1 || c.spacing > 16)
        throw InvalidArgument("depth_curvature: spacing must be 1 to 16 pixels");
    if (!image.Has(BufferKind::kDepth))
        throw InvalidArgument("depth_curvature: needs the 'depth' buffer");
    const ImageView& view = image.view();
    if (!(std::isfinite(view.pixel) && view.pixel > 0.0f))
        throw InvalidArgument("depth_curvature: the image does not say how wide its pixels are "
                              "(an EXR written by volart render carries it)");
    detail::Kernel(image.context(), "image/depth_curvature", "depth_curvature_pass")
        .Args(image.Get(BufferKind::kDepth), cl_int(image.width()), cl_int(image.height()),
              cl_int(view.perspective ? 1 : 0), view.pixel, cl_int(c.spacing), c.max_jump,
              image.Add(BufferKind::kDepthCurvature))
        .Launch2D(std::size_t(image.width()), std::size_t(image.height()), 8, 8);
}

}  // namespace volart
