// f_npr-shade(R, t, N, C_att) (paper 4.2): NPR shading that decides a pixel's colour without the
// sampled colour and paints several pixels from one sample, as strokes on paper.
//
// Strokes are seeded in object space: one candidate per cell of a jittered lattice fixed to the
// rendered grid (cells `spacing` pixels wide where the camera's target lies), so that when the
// camera moves the strokes stay on the object instead of boiling. A candidate draws where it lies
// on the visible surface, within half a cell of the tangent plane at the depth point the ray
// through its image point found (the render's depth, normal, shade and id buffers), and with a
// probability of |N . ray| so that the strokes are evenly spread over the image. Its stroke
// starts at the candidate's image point:
//   kPencil    (Fig 7a) the normal drawn as a stroke: its projection on the image plane, turned by
//              `angle`, gives the direction; strokes are shorter where the normal faces the viewer.
//              Shadow (1 - tone, tone the render's diffuse intensity) makes them darker, wider and
//              denser: a candidate draws with probability density * (1 - light * tone).
//   kHatching  (Fig 7b) prioritised hatching (Salisbury et al. 1994): `layers` layers of straight
//              strokes, layer k turned by 0, 90, 45, -45 degrees from the first, each candidate's
//              stroke of layer k having a priority p in [0, 1); a tone asks for darkness
//              D = density * (1 - tone) and draws the strokes with p < clamp(D * layers - k, 0, 1):
//              light tones draw only the first layer's highest priorities, darker ones add
//              cross-hatching.
// The first layer's direction is the projected normal turned by `angle` (kNormal), the projection
// of `world_direction` at the candidate (kWorld), or that of the first principal curvature
// direction T1 of the curvature buffer (kCurvature; image.hpp), each turned by `angle`.
// A stroke of length L and width W is a slightly bent line (its middle moved sideways by up to
// wobble * L), box-filtered over the pixels (anti-aliased), with a pencil's pressure (darkest in its
// middle) and the paper's grain; where strokes cross their ink multiplies like graphite's:
// ink = 1 - prod(1 - darkness_i * coverage_i). Pixels take paper * (1 - ink) + ink_color * ink,
// strokes stop at nearer surfaces (hatching's also at the edges of the objects drawn), and objects
// not in `ids` keep their rendered colour.
// Deterministic: the same scene and seed give the same bytes (the ink is summed in fixed point).
// The render also writes the buffers ink (coverage alone), tone (the diffuse intensity the strokes
// answer to) and stroke (the first layer's unit image direction: x right, y down).
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace volart {

struct NprShading {
    enum class Style { kPencil, kHatching };
    enum class Direction { kNormal, kWorld, kCurvature };
    static constexpr int kMaxLayers = 4;

    Style style = Style::kPencil;
    float spacing = 5.0f;    // candidates' spacing, pixels at the target's distance: 1 to 64
    float length = 14.0f;    // pixels: 0.5 to 256
    float width = 1.3f;      // pixels: 0.25 to 32
    float darkness = 0.55f;  // ink at a stroke's middle: 0 to 1
    float wobble = 0.08f;    // the middle's sideways bend, in lengths: 0 to 0.5
    float angle = 90.0f;     // degrees the first layer turns from the projected normal (90:
                             // strokes across the normal, along the surface's outline)
    float density = 1.0f;    // pencil: share of candidates drawing in full shadow; hatching:
                             // darkness asked per unit shadow (0 to 4)
    float light = 0.8f;      // pencil: how much light thins the strokes out, 0 to 1
    int layers = 3;          // hatching: 1 to kMaxLayers (pencil draws one)
    Direction direction = Direction::kNormal;
    glm::vec3 world_direction{0.0f, 0.0f, 1.0f};  // kWorld
    glm::vec3 paper{0.96f, 0.94f, 0.89f};          // also the background
    glm::vec3 ink{0.16f, 0.16f, 0.18f};
    float grain = 0.35f;     // how much the paper's grain lightens the ink, 0 to 1
    std::vector<int> ids;    // objects / CVG leaves (the id buffer's values) drawn; empty: all
};

}  // namespace volart
