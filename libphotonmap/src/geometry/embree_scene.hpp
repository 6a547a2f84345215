#pragma once
// The one file that knows Embree: a static BVH over triangle meshes with
// closest-hit and occlusion queries. Thread-safe for queries after build.
#include "hit_filter.hpp"
#include "ray.hpp"
#include "triangle_mesh.hpp"

#include <glm/vec3.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pm::detail {

class EmbreeScene {
public:
    // The meshes must outlive this object: Embree shares their buffers. With
    // a `filter`, meshes it says have holes let every query through those,
    // and camera rays pass what it hides from the camera.
    explicit EmbreeScene(const std::vector<TriangleMesh>& meshes, std::unique_ptr<const HitFilter> filter = nullptr);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    Hit intersect(const Ray& ray) const;
    // A ray from the camera: as intersect, and candidates the filter hides
    // from the camera are passed (back-face culling, scene/back_face_culling.hpp).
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
