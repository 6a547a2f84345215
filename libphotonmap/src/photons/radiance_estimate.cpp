#include "radiance_estimate.hpp"

#include "../sampling/warps.hpp"

#include <glm/geometric.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

glm::vec3 estimate_irradiance(const PhotonStore& photons, const EstimateQuery& q) {
    thread_local std::vector<Neighbor> found;
    const float max_r2 = q.max_radius * q.max_radius;
    const bool excluding = q.exclude != std::size_t(-1);
    photons.tree().knn(q.position, q.k + (excluding ? 1 : 0), max_r2, found, false);
    if (excluding)
        found.erase(std::remove_if(found.begin(), found.end(), [&](const Neighbor& nb) { return nb.index == q.exclude; }),
                    found.end());
    if (found.size() > q.k) { // the excluded photon was not among them: drop the farthest
        const auto far = std::max_element(found.begin(), found.end(),
                                          [](const Neighbor& a, const Neighbor& b) { return a.distance2 < b.distance2; });
        found.erase(far);
    }
    if (found.empty()) return glm::vec3(0.0f);
    float r2 = max_r2;
    const bool full = found.size() == q.k;
    if (full) {
        r2 = 0.0f;
        for (const Neighbor& nb : found) r2 = std::max(r2, nb.distance2);
    }
    // k photons stacked on one point would give r = 0: keep the disc finite.
    r2 = std::max(r2, max_r2 * 1e-6f);
    const float r = std::sqrt(r2);
    glm::vec3 sum(0.0f);
    for (const Neighbor& nb : found) {
        if (!photons.arrived_against(nb.index, q.normal)) continue; // arrived from behind
        if (!photons.normal_within(nb.index, q.normal, 0.5f)) continue; // another surface (corner, back face)
        float w = 1.0f;
        if (q.filter == EstimateFilter::cone) w = std::max(0.0f, 1.0f - std::sqrt(nb.distance2) / r);
        sum += w * photons.power(nb.index);
    }
    // The cone filter's weights integrate to 1/3 of the disc: divide by (1 - 2/3).
    float norm = q.filter == EstimateFilter::cone ? 3.0f : 1.0f;
    return sum * (norm / (kPi * r2));
}

} // namespace pm::detail
