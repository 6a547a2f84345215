#include "map_caches.hpp"

#include <photonmap/settings.hpp>

namespace pm::detail {

void make_map_caches(PhotonMapsData& maps, float scene_diagonal) {
    if (maps.has_global()) {
        std::vector<RecordSite> sites;
        sites.reserve(maps.global.size() / kGatherRecordStride + 1);
        for (std::size_t i = 0; i < maps.global.size(); i += kGatherRecordStride)
            sites.push_back({maps.global[i].position, maps.global[i].normal});
        maps.gather_cache = std::make_unique<RecordCache>(
            sites, RecordLookup{kGatherRecordBlend, maps.global_radius, 0.8f, 0.95f});
    }
    if (maps.has_caustic()) {
        // Made for the default caustic estimate; a render asking for another
        // k or radius estimates per sample instead.
        const RenderSettings defaults;
        maps.caustic_cache_k = defaults.caustic_k;
        maps.caustic_cache_radius = defaults.caustic_radius;
        std::vector<RecordSite> sites(maps.caustic.size());
        for (std::size_t i = 0; i < sites.size(); ++i) sites[i] = {maps.caustic[i].position, maps.caustic[i].normal};
        const float radius = float(defaults.caustic_radius) * scene_diagonal;
        maps.caustic_cache = std::make_unique<RecordCache>(
            sites, *maps.caustic_tree, RecordLookup{kCausticRecordBlend, radius, 0.8f, 0.95f});
    }
}

} // namespace pm::detail
