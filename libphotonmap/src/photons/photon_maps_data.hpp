#pragma once
// What PhotonMaps holds: the photons, their kd-trees and the irradiance
// precomputed at global photons (Christensen 1999), so that a final-gather
// ray costs one nearest-neighbour lookup.
#include "irradiance_points.hpp"
#include "photon_store.hpp"
#include "record_cache.hpp"
#include <photonmap/photon_maps.hpp>

#include <memory>
#include <optional>
#include <vector>

namespace pm::detail {

struct PhotonMapsData {
    PhotonSettings settings;
    PhotonMapStats stats;
    float global_radius = 0.0f;  // world units
    PhotonStore global;  // empty when not built
    PhotonStore caustic;
    IrradiancePoints irradiance; // at every irradiance_stride-th global photon (slot order)
    // World-space caches shared by every frame of these maps (map_caches.hpp),
    // filled lazily by the renderer; values depend on record index and maps only.
    //   gather_cache: final-gathered irradiance at every kGatherRecordStride-th global photon (slot order).
    //   caustic_cache: caustic irradiance at the photons of a caustic trace of its own
    //   (kCausticSiteStride), for the caustic_k / caustic_radius it was made for
    //   (other settings estimate per sample).
    std::unique_ptr<RecordCache> gather_cache;
    std::unique_ptr<RecordCache> caustic_cache;
    int caustic_cache_k = 0;
    double caustic_cache_radius = 0.0; // fraction of the scene diagonal, as in RenderSettings

    bool has_global() const { return irradiance.size() > 0; }
    bool has_caustic() const { return !caustic.empty(); }

    // Irradiance at the nearest precomputed point on a surface facing like
    // `normal` within the global radius; where there is none, a direct k-NN
    // estimate from the global photons within that radius.
    glm::vec3 lookup_irradiance(const glm::vec3& p, const glm::vec3& normal) const;
};

} // namespace pm::detail
