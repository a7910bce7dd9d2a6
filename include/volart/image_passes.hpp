// Image-space passes (paper 2.3, 5): f_image(IM, C_att) -> IM', run on the device over the image
// buffers a render forwards (include/volart/image.hpp), in place, so passes chain with nothing
// going back to the host. Each checks its parameters and the buffers it needs first (an
// InvalidArgument naming them). tests/reference/image_ref.hpp is their reference.
#pragma once

#include <cstdint>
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
// `darkness` of the way to `color`, and their alpha as far to 1. With far > near (world units of
// depth, as the depth buffer's), width and darkness follow the distance, as an illustrator's lines
// thin and fade: at depth z, t = clamp((z - near) / (far - near), 0, 1), the disc's radius is
// round(width + t (width_far - width)) and the darkness darkness + t (darkness_far - darkness).
// Needs the depth and normal buffers, and the id buffer with `ids`.
struct Outline {
    float depth_jump = 0.05f;    // > 0
    float crease_angle = 60.0f;  // degrees, 0 to 180
    bool ids = true;
    int width = 1;               // pixels, 1 to 8
    glm::vec3 color{0.0f};
    float darkness = 1.0f;       // 0 to 1
    float near = 0.0f, far = 0.0f;  // far <= near: lines the same at every distance
    int width_far = 1;              // pixels, 1 to 8
    float darkness_far = 1.0f;      // 0 to 1
};

// Draws the outlines onto `image`'s colour buffer.
void ApplyOutline(ImageBuffers& image, const Outline& outline);

// Gaussian blur of every channel of `buffer`: weights exp(-k^2 / (2 sigma^2)) over |k| <= ceil(3
// sigma) pixels, normalised, along x then y (separable); pixels beyond the edge repeat the edge.
// sigma 0.3 to 32 pixels.
struct Blur {
    BufferKind buffer = BufferKind::kColor;
    float sigma = 1.0f;
};
void ApplyBlur(ImageBuffers& image, const Blur& blur);

// Tone quantisation (posterise): each channel of `buffer` (of colour: R, G and B; alpha stays),
// clamped to [0, 1], falls into one of `levels` equal bands, b = min(floor(v levels), levels - 1),
// and shows as b / (levels - 1). NaN stays NaN. levels 2 to 256.
struct Posterize {
    BufferKind buffer = BufferKind::kColor;
    int levels = 4;
};
void ApplyPosterize(ImageBuffers& image, const Posterize& posterize);

// Compositing `source` into `target` in place: each channel t of the target (of colour: R, G and B)
// with the source's s there (its matching channel when both are colour, else its one channel)
// becomes t + amount (f(t, s) - t), f = t s (multiply), 1 - (1 - t)(1 - s) (screen) or, over,
// t + s (color_k - t): the one-channel source is the coverage of `color` laid over the target
// (channel k of color for the target's channel k, the first for a one-channel target). The source
// has one channel or (not over) is the colour; amount 0 to 1. For example, the colour multiplied by
// a posterised `shade` gives banded toon shading, and the `ink` of NPR shading or repaint laid
// over a photoreal render's colour draws its strokes on it.
struct Composite {
    enum class Mode { kMultiply, kScreen, kOver };
    Mode mode = Mode::kMultiply;
    BufferKind source = BufferKind::kShade;
    BufferKind target = BufferKind::kColor;
    float amount = 1.0f;
    glm::vec3 color{0.0f};  // over's
};
void ApplyComposite(ImageBuffers& image, const Composite& composite);

// Edge magnitude (Sobel): writes the one-channel buffer `edge`, at each pixel the length of the
// Sobel gradient of `buffer` over its tone channels (of colour R, G and B: sqrt(sum_c gx_c^2 +
// gy_c^2)), the weights [1 2 1] x [-1 0 1] over 8 so that a ramp of slope 1 per pixel gives 1;
// pixels beyond the edge repeat the edge; buffers of 1 to 4 channels. Non-finite values (depth
// where nothing was hit) give non-finite edges: take depth's lines from Outline.
struct Sobel {
    BufferKind buffer = BufferKind::kShade;
};
void ApplySobel(ImageBuffers& image, const Sobel& sobel);

// Unsharp mask: each tone channel v of `buffer` (colour: R, G, B) becomes v + amount (v - b), b
// the Gaussian blur of the buffer (as Blur, `sigma`), where |v - b| > threshold; elsewhere it
// stays. sigma 0.3 to 32 pixels, amount 0 to 10, threshold >= 0.
struct Unsharp {
    BufferKind buffer = BufferKind::kColor;
    float sigma = 1.5f;
    float amount = 0.8f;
    float threshold = 0.0f;
};
void ApplyUnsharp(ImageBuffers& image, const Unsharp& unsharp);

// Colour adjustments of `buffer`'s tone channels (colour: R, G, B), in this order: contrast about
// mid-grey and brightness, v = (v - 0.5) contrast + 0.5 + brightness; saturation (colour only),
// v = L + saturation (v - L) with L = 0.2126 R + 0.7152 G + 0.0722 B; gamma, v = v^(1/gamma) where
// v > 0. No clamping (the PNG clamps); NaN stays NaN. brightness -1 to 1, contrast 0 to 10,
// saturation 0 to 10, gamma 0.1 to 10.
struct Adjust {
    BufferKind buffer = BufferKind::kColor;
    float brightness = 0.0f;
    float contrast = 1.0f;
    float saturation = 1.0f;
    float gamma = 1.0f;
};
void ApplyAdjust(ImageBuffers& image, const Adjust& adjust);

// Image-space curvatures of depth (paper 5, Treavett and Chen 2000): writes the buffer curv
// (curv_h, curv_v): per pixel, the curvature of the depth profile along the row and the column,
// kappa = z'' / (1 + z'^2)^(3/2) with central differences `spacing` pixels apart, a pixel being
// `view().pixel` world units wide at distance 1 (perspective: times the depth) or everywhere
// (orthographic); positive where the surface bends away from the viewer (a sphere of radius r
// seen head-on gives 1/r at its centre in an orthographic view; in perspective, where depth runs
// along diverging rays, D / (r (D - r)) from a distance D to its centre), 0 where the pixel or a
// neighbour shows nothing, within `spacing` of the image's edge and across a depth jump of more
// than `max_jump` times the depth. Wider spacings see past the sub-voxel ripples of an iso-surface.
// Needs the depth buffer and the view the image was rendered from.
struct DepthCurvature {
    float max_jump = 0.05f;  // > 0
    int spacing = 2;         // pixels, 1 to 16
};
void ApplyDepthCurvature(ImageBuffers& image, const DepthCurvature& curvature);

// f_repaint(IB_1 .. IB_k, C_att) -> IM (paper 5, Fig 10: "2+D" pen-and-ink): redraws the colour
// buffer as ink on paper from the render's buffers, in image space. Candidates lie on a grid of
// `spacing` pixels, each jittered within its cell (seeded by `seed`: stratified, so no two crowd
// together); a candidate on a pixel that shows an object draws when its priority (uniform in
// [0, 1)) is below density * (1 - tone)^gamma, tone the shade buffer's value clamped to [0, 1], so
// dark areas get more ink. kPenAndInk draws a streamline of the direction field through the
// candidate, `length` pixels long (half each way, a pixel a step, keeping the field's sign from
// step to step), stopping where the pixel shows nothing or its depth differs from the candidate's
// by more than `max_jump` times that depth; kStipple draws a dot. The field, turned by `angle`
// degrees: kCurvature the curvature buffer's T1 on the image, kDepthIsolines along the iso-lines
// of depth (across its gradient), kFixed the image's x axis. Lines and dots are `width` pixels
// wide, box-filtered; ink where they cross multiplies, ink = 1 - prod(1 - darkness_i coverage_i),
// and the colour becomes paper * (1 - ink) + ink_color * ink everywhere (alpha 1); the ink buffer
// takes the ink alone. Deterministic (fixed-point sums). Outlines go on top with an Outline pass
// after it. Needs depth and shade (and curvature for kCurvature).
struct Repaint {
    enum class Style { kPenAndInk, kStipple };
    enum class Direction { kCurvature, kDepthIsolines, kFixed };
    Style style = Style::kPenAndInk;
    Direction direction = Direction::kDepthIsolines;
    float angle = 0.0f;      // degrees
    float spacing = 4.0f;    // pixels, 1 to 64
    float length = 20.0f;    // pixels, 1 to 256 (pen)
    float width = 1.0f;      // pixels, 0.25 to 16
    float darkness = 0.8f;   // 0 to 1
    float density = 1.0f;    // 0 to 4
    float gamma = 1.0f;      // 0.1 to 10
    float max_jump = 0.05f;  // > 0
    glm::vec3 paper{0.97f, 0.96f, 0.92f}, ink{0.08f, 0.08f, 0.1f};
    std::uint32_t seed = 1;
};
void ApplyRepaint(ImageBuffers& image, const Repaint& repaint);

}  // namespace volart
