// A scene's camera for the object it renders: framed from azimuth and elevation or given, and
// turned for a turntable's frame (CameraSpec in include/volart/scene.hpp).
#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "volart/scene.hpp"

namespace volart {

namespace {

// The axis a frame turns about: the framing's vertical (+z, as Camera::Framing's azimuth turns),
// else the given camera's up.
glm::vec3 TurnAxis(const CameraSpec& spec) {
    return spec.framing ? glm::vec3(0, 0, 1) : glm::normalize(spec.camera.up);
}

glm::vec3 Turned(const glm::vec3& v, float degrees, const glm::vec3& axis) {
    return glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis) * glm::vec4(v, 0));
}

}  // namespace

Camera CameraSpec::View(const Bounds& bounds, float aspect) const {
    Camera view = camera;
    if (!framing) {
        if (turn != 0.0f)
            view.eye = view.target + Turned(view.eye - view.target, turn, TurnAxis(*this));
        return view;
    }
    const Camera framed =
        Camera::Framing(bounds, azimuth + turn, elevation, camera.fov_y, fill, aspect);
    view.eye = framed.eye;
    view.target = framed.target;
    view.up = framed.up;
    view.ortho_height = framed.ortho_height;
    if (turns.empty()) return view;
    // One distance and one height for the whole turn: the largest any of its frames needs.
    float distance = 0.0f;
    view.ortho_height = 0.0f;
    for (float t : turns) {
        const Camera f =
            Camera::Framing(bounds, azimuth + t, elevation, camera.fov_y, fill, aspect);
        distance = std::max(distance, glm::length(f.eye - f.target));
        view.ortho_height = std::max(view.ortho_height, f.ortho_height);
    }
    view.eye = view.target + glm::normalize(framed.eye - framed.target) * distance;
    return view;
}

std::vector<Light> CameraSpec::TurnLights(const std::vector<Light>& lights,
                                          const Camera& view) const {
    if (turn == 0.0f || !lights_turn) return lights;
    const glm::vec3 axis = TurnAxis(*this);
    std::vector<Light> turned = lights;
    for (Light& l : turned) {
        l.direction = Turned(l.direction, turn, axis);
        l.position = view.target + Turned(l.position - view.target, turn, axis);
    }
    return turned;
}

}  // namespace volart
