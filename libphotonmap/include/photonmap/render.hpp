#pragma once
// The second pass: ray tracing that reads the photon maps. Never mutates the
// scene or the maps; any number of renders may run at once.
#include <photonmap/camera.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/progress.hpp>
#include <photonmap/settings.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace pm {

class Scene;
class PhotonMaps;

// A rectangle of the frame's pixels: columns [x0, x1), rows [y0, y1), row 0
// at the top. Every pixel draws from the same per-pixel sample streams as in
// the whole frame, so a region is bit-identical to those pixels of it (tiles
// of one big frame can be rendered anywhere and assembled).
struct PixelRegion {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
};

// Fixed-radius photon estimates: every photon within the radius that
// another, independent set of maps gives at the point (its k-NN disc),
// times `scale`. Linear in this frame's photons, so unbiased where their
// density is smooth however few the disc holds (a k-NN estimate is not: at
// k = 14 it read 1.2 % high). Progressive passes shrink `scale`.
struct RadiusGuide {
    const PhotonMaps* maps = nullptr;
    double scale = 1.0;
};

struct RenderOptions {
    ProgressCallback progress;
    const CancelToken* cancel = nullptr;
    ThreadSettings threads;
    // Only these pixels of the settings.width x settings.height frame; the
    // Frame is then region-sized. Unset: the whole frame.
    std::optional<PixelRegion> region;
    // Read and fill the maps' world-space caches (final-gather records and
    // caustic irradiance at caustic photons). Off: every sample gathers and
    // estimates itself, as before the caches (for comparisons).
    bool record_caches = true;
    // Jensen's approximate evaluation where a rough glossy lobe is seen
    // through another rough lobe: the global map's irradiance times the
    // lobes' albedo / pi instead of a recursion. Exact only where the incident
    // field is uniform, and that bias does not shrink with the photon radii,
    // so progressive rendering turns it off.
    bool approximate_glossy = true;
    // The adaptive pass's choice made elsewhere: one flag per pixel of the
    // region (row-major); a flagged pixel takes max_spp - spp more samples.
    // Unset, the choice comes from this frame's own first samples. A choice
    // that does not depend on the samples it weighs keeps each pixel's mean
    // unbiased (progressive passes take it from their first pass).
    std::shared_ptr<const std::vector<std::uint8_t>> refine_mask;
    // Estimate Frame::error (probe pixels sampled twice more, some 5 % of a
    // frame). Off, and without a stopping rule (which needs it), the error
    // stays zero: progressive passes past the second take theirs from the
    // passes' spread.
    bool error_estimate = true;
    std::optional<RadiusGuide> radius_guide;
    // Compute the `photons` view layer (a lookup per sample that only that
    // view needs). Off: the frame has no photons layer.
    bool photons_view = true;
    bool aux_layers = false; // also fill Frame::aux (albedo, normal, depth)
    // Stopping rules. After the settings' passes, rounds of samples are
    // added (each to the tenth of the pixels that differ most from their
    // neighbours for their samples, doubling theirs) while the frame's estimated error
    // (Frame::error) is above target_error (> 0), and while the next round,
    // predicted from the last one, ends within time_budget seconds (> 0) of
    // the start. Either may be used alone; Frame::stopped_by says which rule
    // ended it. The image is a function of the rounds taken, so the same
    // rounds give the same image whatever the thread count.
    double target_error = 0.0;
    double time_budget = 0.0;
    int max_rounds = 64;
};

// L = emitted + I1 direct + I2 specular/glossy + I3 caustics + I4 indirect
// (final gather); plus the `photons` view of the global map. Layers the
// scene does not call for are absent from the frame.
// Throws SettingsError (also for a region outside the frame), Cancelled.
Frame render(const Scene& scene, const PhotonMaps& maps, const Camera& camera,
             const RenderSettings& settings, const RenderOptions& options = {});

// The layers render() will fill for this scene and these maps, known before
// any ray is traced (so a caller can refuse an absent layer up front).
std::vector<Layer> planned_layers(const Scene& scene, const PhotonMaps& maps, const RenderOptions& options = {});

} // namespace pm
