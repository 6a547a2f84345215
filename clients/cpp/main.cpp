// example: load a glTF scene, build small photon maps, render 64x64 and write
// a PNG -- the smallest program on top of the installed libphotonmap.
//
//   example SCENE.gltf OUT.png [WIDTH HEIGHT]
#include <photonmap/photonmap.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s SCENE.gltf|.glb OUT.png [WIDTH HEIGHT]\n", argv[0]);
        return 2;
    }
    try {
        const auto scene = pm::Scene::load(argv[1]);

        // Small settings: this is a smoke test of the API, not a beauty shot.
        pm::PhotonSettings photons;
        photons.global_photons = 20'000;
        photons.caustic_photons = 50'000;
        const auto maps = pm::PhotonMaps::build(*scene, photons);

        pm::RenderSettings render;
        render.width = argc > 4 ? std::atoi(argv[3]) : 64;
        render.height = argc > 4 ? std::atoi(argv[4]) : 64;
        render.spp = 1;
        render.gather_rays = 8;
        const pm::Frame frame = pm::render(*scene, *maps, scene->camera(0), render);

        pm::write_png(frame, argv[2]);
        const pm::PhotonMapStats& st = maps->stats();
        std::printf("%s: %zu triangles, %zu global + %zu caustic photons stored, wrote %dx%d %s\n", argv[1],
                    scene->triangle_count(), st.global_stored, st.caustic_stored, frame.width, frame.height,
                    argv[2]);
        return 0;
    } catch (const pm::Error& e) {
        // SceneError, SettingsError, ImageError: the message says where.
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected error: %s\n", e.what());
        return 1;
    }
}
