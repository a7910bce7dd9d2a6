// Internal: the render's filters, image plane, ray set and NPR shading in scene files
// (docs/scene-format.md, "render.filters", "render.image_plane", "render.rays", "render.npr").
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "host/scene/json_node.hpp"
#include "volart/scene.hpp"

namespace volart::detail {

// The attributes C_att (render_filters.hpp) that the filters of one render write, by name: slot
// i is names[i].
struct RenderAttributes {
    std::vector<std::string> names;
};

// One entry of render.filters; control volumes are named and resolved when the scene renders.
// Filters that write attributes add their names to `attributes`.
RenderFilterSpec ParseRenderFilter(const Node& n, RenderAttributes& attributes);
// Whether `name` is a render filter kind ("depth_cue", ...), which a macro may not be named.
bool IsRenderFilterKind(const std::string& name);
// The list render.filters, whose entries may name a macro-filter of `macros` (the scene's
// "macros": each a list of filters, itself possibly naming others) in place of a filter kind;
// `check` sees each filter with its node.
void ParseRenderFilters(const Node& list, const std::map<std::string, Node>& macros,
                        const std::function<void(const Node&, const RenderFilterSpec&)>& check,
                        std::vector<RenderFilterSpec>& out);
ImagePlane ParseImagePlane(const Node& n);
RaySet ParseRaySet(const Node& n);
// render.npr: f_npr-shade's strokes.
NprShading ParseNpr(const Node& n);

}  // namespace volart::detail
