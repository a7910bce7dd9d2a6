// Camera helpers: framing a volume's bounds from a direction.
#include <cmath>

#include "volart/error.hpp"
#include "volart/render.hpp"

namespace volart {

Camera Camera::Framing(const Bounds& bounds, float azimuth, float elevation, float fov_y,
                       float fill, float aspect) {
    if (!(fov_y > 0.0f && fov_y < 180.0f)) {
        throw InvalidArgument("camera fov must be in (0, 180) degrees");
    }
    if (!(fill > 0.0f)) throw InvalidArgument("camera fill must be positive");
    if (!(aspect > 0.0f) || !std::isfinite(aspect))
        throw InvalidArgument("camera aspect must be positive");
    const float az = glm::radians(azimuth);
    const float el = glm::radians(elevation);
    const glm::vec3 from(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
    Camera c;
    c.target = bounds.Center();
    c.up = std::abs(from.z) > 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
    c.fov_y = fov_y;
    // The nearest distance from which every corner of the bounds projects inside `fill` of the
    // view, and the orthographic height that holds them likewise.
    const glm::vec3 right = glm::normalize(glm::cross(-from, c.up));
    const glm::vec3 up = glm::cross(right, -from);
    const float tan_half = std::tan(glm::radians(fov_y) * 0.5f) * fill;
    float distance = 0.0f, half_extent = 0.0f;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner((i & 1) ? bounds.max.x : bounds.min.x,
                               (i & 2) ? bounds.max.y : bounds.min.y,
                               (i & 4) ? bounds.max.z : bounds.min.z);
        const glm::vec3 d = corner - c.target;
        // Horizontal offsets count against the wider (or narrower) view: scaled by 1 / aspect.
        const float lateral =
            std::max(std::abs(glm::dot(d, right)) / aspect, std::abs(glm::dot(d, up)));
        distance = std::max(distance, lateral / tan_half + glm::dot(d, from));
        half_extent = std::max(half_extent, lateral);
    }
    c.eye = c.target + from * std::max(distance, 1e-6f);
    c.ortho_height = 2.0f * std::max(half_extent, 1e-6f) / fill;
    return c;
}

}  // namespace volart
