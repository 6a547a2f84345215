#pragma once
// Renders of small analytic scenes that need no photon maps (direct light,
// emission, specular paths only): uniform spp, no adaptive pass, so every
// pixel's sample count is exact; plus a pixel reader.
#include <photonmap/photonmap.hpp>

#include <glm/vec3.hpp>

#include <cstddef>

namespace pm::test {

inline Frame render_without_maps(const Scene& scene, int resolution, int spp) {
    PhotonSettings ps;
    ps.global_photons = 1000;
    ps.caustic_photons = 1000;
    ps.global_map = Toggle::off;
    ps.caustics = Toggle::off;
    const auto maps = PhotonMaps::build(scene, ps);
    RenderSettings rs;
    rs.width = resolution;
    rs.height = resolution;
    rs.spp = spp;
    rs.max_spp = spp;
    rs.gather_rays = 1;
    return render(scene, *maps, scene.camera(0), rs);
}

inline glm::vec3 pixel(const Image& img, int x, int y) {
    const std::size_t i = 3 * (std::size_t(y) * std::size_t(img.width) + std::size_t(x));
    return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

} // namespace pm::test
