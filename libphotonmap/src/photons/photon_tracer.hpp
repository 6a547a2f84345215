#pragma once
// The first pass: emit photons from the lights and follow them through the
// scene with the method's Russian roulette, storing them on diffuse surfaces.
#include "photon.hpp"
#include "../shading/gltf_bsdf.hpp"
#include "../scene/scene_data.hpp"
#include <photonmap/progress.hpp>
#include <photonmap/settings.hpp>

#include <glm/vec3.hpp>
#include <cstdint>
#include <optional>
#include <vector>

namespace pm::detail {

enum class PhotonPass {
    global,  // store at every diffuse hit
    caustic, // store only after one or more specular events and no diffuse one (L S+ D)
};

// Photons per light, in proportion to power, summing exactly to `total`
// (largest-remainder rounding; a light with zero power gets none).
std::vector<std::uint64_t> allocate_photons(const std::vector<Light>& lights, std::uint64_t total);

struct TraceStats {
    std::uint64_t emitted = 0;
    glm::dvec3 emitted_power{0.0};
};

// Deterministic for a seed whatever the thread count: photon i draws from its
// own random stream and results are concatenated in photon order. `domain`
// overrides the pass's own random streams (photons traced for another use).
std::vector<Photon> trace_photons(const SceneData& scene, PhotonPass pass, std::uint64_t emitted,
                                  int max_depth, const BsdfOptions& bsdf, std::uint64_t seed, const ProgressCallback& progress,
                                  const CancelToken* cancel, TraceStats* stats = nullptr,
                                  std::optional<RngDomain> domain = std::nullopt);

} // namespace pm::detail
