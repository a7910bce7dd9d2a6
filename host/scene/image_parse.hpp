// Internal: the scene's image stage (docs/scene-format.md, "image"): a list of passes over the
// render's buffers, one table entry per pass kind with its keys.
#pragma once

#include "host/scene/json_node.hpp"
#include "volart/scene.hpp"

namespace volart::detail {

ImagePass ParseImagePass(const Node& n);
// The buffers a pass reads, which the scene renders whether or not render.buffers names them.
std::vector<BufferKind> ImagePassBuffers(const ImagePass& pass);

}  // namespace volart::detail
