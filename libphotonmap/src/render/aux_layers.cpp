#include "aux_layers.hpp"

#include "camera_rays.hpp"
#include "frame_sampler.hpp"
#include "../core/thread_arena.hpp"
#include "../geometry/embree_scene.hpp"
#include "../scene/make_surface.hpp"
#include <photonmap/error.hpp>

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace pm::detail {

AuxLayers render_aux_layers(const SceneData& scene, const Camera& camera, const RenderSettings& settings,
                            const PixelRegion& region, const RenderOptions& options) {
    const int w = settings.width, spp = settings.spp, rw = region.width(), rh = region.height();
    const int max_spp = std::max(spp, settings.max_spp);
    const CameraRays rays(camera, w, settings.height);
    AuxLayers aux{Image(rw, rh), Image(rw, rh),
                  std::vector<float>(std::size_t(rw) * std::size_t(rh), std::numeric_limits<float>::infinity())};
    run_in_arena(options.threads, [&] {
        oneapi::tbb::parallel_for(region.y0, region.y1, [&](int y) {
            if (options.cancel && options.cancel->is_cancelled()) throw Cancelled();
            enable_flush_to_zero();
            for (int x = region.x0; x < region.x1; ++x) {
                // Whole-frame pixel index, as the frame sampler's streams use it.
                const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
                const std::size_t out = std::size_t(y - region.y0) * std::size_t(rw) + std::size_t(x - region.x0);
                glm::vec3 albedo(0.0f), normal(0.0f);
                float depth = std::numeric_limits<float>::infinity();
                for (int s = 0; s < spp; ++s) {
                    // The first pass's samples (FrameSampler): same streams, same positions.
                    Rng rng(settings.seed, RngDomain::pixels, pixel_stream(pixel, max_spp, s));
                    const glm::vec2 j = pixel_jitter(rng, s, spp, jitter_pattern(settings.seed, pixel, 0));
                    const Ray ray = rays.ray(float(x) + j.x, float(y) + j.y);
                    const Hit hit = scene.bvh->intersect_camera(ray); // as render()'s camera rays
                    if (!hit.valid()) continue;
                    const Surface surf = make_surface(scene, ray, hit);
                    // The base colour as resolved at the hit (textures included): what denoisers call albedo.
                    albedo += glm::clamp(surf.params.base_color, glm::vec3(0.0f), glm::vec3(1.0f));
                    normal += surf.ns_facing();
                    // Z is the distance along the view axis, not along the ray (EXR/compositing convention).
                    depth = std::min(depth, hit.t * glm::dot(ray.dir, camera.forward));
                }
                const std::size_t o = out * 3;
                const float inv = 1.0f / float(spp);
                const float nl = glm::length(normal);
                for (int c = 0; c < 3; ++c) {
                    aux.albedo.rgb[o + c] = albedo[c] * inv;
                    aux.normal.rgb[o + c] = nl > 0.0f ? normal[c] / nl : 0.0f;
                }
                aux.depth[out] = depth;
            }
        });
    });
    return aux;
}

} // namespace pm::detail
