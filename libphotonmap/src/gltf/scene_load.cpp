// Scene::load: a glTF or GLB file to a finished Scene. It lives with the
// loader, above the scene's data model, so that the model knows nothing of
// the format that fills it.
#include "gltf_loader.hpp"
#include "../scene/environment_light.hpp"
#include "../scene/scene_data.hpp"
#include <photonmap/error.hpp>
#include <photonmap/gltf_input.hpp>

#include <fstream>
#include <iterator>

namespace pm {

std::shared_ptr<const Scene> Scene::load(const std::filesystem::path& file, const LoadOptions& options) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw SceneError(file.string() + ": cannot open file", ErrorLocation{file.string(), ""});
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LoadOptions o = options;
    if (o.source_name == LoadOptions{}.source_name) o.source_name = file.string();
    return load_from_memory(bytes, o, file.parent_path());
}

namespace {

// The scene of one glTF load, finalized; every SceneError leaving names its file as a field.
template <class Load>
std::shared_ptr<const Scene> finish_load(const LoadOptions& options, Load load) {
    try {
        std::unique_ptr<detail::SceneData> data = load();
        try {
            detail::attach_environment(*data, options);
            detail::finalize_scene(*data);
        } catch (const SceneError&) {
            throw;
        } catch (const Error& e) {
            throw SceneError(options.source_name + ": " + e.what());
        }
        return std::make_shared<const Scene>(std::move(data));
    } catch (const SceneError& e) {
        if (!e.where().file.empty()) throw;
        if (dynamic_cast<const TextureBudgetError*>(&e))
            throw TextureBudgetError(e.what(), ErrorLocation{options.source_name, e.where().element});
        throw SceneError(e.what(), ErrorLocation{options.source_name, e.where().element});
    }
}

} // namespace

std::shared_ptr<const Scene> Scene::load_from_memory(std::span<const unsigned char> bytes, const LoadOptions& options,
                                                     const std::filesystem::path& base_dir) {
    return finish_load(options, [&] { return detail::load_gltf(bytes, options, base_dir); });
}

std::shared_ptr<const Scene> Scene::load(GltfInput&& input, const LoadOptions& options,
                                         const std::filesystem::path& base_dir) {
    if (!input.m_parsed) throw SceneError(options.source_name + ": glTF input already loaded", ErrorLocation{options.source_name, ""});
    std::unique_ptr<detail::ParsedGltf> parsed = std::move(input.m_parsed);
    return finish_load(options, [&] { return detail::load_gltf(std::move(*parsed), options, base_dir); });
}

} // namespace pm
