// The public Scene: its accessors over the loaded SceneData, and the small
// value types of scene.hpp. Loading is gltf/scene_load.cpp; what a load
// derives from the data, finalize_scene.cpp.
#include "scene_data.hpp"

#include <photonmap/error.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace pm {

float Bounds::diagonal() const { return glm::length(hi - lo); }
glm::vec3 Bounds::center() const { return 0.5f * (lo + hi); }

std::string to_string(LightType t) {
    switch (t) {
    case LightType::point: return "point";
    case LightType::spot: return "spot";
    case LightType::directional: return "directional";
    case LightType::area: return "area";
    case LightType::environment: return "environment";
    }
    return "unknown";
}

Camera Camera::look_at(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up, float yfov) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(eye[i]) || !std::isfinite(target[i]) || !std::isfinite(up[i]))
            throw SettingsError("camera: eye, target and up must be finite");
    if (!(yfov > 0.0f && yfov < 3.14159f)) throw SettingsError("camera: yfov must be in (0, pi) radians");
    const glm::vec3 fwd = target - eye;
    if (!(glm::length(fwd) > 0.0f)) throw SettingsError("camera: eye and target coincide");
    Camera c;
    c.eye = eye;
    c.forward = glm::normalize(fwd);
    const glm::vec3 side = glm::cross(c.forward, up);
    if (!(glm::length(side) > 1e-6f * std::max(1.0f, glm::length(up))))
        throw SettingsError("camera: up is parallel to the view direction");
    c.up = glm::normalize(glm::cross(glm::normalize(side), c.forward));
    c.yfov = yfov;
    return c;
}

Scene::Scene(std::unique_ptr<detail::SceneData> data) : m_data(std::move(data)) {}
Scene::~Scene() = default;

const std::vector<Camera>& Scene::cameras() const { return m_data->cameras; }
Camera Scene::camera(std::size_t index) const {
    if (index >= m_data->cameras.size())
        throw SettingsError("camera " + std::to_string(index) + " out of range (" +
                            std::to_string(m_data->cameras.size()) + " cameras)");
    return m_data->cameras[index];
}
const std::vector<Material>& Scene::materials() const { return m_data->materials; }
const std::vector<TextureInfo>& Scene::textures() const { return m_data->texture_info; }
const std::vector<Light>& Scene::lights() const { return m_data->lights; }
const Effects& Scene::effects() const { return m_data->effects; }
const Bounds& Scene::bounds() const { return m_data->bounds; }
std::size_t Scene::triangle_count() const { return m_data->triangles; }
std::size_t Scene::bytes() const { return m_data->bytes; }
bool Scene::default_light() const { return m_data->default_light; }
const std::vector<std::string>& Scene::warnings() const { return m_data->warnings; }

} // namespace pm
