#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <cstdint>
#include <limits>

namespace pm::detail {

struct Ray {
    glm::vec3 origin;
    glm::vec3 dir; // unit
    float tmax = std::numeric_limits<float>::infinity();
    // Ray cone (Akenine-Moller et al., "Texture Level of Detail Strategies for
    // Real-Time Ray Tracing", 2019) for texture filtering: the footprint's
    // width at distance t is cone_width + t * cone_spread. Zero for rays whose
    // result is averaged over many samples anyway (finest texture level).
    float cone_width = 0.0f;
    float cone_spread = 0.0f;
};

inline constexpr std::uint32_t kNoHit = 0xffffffffu;

struct Hit {
    float t = 0.0f;
    std::uint32_t mesh = kNoHit;   // index into the meshes the BVH was built over
    std::uint32_t triangle = 0;
    glm::vec2 uv{0.0f};            // barycentrics of vertices 1 and 2
    bool valid() const { return mesh != kNoHit; }
};

} // namespace pm::detail
