#pragma once
// The one file that knows Embree: a static BVH over triangle meshes with
// closest-hit and occlusion queries. Thread-safe for queries after build.
#include "ray.hpp"

#include <glm/vec3.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pm::detail {

struct TriangleMesh;
struct SceneData;

class EmbreeScene {
public:
    // The meshes must outlive this object: Embree shares their buffers.
    explicit EmbreeScene(const std::vector<TriangleMesh>& meshes);
    // With `scene` (which must outlive this object), meshes whose material is
    // alpha MASK or BLEND get a hit filter: holes let every query through.
    EmbreeScene(const std::vector<TriangleMesh>& meshes, const SceneData* scene);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    Hit intersect(const Ray& ray) const;
    // A ray from the camera: as intersect, and back faces of single-sided
    // materials are culled (shading/back_face_culling.hpp). Needs `scene`.
    Hit intersect_camera(const Ray& ray) const;
    // True when anything blocks the segment origin + t dir, t in (0, tmax).
    bool occluded(const glm::vec3& origin, const glm::vec3& dir, float tmax) const;
    // Bytes held by the BVH (as Embree's memory monitor reports).
    std::size_t bytes() const { return m_bytes; }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::size_t m_bytes = 0;
};

// Embree asks for flush-to-zero/denormals-are-zero in every tracing thread.
void enable_flush_to_zero();

} // namespace pm::detail
