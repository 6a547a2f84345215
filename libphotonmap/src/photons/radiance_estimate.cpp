#include "radiance_estimate.hpp"

#include "../sampling/warps.hpp"

#include <glm/geometric.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

glm::vec3 estimate_irradiance(const PhotonStore& photons, const EstimateQuery& q, float* disc_radius) {
    if (disc_radius) *disc_radius = q.max_radius;
    if (q.k == 0) return glm::vec3(0.0f);
    thread_local std::vector<Neighbor> found;
    const float max_r2 = q.max_radius * q.max_radius;
    // The photons an estimate counts: not the excluded one, arrived from the
    // side being shaded, on a surface facing the same way. The k nearest of
    // them set the disc: a thin surface lit from both sides holds as many
    // photons of the other side at the same places, and counting those
    // towards k (the sum then drops them) read 1.4-2 % low.
    const auto counted = [&](const Neighbor& nb) {
        return nb.index != q.exclude && photons.arrived_against(nb.index, q.normal) &&
               photons.normal_within(nb.index, q.normal, 0.5f); // another surface (corner, back face)
    };
    // Ask for k (plus the excluded one) and, while some of them do not count
    // and more lie within the radius, for twice as many. Where every photon
    // counts (one side of a surface, away from corners) one query is all.
    constexpr std::size_t kMaxAsked = std::size_t(1) << 14;
    std::size_t asked = q.k + (q.exclude != std::size_t(-1) ? 1 : 0);
    bool exhausted = false;
    float searched_r2 = max_r2; // every photon within this was found
    for (;;) {
        photons.tree().knn(q.position, asked, max_r2, found, false);
        exhausted = found.size() < asked;
        if (!exhausted) {
            searched_r2 = 0.0f;
            for (const Neighbor& nb : found) searched_r2 = std::max(searched_r2, nb.distance2);
        }
        found.erase(std::remove_if(found.begin(), found.end(), [&](const Neighbor& nb) { return !counted(nb); }),
                    found.end());
        if (found.size() >= q.k || exhausted || asked >= kMaxAsked) break;
        asked *= 2;
    }
    if (found.size() > q.k) { // the k nearest that count
        std::nth_element(found.begin(), found.begin() + std::ptrdiff_t(q.k - 1), found.end(),
                         [](const Neighbor& a, const Neighbor& b) { return a.distance2 < b.distance2; });
        found.resize(q.k);
    }
    if (found.empty()) return glm::vec3(0.0f);
    float r2 = max_r2;
    if (found.size() == q.k) {
        r2 = 0.0f;
        for (const Neighbor& nb : found) r2 = std::max(r2, nb.distance2);
    } else if (!exhausted) {
        r2 = searched_r2; // the cap on the search: every counted photon within it is here
    }
    // k photons stacked on one point would give r = 0: keep the disc finite.
    r2 = std::max(r2, max_r2 * 1e-6f);
    const float r = std::sqrt(r2);
    if (disc_radius) *disc_radius = r;
    glm::vec3 sum(0.0f);
    for (const Neighbor& nb : found) {
        float w = 1.0f;
        if (q.filter == EstimateFilter::cone) w = std::max(0.0f, 1.0f - std::sqrt(nb.distance2) / r);
        sum += w * photons.power(nb.index);
    }
    // The cone filter's weights integrate to 1/3 of the disc: divide by (1 - 2/3).
    float norm = q.filter == EstimateFilter::cone ? 3.0f : 1.0f;
    return sum * (norm / (kPi * r2));
}

} // namespace pm::detail
