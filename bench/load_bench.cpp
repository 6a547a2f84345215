// Load time of a glTF/GLB file (the JSON is parsed once, docs/gltf-mapping.md):
// Scene::load_from_memory on bytes already in memory, repeated, min and
// median in milliseconds. The file's bytes are read once, outside the timing.
// --upload times photonmapd's path instead: GltfInput::read, the triangle
// count of its precheck, then Scene::load of that input.
//   load_bench FILE [REPEATS] [--upload]   (scripts/make_load_assets.py writes the inputs)
#include <photonmap/gltf_input.hpp>
#include <photonmap/scene.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: load_bench FILE [REPEATS] [--upload]\n");
        return 2;
    }
    const std::filesystem::path file = argv[1];
    const int repeats = argc > 2 ? std::max(1, std::stoi(argv[2])) : 5;
    const bool upload = argc > 3 && std::string(argv[3]) == "--upload";
    std::ifstream in(file, std::ios::binary);
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    pm::LoadOptions options;
    options.source_name = file.filename().string();
    std::vector<double> ms;
    std::size_t triangles = 0;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        std::shared_ptr<const pm::Scene> scene;
        if (upload) {
            pm::GltfInput input = pm::GltfInput::read(bytes, options);
            if (input.instanced_triangles() == 0) std::fprintf(stderr, "no triangles counted\n");
            scene = pm::Scene::load(std::move(input), options, file.parent_path());
        } else {
            scene = pm::Scene::load_from_memory(bytes, options, file.parent_path());
        }
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        triangles = scene->triangle_count();
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%s: %zu bytes, %zu triangles, %s min %.1f ms, median %.1f ms (%d runs)\n",
                file.filename().c_str(), bytes.size(), triangles, upload ? "read + precheck + load" : "load",
                ms.front(), ms[ms.size() / 2], repeats);
    return 0;
}
