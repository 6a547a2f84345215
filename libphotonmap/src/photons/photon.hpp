#pragma once
#include <glm/vec3.hpp>

#include <cstdint>

namespace pm::detail {

// A photon stored where it hit a diffuse surface, as the tracer makes it.
struct Photon {
    glm::vec3 position;
    glm::vec3 power;     // flux W it carried when it arrived
    glm::vec3 direction; // unit travel direction when it arrived
    glm::vec3 normal;    // unit geometric normal of the side it arrived on
};

// What a photon map keeps of it beside the kd-tree, which holds the position
// (PhotonStore): 12 bytes instead of 48.
struct PackedPhoton {
    std::uint32_t power;     // RelativeRgb32 (shared_exponent.hpp), relative to the store's brightest photon
    std::uint32_t direction; // octahedral.hpp
    std::uint32_t normal;    // octahedral.hpp
};

} // namespace pm::detail
