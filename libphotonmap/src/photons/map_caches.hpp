#pragma once
// Where the world-space caches' records sit and how finely they are filled:
// fixed here, not in the render settings, because a record's value must not
// depend on which request filled it.
#include "record_cache.hpp"
#include "photon_maps_data.hpp"

namespace pm::detail {

// Final-gather records at every 16th global photon (in the tracer's order),
// 64 gather rays each.
constexpr std::size_t kGatherRecordStride = 16;
constexpr int kGatherRecordRays = 64;
constexpr std::size_t kGatherRecordBlend = 8;
constexpr std::size_t kCausticRecordBlend = 8;

// Caustic records sit at photons of their own: a caustic trace of
// caustic_photons / kCausticSiteStride photons from streams apart from the
// map's (RngDomain::caustic_record_sites), so where a record sits tells
// nothing of the map's photons around it. Records at the map's own photons
// read high (+1.6 %: each counts its own photon at the cone's full weight)
// and, without it, low (-3.1 %): a blend picks the records near a point,
// and those with fewer photons around them have the larger Voronoi cells,
// so they are picked more often. Independent sites make each record an
// unbiased estimate at a point the map knows nothing of, and the blend an
// average of them. A quarter of the photons give records 2x farther apart
// than the photons, the blend of 8 spanning about the 64 photons of an estimate.
// Their density still follows the caustic's, so the blend weighs each record
// by its area (RecordLookup::area_weights) and leaves points where they lie
// more than kCausticRecordSpread x as sparsely as around themselves (beyond
// a caustic's edge) to the per-sample estimate.
constexpr std::uint64_t kCausticSiteStride = 4;
constexpr float kCausticRecordSpread = 2.0f;

// Allocates (does not fill) the caches for maps whose photons are traced and
// whose trees are built. `scene_diagonal` scales the caustic radius;
// `global_slot_of_input` is the global store's slot of each traced photon
// (PhotonStore), so that records sit at the same photons, and seed the same
// streams, whatever shape float rounding gave the tree. `caustic_sites`:
// where the caustic records sit (the photons of the sites' own trace).
// `gather_stride`: gather records at every n-th global photon (0: kGatherRecordStride).
void make_map_caches(PhotonMapsData& maps, float scene_diagonal, const std::vector<std::uint32_t>& global_slot_of_input,
                     const std::vector<RecordSite>& caustic_sites, std::size_t gather_stride = 0);

} // namespace pm::detail
