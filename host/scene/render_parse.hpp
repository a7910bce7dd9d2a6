// Internal: the render's filters, image plane, ray set and NPR shading in scene files
// (docs/scene-format.md, "render.filters", "render.image_plane", "render.rays", "render.npr").
#pragma once

#include "host/scene/json_node.hpp"
#include "volart/scene.hpp"

namespace volart::detail {

// One entry of render.filters; control volumes are named and resolved when the scene renders.
RenderFilterSpec ParseRenderFilter(const Node& n);
ImagePlane ParseImagePlane(const Node& n);
RaySet ParseRaySet(const Node& n);
// render.npr: f_npr-shade's strokes.
NprShading ParseNpr(const Node& n);

}  // namespace volart::detail
