#pragma once
// The environment light's radiance over the sphere of directions and its
// importance sampler: a constant, or an equirectangular image (orientation in
// include/photonmap/environment.hpp) looked up per pixel (piecewise
// constant, so that the sampling density follows the radiance exactly) and
// sampled with a 2-D piecewise-constant distribution weighted by sin(theta).
#include "../sampling/distribution_2d.hpp"
#include <photonmap/frame.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>

namespace pm::detail {

// Equirectangular coordinates (u right, v down, both in [0,1)) of a unit
// direction, and back (the centre of the image looks along +X, the top is +Y).
glm::vec2 direction_to_equirect(const glm::vec3& dir);
glm::vec3 equirect_to_direction(glm::vec2 uv);

struct EnvironmentSample {
    glm::vec3 dir{0.0f, 1.0f, 0.0f}; // unit, from the scene towards the environment
    glm::vec3 radiance{0.0f};
    float pdf = 0.0f;                // per unit solid angle; 0: no sample
};

class EnvironmentMap {
public:
    // Uniform radiance from every direction.
    explicit EnvironmentMap(glm::vec3 radiance);
    // An equirectangular image (row 0 = +Y) times `scale`. Throws ImageError
    // naming `name` when the image holds negative or non-finite values.
    EnvironmentMap(Image image, glm::vec3 scale, std::string name);

    // Radiance arriving from direction `dir` (unit, pointing away from the scene).
    glm::vec3 radiance(const glm::vec3& dir) const;
    // A direction with density proportional to the mean of the radiance's
    // channels (uniform over the sphere for a constant).
    EnvironmentSample sample(glm::vec2 u) const;
    // Solid-angle density of sample() producing `dir`.
    float pdf(const glm::vec3& dir) const;
    // Integral of the radiance over the sphere, W/(m^2) per channel: the
    // environment's power is this times the area of the photons' source disk.
    const glm::vec3& integral() const { return m_integral; }

    // The constant radiance, or the factor on the image.
    const glm::vec3& factor() const { return is_constant() ? m_constant : m_scale; }
    bool is_constant() const { return m_image.width == 0; }
    const std::string& name() const { return m_name; }
    int width() const { return m_image.width; }
    int height() const { return m_image.height; }
    std::size_t bytes() const;

private:
    glm::vec3 m_constant{0.0f};
    Image m_image;              // empty for a constant
    glm::vec3 m_scale{1.0f};
    std::string m_name;
    Distribution2D m_distribution; // over blocks of pixels (at most kMaxCells wide)
    glm::vec3 m_integral{0.0f};
};

} // namespace pm::detail
