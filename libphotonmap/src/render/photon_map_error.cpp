// The photon maps' share of a frame's error (Frame::error.photon_map).
//
// With the record caches, a pixel's indirect and caustic light are blends
// of records that every frame of the same maps reads: their error does not
// fall with the frame's samples, and the noise probes (which draw new
// samples over the same records) cannot see it. It is estimated as a
// relative error of each layer, times the layer's RMS over the frame:
//   photon_map^2 = (g * rms(indirect))^2 + (c * rms(caustic))^2,
// with g and c falling as the emitted photons grow. The relative errors
// were measured as the RMS difference of frames rendered from maps of two
// photon seeds (over sqrt 2), on cornell-glass, cornell-glossy and
// cornell-plastic at the three presets (bench/cost_grid --decompose), and
// fit in log space: g = 0.048 at 200k global photons, c = 0.076 at 2M
// caustic photons, both as N^-0.2; the fit holds those nine measurements
// within 0.72-1.24x (docs/cost-model.md). The density estimate's blur
// (bias) is not in it.
#include "error_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

constexpr double kIndirectRelative = 0.048;  // at kGlobalAt photons
constexpr double kCausticRelative = 0.076;   // at kCausticAt photons
constexpr double kGlobalAt = 200'000.0;
constexpr double kCausticAt = 2'000'000.0;
constexpr double kPhotonExponent = -0.2;

// Mean over pixels and channels of a layer's squared value (0 when absent).
double mean_square(const Frame& frame, Layer layer) {
    if (!frame.has(layer)) return 0.0;
    const Image& img = frame.layer(layer);
    if (img.rgb.empty()) return 0.0;
    double s = 0.0;
    for (float v : img.rgb)
        if (std::isfinite(v)) s += double(v) * double(v);
    return s / double(img.rgb.size());
}

double relative(double at_photons, std::uint64_t emitted, double at) {
    if (emitted == 0) return 0.0;
    return at_photons * std::pow(double(emitted) / at, kPhotonExponent);
}

} // namespace

double photon_map_error(const Frame& frame, const PhotonMapsData& maps, bool record_caches) {
    (void)record_caches; // without the caches the gather's share moves into the noise term; the maps' stays
    const double g = relative(kIndirectRelative, maps.stats.global_emitted, kGlobalAt);
    const double c = relative(kCausticRelative, maps.stats.caustic_emitted, kCausticAt);
    return std::sqrt(g * g * mean_square(frame, Layer::indirect) + c * c * mean_square(frame, Layer::caustic));
}

} // namespace pm::detail
