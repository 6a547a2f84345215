#pragma once
// Per-request limits of photonmapd. Every one is a command-line flag; a
// request past a limit is refused with 400 (413 for the body) naming it.
#include <photonmap/json_scan.hpp>

#include <cstddef>
#include <cstdint>

namespace pmd {

struct Limits {
    // --max-body-bytes; with the JSON and scene copies an upload makes while it
    // is checked and loaded, 64 MiB keeps one request under 512 MiB resident.
    std::size_t max_body_bytes = std::size_t(64) << 20;
    std::uint64_t max_pixels = 2048ull * 2048ull;          // --max-pixels (width x height; ~84 bytes each while rendering)
    int max_spp = 1024;                                    // --max-spp
    std::uint64_t max_photons = 50'000'000;                // --max-photons (each of global, caustic)
    double max_wait_seconds = 60.0;                        // --max-wait-seconds (frame waiting for a build)
    int max_path_frames = 10'000;                          // --max-path-frames
    // --max-triangles, after instancing (the library's own cap is 2^25); the
    // loader needs ~115 bytes per triangle, so 2M keeps a load near 250 MiB.
    std::uint64_t max_triangles = 2'000'000;
    // --max-json-depth, --max-json-values (uploads, paths): checked by pm::scan_json before any parse.
    pm::JsonLimits json{128, 1'000'000};
    // --max-texture-bytes: a scene's decoded images (texture pyramids and the
    // environment image), checked from their headers before decoding; far
    // under the cache budget, so that one small GLB cannot fill it.
    std::size_t max_texture_bytes = std::size_t(512) << 20;
    int max_waiting_frames = 32;                           // --max-waiting-frames: frames waiting for a build at once
    // Budgets on the predicted cost of work (request_cost.hpp); 0 derives
    // them: the cache budget (at least 256 MiB), 5x and 1x the request timeout.
    std::size_t max_build_bytes = 0;                       // --max-build-bytes: predicted build peak
    double max_build_seconds = 0.0;                        // --max-build-seconds: predicted build time
    double max_frame_seconds = 0.0;                        // --max-frame-seconds: predicted frame time
    // --max-progressive-seconds: the longest time_budget of a progressive
    // stream or a converged frame (longer ones are cut to it).
    double max_progressive_seconds = 300.0;
};

// The flag that sets the limit a scan crossed, for the message of the refusal.
inline const char* json_limit_flag(pm::JsonScan::Crossed crossed) {
    return crossed == pm::JsonScan::Crossed::depth ? "--max-json-depth" : "--max-json-values";
}

} // namespace pmd
