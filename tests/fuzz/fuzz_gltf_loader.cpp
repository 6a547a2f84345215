// libFuzzer target over the glTF / GLB loader (pm::Scene::load_from_memory),
// as the service calls it: self-contained input only. The contract: bad input
// is a pm::SceneError; anything else escaping (another exception type, a
// crash, an ASan/UBSan report) is a bug. A scene that loads is also pushed
// through a tiny photon build and render, whose every pixel must be finite
// and non-negative.
#include <photonmap/photonmap.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

namespace {

void check(bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz_gltf_loader: %s\n", what);
    std::abort();
}

void render_tiny(const pm::Scene& scene) {
    pm::PhotonSettings ps;
    ps.global_photons = 64;
    ps.caustic_photons = 64;
    ps.max_depth = 8;
    const pm::BuildOptions bo{{}, nullptr, {1}};
    const auto maps = pm::PhotonMaps::build(scene, ps, bo);
    pm::RenderSettings rs;
    rs.width = rs.height = 4;
    rs.spp = 1;
    rs.gather_rays = 1;
    rs.glossy_samples = 1;
    rs.max_specular_depth = 4;
    const pm::Frame f = pm::render(scene, *maps, scene.camera(0), rs, {{}, nullptr, {1}});
    for (pm::Layer l : pm::kAllLayers) {
        if (!f.has(l)) continue;
        for (float v : f.layer(l).rgb) check(std::isfinite(v) && v >= 0.0f, "a rendered value is not finite and >= 0");
    }
    for (const auto& w : f.warnings) check(w.find("non-finite") == std::string::npos, "non-finite samples dropped");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const pm::LoadOptions options{.allow_external_files = false, .source_name = "fuzz input"};
    std::shared_ptr<const pm::Scene> scene;
    try {
        scene = pm::Scene::load_from_memory(std::span<const unsigned char>(data, size), options);
    } catch (const pm::SceneError&) {
        return 0; // refused, as documented
    }
    // Small scenes only: the render is a check, not a benchmark.
    if (scene->triangle_count() <= 4096) render_tiny(*scene);
    return 0;
}
