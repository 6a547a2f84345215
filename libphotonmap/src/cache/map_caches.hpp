#pragma once
// Where the world-space caches' records sit and how finely they are filled:
// fixed here, not in the render settings, because a record's value must not
// depend on which request filled it.
#include "record_cache.hpp"
#include "../photons/photon_maps_data.hpp"

namespace pm::detail {

// Final-gather records at every 16th global photon (in the tracer's order),
// 64 gather rays each.
constexpr std::size_t kGatherRecordStride = 16;
constexpr int kGatherRecordRays = 64;
constexpr std::size_t kGatherRecordBlend = 8;
constexpr std::size_t kCausticRecordBlend = 8;

// Allocates (does not fill) the caches for maps whose photons are traced and
// whose trees are built. `scene_diagonal` scales the caustic radius;
// `global_slot_of_input` is the global store's slot of each traced photon
// (PhotonStore), so that records sit at the same photons, and seed the same
// streams, whatever shape float rounding gave the tree.
void make_map_caches(PhotonMapsData& maps, float scene_diagonal, const std::vector<std::uint32_t>& global_slot_of_input);

} // namespace pm::detail
