// Internal: a scene from JSON already parsed, for the frames of an animation (animation.cpp),
// which patch the document before each frame's parse.
#pragma once

#include <filesystem>
#include <string>

#include "host/scene/json_node.hpp"
#include "volart/scene.hpp"

namespace volart::detail {

Scene ParseScene(const json& doc, const std::filesystem::path& base_dir, const std::string& origin);

}  // namespace volart::detail
