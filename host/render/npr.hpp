// Internal: f_npr-shade's stroke pass (include/volart/npr.hpp), run by Render after the march over
// the buffers it wrote.
#pragma once

#include <string>
#include <vector>

#include "kernels/render/render_layout.h"
#include "volart/image.hpp"
#include "volart/render.hpp"

namespace volart::detail {

// Throws InvalidArgument naming the setting ("render settings: npr.spacing ...") for impossible
// parameters, or a render that NPR shading cannot follow (curved image planes, rays that are not
// the pixels', no shading).
void ValidateNpr(const RenderSettings& s);

// The buffers the strokes read, which the march must write for them.
std::vector<BufferKind> NprInputs(const NprShading& npr);

// The strokes' parameters and build options for a render whose parameter block is `params`;
// throws InvalidArgument when the spacing puts too many candidates on the object (before any
// device work).
struct NprPlan {
    NprParams params;
    std::string options;  // besides the render's
};
NprPlan PlanNpr(const NprShading& npr, const RenderParams& params, bool perspective);

// Paints the strokes into `out` (colour, ink, tone, stroke) from its depth, normal, shade and id
// buffers. `params_buffer` is the render's parameter block uploaded, `options` the render's build
// options.
void PaintNpr(Context& context, const NprPlan& plan, const RenderParams& params,
              const Buffer& params_buffer, const std::string& options, ImageBuffers& out);

}  // namespace volart::detail
