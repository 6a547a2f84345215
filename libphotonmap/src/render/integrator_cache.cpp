// h10 cache: the integrator's side of the world-space record caches
// (src/cache/). A camera sample blends cached records instead of estimating
// I3 and gathering I4 itself; a missing record is filled here from its index
// and the maps alone, so frames never depend on which frames came before.
#include "integrator.hpp"

#include "../cache/map_caches.hpp"

#include <cmath>

namespace pm::detail {

glm::vec3 Integrator::gather_record(std::uint32_t index) const {
    const Photon& ph = m_maps.global[std::size_t(index) * kGatherRecordStride];
    Surface s;
    s.p = ph.position;
    s.ng = s.ns = ph.normal;
    s.front = true;
    Rng rng(m_maps.settings.seed, RngDomain::gather_records, index);
    return gather_irradiance(s, kGatherRecordRays, rng);
}

glm::vec3 Integrator::cached_gather_irradiance(const Surface& s, int rays, Rng& rng) const {
    if (m_plan.record_caches && m_maps.gather_cache && m_plan[Layer::indirect]) {
        const auto v = m_maps.gather_cache->lookup(s.p, s.ng_facing(),
                                                   [this](std::uint32_t i) { return gather_record(i); });
        if (v) return *v;
    }
    return gather_irradiance(s, rays, rng);
}

glm::vec3 Integrator::cached_caustic_irradiance(const Surface& s) const {
    const bool usable = m_plan.record_caches && m_maps.caustic_cache && m_plan[Layer::caustic] &&
                        m_settings.caustic_k == m_maps.caustic_cache_k &&
                        m_settings.caustic_radius == m_maps.caustic_cache_radius;
    if (!usable) return caustic_irradiance(s);
    const auto fill = [this](std::uint32_t i) {
        const Photon& ph = m_maps.caustic[i];
        Surface at;
        at.p = ph.position;
        at.ng = at.ns = ph.normal;
        at.front = true;
        return caustic_irradiance(at);
    };
    // No record near: no caustic photon within the radius, so the estimate is 0 too.
    return m_maps.caustic_cache->lookup(s.p, s.ng_facing(), fill).value_or(glm::vec3(0.0f));
}

} // namespace pm::detail
