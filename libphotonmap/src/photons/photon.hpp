#pragma once
#include <glm/vec3.hpp>

namespace pm::detail {

// A photon stored where it hit a diffuse surface.
struct Photon {
    glm::vec3 position;
    glm::vec3 power;     // flux W it carried when it arrived
    glm::vec3 direction; // unit travel direction when it arrived
    glm::vec3 normal;    // unit geometric normal of the side it arrived on
};

} // namespace pm::detail
