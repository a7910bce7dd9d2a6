// Image-space passes (paper 2.3, 5): f_image(IM, C_att) -> IM', run on the device over the image
// buffers a render forwards (include/volart/image.hpp), in place, so passes chain with nothing
// going back to the host. Each checks its parameters and the buffers it needs first (an
// InvalidArgument naming them). tests/reference/image_ref.hpp is their reference.
#pragma once

#include <glm/glm.hpp>

#include "volart/image.hpp"

namespace volart {

// Outlines from distance information (paper 4.4, Fig 8). A pixel that shows an object lies on a
// line when some pixel within `width` pixels of it (a disc)
//   - lies behind it by more than `depth_jump` times its own depth, or shows nothing: the line
//     follows the silhouette and the jumps in depth relative to the distance from the eye, so an
//     object gives the same lines near or far; or
//   - is not in front of it and has a normal turned by more than `crease_angle` degrees (180: no
//     creases), or (with `ids`) belongs to another object or CVG leaf.
// Only the front side of a depth jump draws, so lines are `width` pixels wide. Line pixels move
// `darkness` of the way to `color`, and their alpha as far to 1. Needs the depth and normal
// buffers, and the id buffer with `ids`.
struct Outline {
    float depth_jump = 0.05f;    // > 0
    float crease_angle = 60.0f;  // degrees, 0 to 180
    bool ids = true;
    int width = 1;               // pixels, 1 to 8
    glm::vec3 color{0.0f};
    float darkness = 1.0f;       // 0 to 1
};

// Draws the outlines onto `image`'s colour buffer.
void ApplyOutline(ImageBuffers& image, const Outline& outline);

}  // namespace volart
