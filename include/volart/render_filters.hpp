// Filters of the rendering space (paper 2.2, 4.1-4.4): what a render does to its rays, samples and
// normals, without changing the model. A render's filters are a list (RenderSettings::filters);
// each belongs to one family, and each family runs at one stage of the ray caster, its members in
// the order of the list:
//   geometry  before the volume is read at a sample: Displace
//   cutaway   clipping and cropping: ClipPlane, CropBox (the cut faces are lit by their normal)
//   sample    f(R, t, x, C) -> x' on a sample's colour and opacity per voxel, in DVR at every
//             sample, in iso and MIP at the hit: DepthCue, the volume illustration enhancements of
//             Ebert and Rheingans 2000 (BoundaryEnhance, SilhouetteEnhance, OrientedFade,
//             DistanceColor, ToneShading), ControlScale, ExpressionScale, TransferFunction2D,
//             Hypertexture, NprIntensity, SolidTexture
//   normal    the normal before shading and the normal buffer: NormalDistort, Bump
// Sample filters of one render can pass values on through the sample's attributes C_att (paper
// 4.5: kAttributes slots, written by NprIntensity and by ControlScale and ExpressionScale with
// ScaleTarget::kAttribute, read by ExpressionScale and SolidTexture): a chain of them is a
// macro-filter, which scene files name and reuse ("macros", docs/scene-format.md). Attributes start
// at 0 at every sample.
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

// The sample's attributes C_att (above).
constexpr int kAttributes = 4;

// What ControlScale and ExpressionScale change: opacity and colour are multiplied; an attribute
// (slot `into`) is set to the value.
enum class ScaleTarget { kOpacity, kColor, kAttribute };

// Opacity or colour times mix(1, C(x), amount) for a control volume C read at the sample's world
// point (resolution-independent: a control finer than the grid shows its detail). Opacity takes a
// 1-component control; colour 1 (grey) or 3 (rgb). Values below 0 count as 0.
struct ControlScale {
    ControlVolume control;
    ScaleTarget target = ScaleTarget::kOpacity;
    float amount = 1.0f;
    int into = 0;  // kAttribute: the slot set to the control's first component
};

// The same with expressions (1 component, or 3 for colour) that may read, besides x y z u v w and
// their own parameters, the sample's variables: t (distance along the ray), value, gradient
// (its magnitude, world units), vx vy vz (unit vector towards the eye), lx ly lz (towards the
// first light), ndotl and ndotv. ParseRenderExpression parses with those names. Values below 0 and
// NaN (sqrt(-1)) count as 0. They run one ray a work-item (no 16-lane form). The expressions'
// own parameters are `parameters` values, then the attributes of slots `attribute_inputs`, in
// the order ParseRenderExpression was given their names.
struct ExpressionScale {
    std::vector<Expression> expressions;
    std::vector<float> parameters;  // values of the expressions' own parameters, in order
    ScaleTarget target = ScaleTarget::kOpacity;
    float amount = 1.0f;
    int into = 0;                       // kAttribute: the slot set to the first expression
    std::vector<int> attribute_inputs;  // slots read by the parameters after `parameters`
};

// f_npr-shade -> intensity (paper 4.5, the first step of Fig 9a's macro-filter): a simple shading
// of the sample, ambient + diffuse of the lights as the shade buffer has it (material ambient times
// the ambient light's mean, plus material diffuse times each light's mean colour times max(n.l, 0)
// with the normal facing the viewer), set into attribute `into`; the colour is left as it is.
struct NprIntensity {
    int into = 0;
};

// f_texture(R, t, C_att) (paper 4.5): a solid texture v(x) in [0, 1] at the sample's world point
// x, used as colour, opacity or ink paths. Patterns, with p = x - center, s = axis . p / period:
//   kStripes     0.5 + 0.5 sin(2 pi s)
//   kRings       0.5 + 0.5 sin(2 pi r / period), r the distance of x from the line through center
//                along axis
//   kChecker     (floor(x / period) summed over the axes) mod 2
//   kNoise       clamp(0.5 + 0.5 fBm(p / period, octaves), 0, 1) (lacunarity 2, gain 0.5)
//   kMarble      0.5 + 0.5 sin(2 pi (s + turbulence * turb(p / period, octaves)))
//   kExpression  clamp(expression, 0, 1): a render expression (ParseRenderExpression), reading
//                the sample's variables and the attributes `attribute_inputs` after its
//                `parameters`, as ExpressionScale's
// Targets: kColor sets the colour to mix(color_a, color_b, v); kOpacity multiplies the opacity
// by v; kInk draws ink paths: where v < d (d the density: `density`, times attribute
// `density_attribute` when it is >= 0) the colour is color_b (ink), elsewhere color_a (paper),
// with an edge `softness` wide in v: for stripes the paths are lines whose width grows with d,
// so that the ink is denser where d is higher. Only samples whose value lies in `value_range`
// (when given: a transfer-function region) are textured.
struct SolidTexture {
    enum class Pattern { kStripes, kRings, kChecker, kNoise, kMarble, kExpression };
    enum class Target { kColor, kOpacity, kInk };
    Pattern pattern = Pattern::kStripes;
    Target target = Target::kColor;
    glm::vec3 axis{0.0f, 0.0f, 1.0f};
    glm::vec3 center{0.0f};
    float period = 4.0f;  // world units
    float turbulence = 0.5f;
    int octaves = 4;
    std::optional<Expression> expression;
    std::vector<float> parameters;
    std::vector<int> attribute_inputs;
    glm::vec3 color_a{1.0f}, color_b{0.0f};
    float density = 0.5f;
    int density_attribute = -1;
    float softness = 0.05f;
    std::optional<glm::vec2> value_range;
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

// f_hypertexture(R, t, d, C_att) -> (opacity, colour) (paper 4.6; Perlin and Hoffert 1989): a
// density at every DVR sample from a signed distance channel d of the rendered volume (world
// units, negative inside, e.g. DistanceVolume(..., kSurface, signed)), shaped by noise, bias and
// gain, so the effect fills the space around the surface. With s = d(x') / reach the density is
//   gain(g, bias(b, clamp(1 - s + amplitude * n(x), 0, 1)))
// where n is fBm noise of x * frequency, and x' is x itself (kShell), x moved up by a noisy
// amount (kMelt: material drips down), or x moved down by turbulence (kFire: flames rise). It is
// taken as 0 where d(x) exceeds reach (1 + amplitude) + displacement (the noise's nominal reach),
// and as full where d(x) < -(reach amplitude + displacement). Beyond the grid d continues as d at
// the nearest grid point plus the distance to it.
// The rays march through the grid's box grown by reach (1 + amplitude) on every side, and on one
// side by the sweep of the effect: kMelt's displacement against `up`, kFire's displacement times
// the turbulence's reach (1.05 times the sum of its octaves' gains) along `up`. Beyond the grid the
// volume itself has no data. The hypertexture, of opacity density * `density` per voxel, is composited with the
// sample's colour and opacity as two materials in one step: the opacities combine
// (1 - (1 - a)(1 - a_h)), and the colours, and the normals the sample is shaded with (its own and
// the distance channel's gradient), are weighed by the opacity of a step of each.
// DVR only; a sample filter, so it sees the filters before it in the list.
struct Hypertexture {
    enum class Kind { kShell, kMelt, kFire };
    Kind kind = Kind::kShell;
    std::string distance_channel = "distance";
    float reach = 4.0f;      // world distance beyond the surface where the ramp reaches 0
    float frequency = 0.1f;  // noise frequency, per world unit
    int octaves = 4;         // fBm octaves, 1 to 16
    float lacunarity = 2.0f;
    float noise_gain = 0.5f;         // amplitude ratio between octaves
    float amplitude = 0.5f;          // noise added to the density ramp
    float bias = 0.5f;               // Perlin's bias of the density (0.5: none)
    float gain = 0.5f;               // Perlin's gain of the density (0.5: none)
    float density = 0.3f;            // opacity of one voxel of full density
    float displacement = 0.0f;       // kMelt: longest drip; kFire: tallest flame (world units)
    float phase = 0.0f;  // the noise moved this far along `up` (world units): keyed over an
                         // animation's frames, flames rise (melt's texture runs down when < 0)
    glm::vec3 up{0.0f, 0.0f, 1.0f};  // world up: drips fall against it, flames rise along it
    glm::vec3 color_inner{1.0f};     // colour at the surface
    glm::vec3 color_outer{1.0f};     // colour at the reach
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
                 ToneShading, ControlScale, ExpressionScale, TransferFunction2D, Hypertexture,
                 NprIntensity, SolidTexture, ClipPlane, CropBox, Displace, NormalDistort, Bump>;

// The filter's name as scene files spell it ("depth_cue", "boundary", ...).
const char* RenderFilterName(const RenderFilter& filter);

}  // namespace volart
