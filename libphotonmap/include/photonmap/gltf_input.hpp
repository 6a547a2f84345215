#pragma once
// A glTF or GLB input read once: the GLB container split and the JSON
// scanned (LoadOptions::json) and parsed, not yet validated or built. A
// caller that must refuse costly input before loading it (photonmapd) reads
// its cheap facts here, then builds the scene from the same parsed document
// with Scene::load(GltfInput&&, ...): the JSON text is parsed once.
#include <photonmap/scene.hpp>

#include <cstdint>
#include <memory>
#include <span>

namespace pm {

namespace detail { struct ParsedGltf; }

class GltfInput {
public:
    // Throws SceneError naming options.source_name: empty input, a broken GLB
    // container, invalid JSON; JsonLimitError (json_scan.hpp) for JSON past
    // options.json, found before anything is parsed. `bytes` must outlive
    // the input (a GLB's BIN chunk is not copied).
    static GltfInput read(std::span<const unsigned char> bytes, const LoadOptions& options);

    GltfInput(GltfInput&&) noexcept;
    GltfInput& operator=(GltfInput&&) noexcept;
    ~GltfInput();

    bool is_glb() const;
    // Triangles once every node's mesh is instanced, counted from the
    // accessors' counts without decoding any buffer: what loading costs is
    // about proportional to it, so a small file instancing a mesh on
    // thousands of nodes can be refused first. Each node has at most one
    // parent (validation refuses more), so the sum over nodes bounds what loads.
    std::uint64_t instanced_triangles() const;

private:
    explicit GltfInput(std::unique_ptr<detail::ParsedGltf> parsed);
    std::unique_ptr<detail::ParsedGltf> m_parsed;
    friend class Scene;
};

} // namespace pm
