// Filters of the rendering space (paper 2.2, 4.1-4.4): what a render does to its rays, samples and
// normals, without changing the model. A render's filters are a list (RenderSettings::filters);
// each belongs to one family, and each family runs at one stage of the ray caster, its members in
// the order of the list:
//   geometry  before the volume is read at a sample: Displace
//   cutaway   clipping and cropping: ClipPlane, CropBox (the cut faces are lit by their normal)
//   sample    f(R, t, x, C) -> x' on a sample's colour and opacity per voxel, in DVR at every
//             sample, in iso and MIP at the hit: DepthCue, the volume illustration enhancements of
//             Ebert and Rheingans 2000 (BoundaryEnhance, SilhouetteEnhance, OrientedFade,
//             DistanceColor, ToneShading), ControlScale, ExpressionScale, TransferFunction2D
//   normal    the normal before shading and the normal buffer: NormalDistort, Bump
// The rays themselves come from the ray set and the image plane (ImagePlane, f_ray, and RaySet in
// render.hpp). Each filter's comment below gives its formula; docs/scene-format.md its scene keys;
// tests/reference/render_filters_ref.hpp is the reference the kernels are tested against.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "volart/control.hpp"
#include "volart/expression.hpp"

namespace volart {

// Depth cueing: with d the sample's depth in [0, 1] between `near` and `far` (world distances
// along the ray; both 0: where the rays meet and leave the marched box's bounding sphere), raised to
// `exponent`, the colour loses `desaturation` * d of its saturation and then moves `amount` * d
// towards `color` (the background when not given).
struct DepthCue {
    float near = 0.0f, far = 0.0f;
    float amount = 0.6f;
    float desaturation = 0.5f;
    float exponent = 1.0f;
    std::optional<glm::vec3> color;
};

// Boundary enhancement: opacity times constant + scale * (|grad f| * gradient_scale)^exponent
// (Ebert and Rheingans: k_gc, k_gs, k_ge). gradient_scale 0: 1 / (the transfer function's value
// range per voxel), so a jump across the whole range within one voxel gives 1.
struct BoundaryEnhance {
    float constant = 0.0f, scale = 1.0f, exponent = 0.5f;
    float gradient_scale = 0.0f;
};

// Silhouette enhancement: opacity times constant + scale * (1 - |n.v|)^exponent (k_sc, k_ss,
// k_se), v the view direction; no silhouette where the gradient vanishes.
struct SilhouetteEnhance {
    float constant = 0.0f, scale = 1.0f, exponent = 1.0f;
};

// Oriented fading: opacity times 1 - amount * max(n.D, 0)^exponent, n the normal facing the viewer,
// D `direction` (world; towards the viewer when not given: what faces the viewer fades).
struct OrientedFade {
    std::optional<glm::vec3> direction;
    float amount = 0.8f, exponent = 2.0f;
};

// Distance colour blending: c' = (1 - w) c + w * color, w = scale * d^exponent (k_ds, k_de), d the
// depth as for DepthCue.
struct DistanceColor {
    glm::vec3 color{0.15f, 0.25f, 0.55f};
    float near = 0.0f, far = 0.0f;
    float scale = 0.8f, exponent = 1.0f;
};

// Tone shading after Gooch et al. 1998: with w = (1 + l.n) / 2 for the scene's first light,
// c' = w (warm + beta c) + (1 - w)(cool + alpha c).
struct ToneShading {
    glm::vec3 warm{0.45f, 0.4f, 0.0f}, cool{0.0f, 0.0f, 0.45f};
    float alpha = 0.25f, beta = 0.6f;
};

// What ControlScale and ExpressionScale change.
enum class ScaleTarget { kOpacity, kColor };

// Opacity or colour times mix(1, C(x), amount) for a control volume C read at the sample's world
// point (resolution-independent: a control finer than the grid shows its detail). Opacity takes a
// 1-component control; colour 1 (grey) or 3 (rgb). Values below 0 count as 0.
struct ControlScale {
    ControlVolume control;
    ScaleTarget target = ScaleTarget::kOpacity;
    float amount = 1.0f;
};

// The same with expressions (1 component, or 3 for colour) that may read, besides x y z u v w and
// their own parameters, the sample's variables: t (distance along the ray), value, gradient
// (its magnitude, world units), vx vy vz (unit vector towards the eye), lx ly lz (towards the
// first light), ndotl and ndotv. ParseRenderExpression parses with those names. Values below 0 and
// NaN (sqrt(-1)) count as 0. They run one ray a work-item (no 16-lane form).
struct ExpressionScale {
    std::vector<Expression> expressions;
    std::vector<float> parameters;  // values of the expressions' own parameters, in order
    ScaleTarget target = ScaleTarget::kOpacity;
    float amount = 1.0f;
};

// The sample variables' names, in the order the device passes them.
const std::vector<std::string>& SampleVariableNames();
// Parses a render expression: `parameters` are its own parameters, after the sample variables.
Expression ParseRenderExpression(const std::string& text,
                                 const std::vector<std::string>& parameters = {});

// A two-dimensional transfer function over value and gradient magnitude (Kniss et al. 2002):
// widgets, each a box in (value, gradient) with a colour and an opacity per voxel that fall off
// linearly over `softness` of the box's half-size towards its edges; where widgets overlap the
// more opaque one's colour wins and the opacities add (capped at 1). Rasterised into a table of
// value_bins x gradient_bins over [value_min, value_max] x [0, gradient_max], read bilinearly.
// It replaces the sample's colour and opacity (the render then needs no 1-D transfer function).
struct TransferFunction2D {
    struct Widget {
        float value_min = 0.0f, value_max = 1.0f;
        float gradient_min = 0.0f, gradient_max = 1.0f;
        glm::vec3 color{1.0f};
        float opacity = 0.5f;
        float softness = 0.5f;
    };
    std::vector<Widget> widgets;
    float value_min = 0.0f, value_max = 1.0f;
    float gradient_max = 1.0f;
    int value_bins = 256, gradient_bins = 64;
};

// A clipping plane through `point` (world) keeping the side `normal` points to. Samples of the
// kept side within `thickness` (world; 0: one step) of the plane lie on the cut face and are lit
// by the plane's normal, so a cut through solid matter shows a lit face.
struct ClipPlane {
    glm::vec3 point{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    float thickness = 0.0f;
};

// A cropping box (world, axis-aligned) keeping what lies inside; cut faces as for ClipPlane.
struct CropBox {
    glm::vec3 min{0.0f}, max{0.0f};
    float thickness = 0.0f;
};

// Render-time geometry (4.4), the render-space twin of f_distort: each sample is read at
// x + amount * C(x) for a 3-component control volume C (world units). Nothing is materialised;
// empty space is not skipped (the skip map no longer applies).
struct Displace {
    ControlVolume control;
    float amount = 1.0f;
};

// f_distort on the normal (4.2): n' = normalise(n + amount * C(x)), C 3 components.
struct NormalDistort {
    ControlVolume control;
    float amount = 1.0f;
};

// Bump mapping from a scalar control volume h (noise, expression, stored): the normal tilts
// against the part of grad h across it, n' = normalise(n - amount (grad h - (grad h . n) n)),
// grad h by central differences `step` apart (world; 0: the grid's smallest spacing).
struct Bump {
    ControlVolume control;
    float amount = 1.0f;
    float step = 0.0f;
};

using RenderFilter =
    std::variant<DepthCue, BoundaryEnhance, SilhouetteEnhance, OrientedFade, DistanceColor,
                 ToneShading, ControlScale, ExpressionScale, TransferFunction2D, ClipPlane,
                 CropBox, Displace, NormalDistort, Bump>;

// The filter's name as scene files spell it ("depth_cue", "boundary", ...).
const char* RenderFilterName(const RenderFilter& filter);

}  // namespace volart
