#include "medium_probe.hpp"

#include "../geometry/ray_offset.hpp"

#include <glm/geometric.hpp>

namespace pm::detail {

namespace {

// Enough for any sane stack of shells along one line; a walk that reaches it stops there.
constexpr int kMaxWalkHits = 256;
// Skewed off the axes, so axis-aligned boxes are not met at their edges.
const glm::vec3 kWalkDir = glm::normalize(glm::vec3(0.3141f, 0.8660f, 0.3883f));

} // namespace

MediumStack media_at(const SceneData& scene, const glm::vec3& p) {
    std::array<const Material*, kMaxWalkHits> entered{}; // fronts met along the walk, not yet left
    int n_entered = 0;
    std::array<const Material*, MediumStack::kCapacity> containing{}; // innermost first
    int n_containing = 0;
    Ray ray{p, kWalkDir};
    for (int i = 0; i < kMaxWalkHits; ++i) {
        const Hit hit = scene.bvh->intersect(ray);
        if (!hit.valid()) break;
        const TriangleMesh& mesh = scene.meshes[hit.mesh];
        const glm::vec3& a = mesh.positions[mesh.indices[3 * hit.triangle]];
        const glm::vec3& b = mesh.positions[mesh.indices[3 * hit.triangle + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[3 * hit.triangle + 2]];
        const glm::vec3 ng = glm::normalize(glm::cross(b - a, c - a));
        const glm::vec3 q = (1.0f - hit.uv.x - hit.uv.y) * a + hit.uv.x * b + hit.uv.y * c;
        const Material* m = &scene.materials[mesh.material];
        if (bounds_medium(*m)) {
            if (glm::dot(ray.dir, ng) < 0.0f) {
                if (n_entered < kMaxWalkHits) entered[std::size_t(n_entered++)] = m;
            } else {
                int j = n_entered - 1;
                while (j >= 0 && entered[std::size_t(j)] != m) --j;
                if (j >= 0) { // leaving what the walk entered: remove it
                    for (int k = j; k + 1 < n_entered; ++k) entered[std::size_t(k)] = entered[std::size_t(k + 1)];
                    --n_entered;
                } else if (n_containing < MediumStack::kCapacity) {
                    containing[std::size_t(n_containing++)] = m;
                }
            }
        }
        ray.origin = spawn_origin(q, ng, ray.dir);
    }
    MediumStack out;
    for (int i = n_containing - 1; i >= 0; --i) out.enter(containing[std::size_t(i)]); // outermost first
    return out;
}

MediumStack light_media(const SceneData& scene, std::size_t light) {
    const Light& l = scene.lights[light];
    switch (l.type) {
    case LightType::point:
    case LightType::spot: return media_at(scene, l.position);
    case LightType::area: {
        const TriangleMesh& mesh = scene.meshes[l.mesh];
        if (mesh.triangle_count() == 0) return {};
        const glm::vec3& a = mesh.positions[mesh.indices[0]];
        const glm::vec3& b = mesh.positions[mesh.indices[1]];
        const glm::vec3& c = mesh.positions[mesh.indices[2]];
        const glm::vec3 ng = glm::normalize(glm::cross(b - a, c - a));
        return media_at(scene, offset_ray_origin((a + b + c) / 3.0f, ng));
    }
    case LightType::directional:
    case LightType::environment: break;
    }
    return {};
}

} // namespace pm::detail
