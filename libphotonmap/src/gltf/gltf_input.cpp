#include <photonmap/gltf_input.hpp>

#include "gltf_instanced_triangles.hpp"
#include "gltf_validation.hpp"

namespace pm {

GltfInput GltfInput::read(std::span<const unsigned char> bytes, const LoadOptions& options) {
    return GltfInput(std::make_unique<detail::ParsedGltf>(detail::parse_gltf(bytes, options.source_name, options.json)));
}

GltfInput::GltfInput(std::unique_ptr<detail::ParsedGltf> parsed) : m_parsed(std::move(parsed)) {}
GltfInput::GltfInput(GltfInput&&) noexcept = default;
GltfInput& GltfInput::operator=(GltfInput&&) noexcept = default;
GltfInput::~GltfInput() = default;

bool GltfInput::is_glb() const { return m_parsed && m_parsed->glb; }

std::uint64_t GltfInput::instanced_triangles() const {
    return m_parsed ? detail::instanced_triangles(m_parsed->document) : 0;
}

} // namespace pm
