// Every Khronos sample model that loads renders finite and not black under
// the default light (a light-less model gets it; LoadOptions::default_light).
// One variant per model (GLB, else .gltf, else embedded), small frames.
//
// With PHOTONMAP_GALLERY_OUT=file.png the same run writes a contact sheet of
// the models in name order (PHOTONMAP_GALLERY_TILE pixels per tile, default
// 32 here; scripts/make_gallery.sh makes docs/gallery.png with 192).
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

fs::path samples_dir() {
    if (const char* env = std::getenv("PHOTONMAP_GLTF_SAMPLES_DIR")) return env;
    return fs::path(PHOTONMAP_SHARED_DIR) / "external" / "gltf-sample-assets";
}

// One file per model directory, by variant preference.
std::vector<fs::path> one_variant_per_model(const fs::path& models) {
    std::vector<fs::path> out;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(models))
        if (e.is_directory()) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& dir : dirs)
        for (const char* variant : {"glTF-Binary", "glTF", "glTF-Embedded"}) {
            const fs::path v = dir / variant;
            if (!fs::is_directory(v)) continue;
            fs::path found;
            for (const auto& f : fs::directory_iterator(v)) {
                const std::string ext = f.path().extension().string();
                if (ext == ".glb" || ext == ".gltf") found = f.path();
            }
            if (!found.empty()) {
                out.push_back(found);
                break;
            }
        }
    return out;
}

int env_int(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v ? std::max(8, std::atoi(v)) : fallback;
}

} // namespace

TEST(SampleGallery, EveryLoadableModelRendersFiniteAndNotBlack) {
    const fs::path models = samples_dir() / "Models";
    if (!fs::is_directory(models)) GTEST_SKIP() << "no glTF sample assets at " << models;
    const char* out = std::getenv("PHOTONMAP_GALLERY_OUT");
    const int tile = env_int("PHOTONMAP_GALLERY_TILE", 32);

    pm::PhotonSettings ps;
    ps.global_photons = out ? 100000 : 5000;
    ps.caustic_photons = out ? 200000 : 5000;
    pm::RenderSettings rs;
    rs.width = tile;
    rs.height = tile;
    rs.spp = out ? 16 : 1;
    rs.gather_rays = out ? 4 : 1;

    std::vector<pm::Image> tiles;
    int rendered = 0;
    for (const fs::path& file : one_variant_per_model(models)) {
        const std::string name = file.parent_path().parent_path().filename().string();
        std::shared_ptr<const pm::Scene> scene;
        try {
            scene = pm::Scene::load(file);
        } catch (const pm::SceneError& e) {
            // Only a required extension we do not implement may refuse a model.
            EXPECT_NE(std::string(e.what()).find("extension"), std::string::npos) << name << ": " << e.what();
            continue;
        }
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
        const pm::Image& img = f.layer(pm::Layer::combined);
        double sum = 0.0;
        bool finite = true;
        for (const float v : img.rgb) {
            finite &= std::isfinite(v);
            sum += v;
        }
        EXPECT_TRUE(finite) << name << ": non-finite pixels";
        // With the default light every scene has a light; a scene loaded with
        // none (default light off or not built in) may be black.
        if (!scene->lights().empty())
            EXPECT_GT(sum / double(img.rgb.size()), 1e-3) << name << ": black under its lights or the default light";
        ++rendered;
        tiles.push_back(img);
        if (out) std::cout << "[          ] " << tiles.size() << " " << name << "\n";
    }
    EXPECT_GT(rendered, 20) << "fewer sample models rendered than expected";

    if (out && !tiles.empty()) {
        const int cols = 6, rows = int((tiles.size() + cols - 1) / cols);
        pm::Frame sheet;
        sheet.width = cols * tile;
        sheet.height = rows * tile;
        pm::Image all(sheet.width, sheet.height);
        for (std::size_t i = 0; i < tiles.size(); ++i) {
            const int ox = int(i % cols) * tile, oy = int(i / cols) * tile;
            for (int y = 0; y < tile; ++y)
                for (int x = 0; x < tile; ++x)
                    for (int c = 0; c < 3; ++c)
                        all.rgb[3 * (std::size_t(oy + y) * std::size_t(sheet.width) + std::size_t(ox + x)) + std::size_t(c)] =
                            tiles[i].rgb[3 * (std::size_t(y) * std::size_t(tile) + std::size_t(x)) + std::size_t(c)];
        }
        sheet.layers[std::size_t(pm::Layer::combined)] = std::move(all);
        pm::write_png(sheet, out);
    }
}
