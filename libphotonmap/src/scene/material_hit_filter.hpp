#pragma once
// The BVH's hit filter for a loaded scene, read from its materials: alpha
// MASK and BLEND cut holes (surface_attributes.hpp), and camera rays pass
// the back faces of single-sided materials (back_face_culling.hpp).
#include "scene_data.hpp"
#include "../geometry/hit_filter.hpp"

namespace pm::detail {

class MaterialHitFilter final : public HitFilter {
public:
    // `scene` must outlive the filter; its meshes are the BVH's.
    explicit MaterialHitFilter(const SceneData& scene) : m_scene(scene) {}

    bool has_holes(std::uint32_t mesh) const override;
    bool is_hole(std::uint32_t mesh, std::uint32_t triangle, glm::vec2 bary, float u) const override;
    bool hidden_from_camera(std::uint32_t mesh, std::uint32_t triangle, const glm::vec3& dir) const override;

private:
    const SceneData& m_scene;
};

} // namespace pm::detail
