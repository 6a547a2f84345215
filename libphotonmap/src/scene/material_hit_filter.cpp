#include "material_hit_filter.hpp"

#include "back_face_culling.hpp"
#include "surface_attributes.hpp"

namespace pm::detail {

bool MaterialHitFilter::has_holes(std::uint32_t mesh) const {
    const std::uint32_t material = m_scene.meshes[mesh].material;
    return material < m_scene.material_textures.size() &&
           m_scene.material_textures[material].alpha_mode != AlphaMode::opaque;
}

bool MaterialHitFilter::is_hole(std::uint32_t mesh, std::uint32_t triangle, glm::vec2 bary, float u) const {
    return passes_through(m_scene, mesh, triangle, bary, u);
}

bool MaterialHitFilter::hidden_from_camera(std::uint32_t mesh, std::uint32_t triangle, const glm::vec3& dir) const {
    const TriangleMesh& m = m_scene.meshes[mesh];
    return culls_back_faces(m_scene.materials[m.material]) && arrives_at_back(m, triangle, dir);
}

} // namespace pm::detail
