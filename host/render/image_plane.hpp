// Internal: f_ray's curved image plane (include/volart/render.hpp, ImagePlane) on the host: its
// checks and its control points for the ray caster (kernels/render/ray.clh evaluates the plane).
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "kernels/render/render_layout.h"
#include "volart/render.hpp"

namespace volart::detail {

// A uniform Catmull-Rom segment p0 .. p3 at f in [0, 1], and its derivative by f; the same
// polynomial as cr_eval in ray.clh.
glm::vec3 CatmullRom(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3, float f,
                     glm::vec3* derivative);

// The plane point (camera frame) at image point (s, t) in [0, 1]^2 and its unnormalised normal,
// as ray.clh evaluates them; `half` is half the flat plane's width and height.
glm::vec3 ImagePlanePoint(const ImagePlane& plane, glm::vec2 half, bool perspective, float s,
                          float t, glm::vec3* normal);

// Checks the plane (InvalidArgument "render settings: image_plane...: ...": too few or too many
// points, non-finite points, a fold, points behind the eye, a vanishing normal), sets its counts
// in `params` and returns its control points (one unused point for the flat plane).
std::vector<cl_float4> PackImagePlane(const ImagePlane& plane, glm::vec2 half, bool perspective,
                                      RenderParams& params);

}  // namespace volart::detail
