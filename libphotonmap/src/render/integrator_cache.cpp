// The integrator's side of the world-space record caches
// (photons/record_cache.hpp). A camera sample blends cached records instead of estimating
// I3 and gathering I4 itself; a missing record is filled here from its index
// and the maps alone, so frames never depend on which frames came before.
#include "integrator.hpp"

#include "lookup_memo.hpp"
#include "../photons/map_caches.hpp"
#include "../geometry/ray_offset.hpp"
#include "../scene/medium_probe.hpp"

#include <cmath>

namespace pm::detail {

RecordValue Integrator::gather_record(std::uint32_t index) const {
    const RecordSite site = m_maps.gather_cache->site(index);
    Surface s;
    s.p = site.position;
    s.ng = s.ns = site.normal;
    s.front = true;
    Rng rng(m_maps.settings.seed, RngDomain::gather_records, m_maps.gather_cache->id(index));
    // A record knows only its point: its medium (a diffuse object inside glass) is found by a walk.
    const MediumStack medium = m_media ? media_at(m_scene, offset_ray_origin(s.p, s.ng)) : MediumStack{};
    RecordValue out;
    out.value = gather_irradiance(s, m_maps.gather_record_rays, medium, rng, &out.direction);
    return out;
}

glm::vec3 Integrator::cached_gather_irradiance(const Surface& s, int rays, const MediumStack& medium,
                                                Rng& rng) const {
    // Records are gathered about their photon's geometric normal and turned to
    // the shading normal to first order (RecordValue). That is exact while no
    // light arrives from below the tilted horizon; under light from low down
    // one side (a floor lit by a wall) it was 1-1.5 % off at 3 degrees and
    // 1-3 % at 6 against the gather here, so beyond 2 degrees between the
    // shading and the geometric normal (a normal map's bumps, a coarse mesh's
    // interpolated normals) the sample gathers for itself.
    constexpr float kMaxRecordTiltCos = 0.99939f; // cos 2 degrees
    const glm::vec3 ns = s.ns_facing(), n = s.ng_facing();
    if (m_plan.record_caches && m_maps.gather_cache && m_plan[Layer::indirect] &&
        glm::dot(ns, n) >= kMaxRecordTiltCos) {
        const RecordCache* cache = m_maps.gather_cache.get();
        // Kept by the shading normal, which the value depends on.
        if (const auto kept = LookupMemo::find(cache, s.p, ns)) return *kept; // this block asked nearby
        float radius = 0.0f;
        const auto v =
            cache->lookup(s.p, n, [this](std::uint32_t i) { return gather_record(i); }, &radius, nullptr, &ns);
        if (v) {
            LookupMemo::keep(cache, s.p, ns, radius, *v);
            return *v;
        }
    }
    return gather_irradiance(s, rays, medium, rng);
}

glm::vec3 Integrator::cached_caustic_irradiance(const Surface& s) const {
    const bool usable = m_plan.record_caches && m_maps.caustic_cache && m_plan[Layer::caustic] &&
                        m_settings.caustic_k == m_maps.caustic_cache_k &&
                        m_settings.caustic_radius == m_maps.caustic_cache_radius;
    if (!usable) return caustic_irradiance(s);
    const auto fill = [this](std::uint32_t i) {
        const RecordSite site = m_maps.caustic_cache->site(i);
        Surface at;
        at.p = site.position;
        at.ng = at.ns = site.normal;
        at.front = true;
        return caustic_irradiance(at);
    };
    const RecordCache* cache = m_maps.caustic_cache.get();
    const glm::vec3 n = s.ng_facing();
    if (const auto kept = LookupMemo::find(cache, s.p, n)) return *kept; // this block asked nearby
    float radius = 0.0f;
    bool none_near = false;
    const auto v = cache->lookup(s.p, n, fill, &radius, &none_near);
    // No record near: nor, nearly always, a caustic photon within the radius
    // (the records' sites follow the photons' density at a quarter of it), so
    // the estimate is 0 too, or a few photons' worth at a caustic's fringe.
    if (!v && none_near) return glm::vec3(0.0f);
    // Records too sparse here for their blend (beyond a caustic's edge), or
    // on surfaces facing elsewhere: the estimate itself.
    if (!v) return caustic_irradiance(s);
    LookupMemo::keep(cache, s.p, n, radius, *v);
    return *v;
}

} // namespace pm::detail
