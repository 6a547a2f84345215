#pragma once
// Albedo, normal and depth of the first surface each camera sample hits: the
// auxiliary layers compositors and denoisers (OIDN, OptiX) take beside the beauty.
#include <photonmap/frame.hpp>
#include <photonmap/render.hpp>

namespace pm::detail {

struct SceneData;

// The region's pixels (region-sized images), from the same sample positions
// as render()'s first pass (pixel_jitter); throws Cancelled.
AuxLayers render_aux_layers(const SceneData& scene, const Camera& camera, const RenderSettings& settings,
                            const PixelRegion& region, const RenderOptions& options);

} // namespace pm::detail
