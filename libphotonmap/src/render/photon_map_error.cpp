#include "error_estimate.hpp"

#include <cmath>

namespace pm::detail {

namespace {

// Provisional until measured.
constexpr double kIndirectRelativeError = 0.05;
constexpr double kCausticRelativeError = 0.05;

// Mean over pixels and channels of a layer's squared value (0 when absent).
double mean_square(const Frame& frame, Layer layer) {
    if (!frame.has(layer)) return 0.0;
    const Image& img = frame.layer(layer);
    if (img.rgb.empty()) return 0.0;
    double s = 0.0;
    for (float v : img.rgb) s += double(v) * double(v);
    return s / double(img.rgb.size());
}

} // namespace

double photon_map_error(const Frame& frame, const PhotonMapsData& maps, bool record_caches) {
    (void)maps;
    (void)record_caches;
    const double g = kIndirectRelativeError, c = kCausticRelativeError;
    return std::sqrt(g * g * mean_square(frame, Layer::indirect) + c * c * mean_square(frame, Layer::caustic));
}

} // namespace pm::detail
