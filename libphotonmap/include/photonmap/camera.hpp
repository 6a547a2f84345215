#pragma once
#include <glm/vec3.hpp>
#include <string>

namespace pm {

// A pinhole camera in world space. yfov is the full vertical field of view in
// radians; the aspect ratio comes from the frame's width / height.
// An orthographic camera (glTF "orthographic") has ymag > 0 instead: rays
// leave the plane through eye orthogonal to forward, parallel to forward,
// over a frame 2 ymag high (its width follows the frame's aspect; glTF's
// xmag is not used, as for yfov with aspectRatio).
struct Camera {
    glm::vec3 eye{0.0f, 0.0f, 1.0f};
    glm::vec3 forward{0.0f, 0.0f, -1.0f}; // unit
    glm::vec3 up{0.0f, 1.0f, 0.0f};       // unit, orthogonal to forward
    float yfov = 0.8f;
    float ymag = 0.0f;                    // > 0: orthographic, half the frame's height in metres
    std::string name;

    // Throws SettingsError when eye == target, up is parallel to the view
    // direction, or yfov is outside (0, pi).
    static Camera look_at(const glm::vec3& eye, const glm::vec3& target,
                          const glm::vec3& up, float yfov);
};

} // namespace pm
