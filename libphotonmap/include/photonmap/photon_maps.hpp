#pragma once
// The view-independent state of a scene: global and caustic photon maps in
// kd-trees, with irradiance precomputed at global photons. Immutable after
// build and safe to share between threads.
#include <photonmap/frame.hpp>
#include <photonmap/progress.hpp>
#include <photonmap/settings.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pm {

class Scene;
namespace detail { struct PhotonMapsData; }

struct BuildOptions {
    ProgressCallback progress;
    const CancelToken* cancel = nullptr;
    ThreadSettings threads;
    // Gather records at every n-th global photon (0: the default, 16). Their
    // blend blurs over some 9 records' spacing; progressive passes shrink it
    // with the photon radius so that the blur goes as the radius does.
    std::size_t gather_record_stride = 0;
    // Final-gather rays per gather record (0: the default, 64). Progressive
    // passes take fewer: their records' noise averages over the passes.
    int gather_record_rays = 0;
    // Caustic records (a trace of their own for their sites). They serve only
    // the default caustic estimate, which progressive passes do not use.
    bool caustic_records = true;
};

struct PhotonMapStats {
    std::uint64_t global_emitted = 0;
    std::uint64_t caustic_emitted = 0;
    std::size_t global_stored = 0;
    std::size_t caustic_stored = 0;
    std::size_t irradiance_points = 0;
    std::size_t kd_trees_built = 0;
    bool global_built = false;
    bool caustic_built = false;
    std::string global_reason;   // why the map was (not) built
    std::string caustic_reason;
    PhaseTimings timings;        // emission + tracing, kd-tree build, irradiance
    std::vector<std::string> warnings;
};

class PhotonMaps {
public:
    // Traces photons and builds only the maps the scene's effects (and the
    // settings' toggles) call for. Throws SettingsError, Cancelled.
    static std::shared_ptr<const PhotonMaps> build(const Scene& scene, const PhotonSettings& settings,
                                                   const BuildOptions& options = {});

    explicit PhotonMaps(std::unique_ptr<detail::PhotonMapsData> data);
    ~PhotonMaps();
    PhotonMaps(const PhotonMaps&) = delete;
    PhotonMaps& operator=(const PhotonMaps&) = delete;

    const PhotonSettings& settings() const;
    const PhotonMapStats& stats() const;
    // Bytes held by photons, precomputed irradiance, kd-trees and record
    // caches: about 41 per stored global photon at the default settings (12
    // for the packed photon, ~18 for its kd-tree with the position, ~7 for the
    // irradiance at every 4th photon, ~2 for the gather records), at most 48
    // (checked at 10 million photons by tests/stress/test_photon_map_memory.cpp).
    std::size_t bytes() const;

    const detail::PhotonMapsData& data() const { return *m_data; }

private:
    std::unique_ptr<detail::PhotonMapsData> m_data;
};

} // namespace pm
