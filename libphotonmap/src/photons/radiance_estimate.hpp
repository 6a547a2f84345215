#pragma once
// The method's density estimate: irradiance from the k nearest photons within
// a maximum radius, normalised by the disc area pi r^2.
#include "photon_store.hpp"

#include <glm/vec3.hpp>
#include <vector>

namespace pm::detail {

enum class EstimateFilter {
    box,  // docs/method.md: plain sum over pi r^2
    cone, // Jensen's cone filter (k = 1): sharper caustics, same expectation on flat density
};

struct EstimateQuery {
    glm::vec3 position;
    glm::vec3 normal;      // unit, facing the side being shaded
    std::size_t k;
    float max_radius;      // world units
    EstimateFilter filter = EstimateFilter::box;
    // A photon not to count: the one an estimate is centred on (the
    // irradiance precompute), which would otherwise bias it by ~1/(k-2).
    std::size_t exclude = std::size_t(-1); // a slot of the store
};

// Irradiance E (W/m^2) at the query from the k nearest photons that count:
// those that arrived from behind the query's surface, or lie on a surface
// facing another way, are neither summed nor counted towards k.
// When fewer than k photons lie within max_radius the disc is the full
// max_radius one, so sparse regions are not inflated; r never reaches 0.
// An estimate at a stored photon must exclude that photon (EstimateQuery::
// exclude). No further (k-1)/k factor: stored photons are spread more evenly
// than a Poisson process (stratified emission), and with it the diffuse
// furnace read 12 % low at k = 8 (tests/accuracy/test_diffuse_furnace.cpp).
// `disc_radius`, when given, receives the radius of the disc it divided by.
glm::vec3 estimate_irradiance(const PhotonStore& photons, const EstimateQuery& q, float* disc_radius = nullptr);

} // namespace pm::detail
