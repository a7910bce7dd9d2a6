// The ray caster (paper section 4): direct volume rendering, direct surface rendering (first hit of
// an iso-value, refined below the step size) and maximum intensity projection of one volume object,
// into image buffers that stay on the device.
#pragma once

#include <cstdint>
#include <optional>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "volart/image.hpp"
#include "volart/npr.hpp"
#include "volart/render_filters.hpp"
#include "volart/transfer_function.hpp"
#include "volart/volume.hpp"

namespace volart {

struct Camera {
    enum class Projection { kPerspective, kOrthographic };
    Projection projection = Projection::kPerspective;
    glm::vec3 eye{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fov_y = 30.0f;        // perspective: vertical field of view, degrees
    float ortho_height = 2.0f;  // orthographic: world height of the view

    // A camera looking at the centre of `bounds` from the direction given by azimuth (degrees
    // around +z, 0 = from -y) and elevation (degrees above the xy plane), as close as it can be
    // with every corner of the bounds inside `fill` of a view of `aspect` = width / height (also
    // sets ortho_height).
    static Camera Framing(const Bounds& bounds, float azimuth, float elevation, float fov_y = 30.0f,
                          float fill = 0.9f, float aspect = 1.0f);
};

struct Light {
    enum class Type { kDirectional, kPoint };
    Type type = Type::kDirectional;
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // directional: the way the light travels (world)
    glm::vec3 position{0.0f};                // point: world position
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
};

struct Material {
    float ambient = 0.25f;
    float diffuse = 0.75f;
    float specular = 0.3f;
    float shininess = 32.0f;
};

enum class RenderMode { kDvr, kIso, kMip };

// f_ray(R, VW_att) -> R' (paper 4.1): the image plane as a curved surface from which the rays
// leave, each keeping its link to its pixel of the flat image. Control points are in the camera's
// frame: x right, y up, z forward, in units where the flat plane lies at z = 1 and spans
// x in [-tan(fov/2) * aspect, +...], y in [-tan(fov/2), +...] (perspective: units of the eye-target
// distance, so z = 1 passes through the target), or in world units from the eye with the flat
// plane at z = 0 spanning the view's width and height (orthographic).
//   kCurve  a Catmull-Rom curve of (across, z) points across the image (along x; along y, top to
//           bottom, when `vertical`), swept along the other axis; 2 to 16 points
//   kPatch  a bicubic Catmull-Rom patch of (x, y, z) points, `columns` per row, rows from the top
//           of the image down, 2 x 2 to 8 x 8
// Pixel (s, t) of the image (0 .. 1 from the left and the top) maps to curve parameter s (or t)
// spread uniformly over the segments; the ends are extended linearly, so evenly spaced points on
// the flat plane give exactly the flat camera. Rays leave from the eye through the plane point
// (kFromEye; orthographic: forward from the point) or along the plane's normal turned forward
// (kAlongNormal). The curve must run one way across the image (no fold), from-eye points must lie
// in front of the eye, and normals must not vanish: Render checks on a fine grid of the plane.
struct ImagePlane {
    enum class Shape { kFlat, kCurve, kPatch };
    enum class Rays { kFromEye, kAlongNormal };
    Shape shape = Shape::kFlat;
    Rays rays = Rays::kFromEye;
    bool vertical = false;  // kCurve: the curve runs down the image
    int columns = 0;        // kPatch: points per row
    std::vector<glm::vec3> points;  // kCurve: (across, z, ignored); kPatch: (x, y, z)
};

// Which rays a render fires (paper 2.2: rays from random pixels; a ray may write several pixels):
//   kPixels        one through each pixel's centre
//   kRandomPixels  each pixel with probability `fraction` (seeded by RenderSettings::seed); the
//                  others see the background
//   kRandomPoints  `count` rays at seeded random points of the image; each pixel takes the result
//                  of the nearest ray within `footprint` pixels (0: 1.5 times the mean spacing of
//                  the rays), the background where none is that near
// Every set is deterministic: the same settings and seed give the same bytes.
struct RaySet {
    enum class Kind { kPixels, kRandomPixels, kRandomPoints };
    static constexpr int kMaxPoints = 1 << 20;
    Kind kind = Kind::kPixels;
    float fraction = 0.5f;
    int count = 0;
    float footprint = 0.0f;
};

// How gradients (shading normals, the normal buffer, filters' gradients) are reconstructed:
// central differences of the trilinear field (from the cached gradient volume where it fits), or
// the exact gradient of the cubic B-spline of the channel (4 x 4 x 4 voxels a sample; smooth where
// central differences show the grid's cells, such as the CT head's 2 mm slices, and a little
// blurred). The curvature buffer always uses the B-spline.
enum class Gradients { kCentral, kBSpline };

// Where colour and opacity come from in DVR: post-classification looks the transfer function up
// per sample from the interpolated "geo"; pre-classification interpolates the volume's "opacity",
// "red", "green", "blue" channels written by Classify.
enum class Classification { kPost, kPre };

struct RenderSettings {
    static constexpr int kMaxLights = 8;

    int width = 512;
    int height = 512;
    RenderMode mode = RenderMode::kDvr;
    Classification classification = Classification::kPost;
    float step = 0.5f;       // sample distance in voxels (of the smallest spacing)
    float iso = 0.5f;        // iso-value for kIso
    bool shading = true;     // Blinn-Phong with `lights` and the material
    bool jitter = true;      // random ray start offset within one step (hides wood-grain)
    std::uint32_t seed = 1;  // jitter seed: same seed, same image
    glm::vec3 background{0.0f};
    float early_termination = 0.99f;  // DVR: stop a ray once its opacity reaches this
    float depth_threshold = 0.5f;     // DVR: depth/normal/shade where opacity crosses this
    glm::vec3 surface_color{0.9f, 0.85f, 0.75f};  // kIso colour when no transfer function is given
    glm::vec3 ambient_light{1.0f};
    // Interpolate gradients from a gradient volume computed once per volume (16 bytes a voxel,
    // cached with it) when it fits the device; else compute them per sample. Same result.
    bool gradient_volume = true;
    Gradients gradients = Gradients::kCentral;
    // On CPU devices with ray lanes above 1 (Context::ray_lanes), march post-classified DVR
    // and iso-surfaces in packets of that many rays (4 x 4 at 16 lanes, 4 x 2 at 8, 2 x 2 at 4)
    // in SIMD lanes (the kernel raycast_packets); false keeps the one-ray-per-work-item kernel.
    // Same images.
    bool ray_packets = true;
    // The channel whose gradient gives normals for shading and the normal buffer ("geo" by
    // default; "opacity" shows carved CVG composites and classified volumes by their opacity).
    std::string normal_channel = "geo";
    Material material;
    std::vector<Light> lights{Light{}};
    ImagePlane image_plane;
    RaySet rays;
    // The render's filters on samples and normals, in order (render_filters.hpp).
    std::vector<RenderFilter> filters;
    // Render-time placement (paper 4.4): applied on top of the volume's own transform for this
    // render only, to scale or move an object without changing the model.
    glm::mat4 object_transform{1.0f};
    std::vector<BufferKind> buffers{BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                                    BufferKind::kShade, BufferKind::kMask};
    // f_npr-shade (npr.hpp): strokes on paper in place of the shaded colour, painted from the
    // depth point's normal and light; adds the buffers ink, tone and stroke.
    std::optional<NprShading> npr;
};

// Renders `volume` (channel "geo", plus the classified channels for Classification::kPre) into new
// image buffers. `tf` gives colour and opacity (required for kDvr with kPost unless a
// TransferFunction2D filter classifies, optional for kIso and kMip). Throws InvalidArgument before
// any device work for bad settings (sizes, step, lights, missing channels, NaN, filters with
// impossible parameters or control volumes of the wrong arity, image planes that fold or give no
// ray), naming the setting.
ImageBuffers Render(const Volume& volume, const DeviceTransferFunction* tf, const Camera& camera,
                    const RenderSettings& settings);

}  // namespace volart
