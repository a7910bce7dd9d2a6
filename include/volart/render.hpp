// The ray caster (paper section 4): direct volume rendering, direct surface rendering (first hit of
// an iso-value, refined below the step size) and maximum intensity projection of one volume object,
// into image buffers that stay on the device.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "volart/image.hpp"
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
    // around +z, 0 = from -y) and elevation (degrees above the xy plane), as close as it can be with
    // every corner of the bounds inside `fill` of a view of `aspect` = width / height (also sets
    // ortho_height).
    static Camera Framing(const Bounds& bounds, float azimuth, float elevation,
                          float fov_y = 30.0f, float fill = 0.9f, float aspect = 1.0f);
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
    float step = 0.5f;          // sample distance in voxels (of the smallest spacing)
    float iso = 0.5f;           // iso-value for kIso
    bool shading = true;        // Blinn-Phong with `lights` and the material
    bool jitter = true;         // random ray start offset within one step (hides wood-grain)
    std::uint32_t seed = 1;     // jitter seed: same seed, same image
    glm::vec3 background{0.0f};
    float early_termination = 0.99f;  // DVR: stop a ray once its opacity reaches this
    float depth_threshold = 0.5f;     // DVR: depth/normal/shade where opacity crosses this
    glm::vec3 surface_color{0.9f, 0.85f, 0.75f};  // kIso colour when no transfer function is given
    glm::vec3 ambient_light{1.0f};
    // Interpolate gradients from a gradient volume computed once per volume (16 bytes a voxel,
    // cached with it) when it fits the device; else compute them per sample. Same result.
    bool gradient_volume = true;
    Material material;
    std::vector<Light> lights{Light{}};
    std::vector<BufferKind> buffers{BufferKind::kColor, BufferKind::kDepth, BufferKind::kNormal,
                                    BufferKind::kShade, BufferKind::kMask};
};

// Renders `volume` (channel "geo", plus the classified channels for Classification::kPre) into new
// image buffers. `tf` gives colour and opacity (required for kDvr with kPost, optional for kIso and
// kMip). Throws InvalidArgument before any device work for bad settings (sizes, step, lights,
// missing channels, NaN), naming the setting.
ImageBuffers Render(const Volume& volume, const DeviceTransferFunction* tf, const Camera& camera,
                    const RenderSettings& settings);

}  // namespace volart
