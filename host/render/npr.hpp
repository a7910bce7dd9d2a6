// Internal: f_npr-shade's stroke pass (include/volart/npr.hpp), run by Render after the march over
// the buffers it wrote.
#pragma once

#include <string>

#include "kernels/render/render_layout.h"
#include "volart/image.hpp"
#include "volart/render.hpp"

namespace volart::detail {

// Throws InvalidArgument naming the setting ("render settings: npr.spacing ...") for impossible
// parameters, or a render that NPR shading cannot follow (curved image planes, rays that are not
// the pixels', no shading).
void ValidateNpr(const RenderSettings& s);

// The buffers the strokes read, which the march must write for them.
inline constexpr BufferKind kNprInputs[] = {BufferKind::kDepth, BufferKind::kNormal,
                                            BufferKind::kShade, BufferKind::kId};

// Paints the strokes into `out` (colour, ink, tone, stroke) from its depth, normal, shade and id
// buffers. `params` is the render's parameter block (and `params_buffer` its upload), `options`
// the render's build options, `world_per_pixel` a pixel's width at the camera's target.
void PaintNpr(Context& context, const NprShading& npr, const RenderParams& params,
              const Buffer& params_buffer, const std::string& options, float world_per_pixel,
              ImageBuffers& out);

}  // namespace volart::detail
