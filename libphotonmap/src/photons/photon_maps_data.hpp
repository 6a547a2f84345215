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
    int gather_record_rays = 64; // final-gather rays per record (BuildOptions)
    std::unique_ptr<RecordCache> caustic_cache;
    int caustic_cache_k = 0;
    double caustic_cache_radius = 0.0; // fraction of the scene diagonal, as in RenderSettings

    bool has_global() const { return !global.empty(); }
    bool has_caustic() const { return !caustic.empty(); }

    // Irradiance at the nearest precomputed point on a surface facing like
    // `normal` within the global radius; where there is none, a direct k-NN
    // estimate from the global photons within that radius.
    glm::vec3 lookup_irradiance(const glm::vec3& p, const glm::vec3& normal) const;

    // The radius of the global estimate's disc at p: the nearest precomputed
    // point's, else a k-NN query's. With caustic_disc_radius, what a
    // progressive pass's fixed-radius estimate starts from (these maps then
    // being the first pass's, independent of the pass's photons).
    float global_disc_radius(const glm::vec3& p, const glm::vec3& normal) const;
    float caustic_disc_radius(const glm::vec3& p, const glm::vec3& normal, int k, float max_radius) const;

private:
    std::optional<std::uint32_t> nearest_point(const glm::vec3& p, const glm::vec3& normal) const;
};

} // namespace pm::detail
