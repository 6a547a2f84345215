#include "map_caches.hpp"

#include "kd_tree_leaf_sizes.hpp"

#include <photonmap/settings.hpp>

namespace pm::detail {

void make_map_caches(PhotonMapsData& maps, float scene_diagonal, const std::vector<std::uint32_t>& global_slot_of_input,
                     const std::vector<RecordSite>& caustic_sites, std::size_t gather_stride) {
    if (maps.has_global()) {
        const std::size_t stride = gather_stride > 0 ? gather_stride : kGatherRecordStride;
        std::vector<RecordSite> sites;
        sites.reserve(maps.global.size() / stride + 1);
        for (std::size_t i = 0; i < maps.global.size(); i += stride) {
            const std::uint32_t slot = global_slot_of_input[i];
            sites.push_back({maps.global.position(slot), maps.global.normal(slot)});
        }
        maps.gather_cache = std::make_unique<RecordCache>(
            sites, RecordLookup{kGatherRecordBlend, maps.global_radius, 0.8f, 0.95f, false, 0.0f, true}, kGatherRecordLeafSize);
    }
    if (maps.has_caustic() && !caustic_sites.empty()) {
        // Made for the default caustic estimate; a render asking for another
        // k or radius estimates per sample instead.
        const RenderSettings defaults;
        maps.caustic_cache_k = defaults.caustic_k;
        maps.caustic_cache_radius = defaults.caustic_radius;
        const float radius = float(defaults.caustic_radius) * scene_diagonal;
        maps.caustic_cache = std::make_unique<RecordCache>(
            caustic_sites, RecordLookup{kCausticRecordBlend, radius, 0.8f, 0.95f, true, kCausticRecordSpread}, kCausticRecordLeafSize);
    }
}

} // namespace pm::detail
