#include "embree_scene.hpp"

#include "../scene/scene_data.hpp"
#include <photonmap/error.hpp>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace pm::detail {

namespace {

struct DeviceState {
    std::mutex mutex;
    std::string first_error;
    std::atomic<std::ptrdiff_t> bytes{0};
};

void on_error(void* user, RTCError code, const char* message) {
    auto* state = static_cast<DeviceState*>(user);
    std::lock_guard lock(state->mutex);
    if (state->first_error.empty())
        state->first_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

bool on_memory(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<DeviceState*>(user)->bytes += bytes;
    return true;
}

} // namespace

struct EmbreeScene::Impl {
    DeviceState state;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
};

void enable_flush_to_zero() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

EmbreeScene::EmbreeScene(const std::vector<TriangleMesh>& meshes) : m_impl(std::make_unique<Impl>()) {
    m_impl->device = rtcNewDevice("verbose=0");
    if (!m_impl->device) throw Error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(m_impl->device, on_error, &m_impl->state);
    rtcSetDeviceMemoryMonitorFunction(m_impl->device, on_memory, &m_impl->state);
    m_impl->scene = rtcNewScene(m_impl->device);
    rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);

    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const TriangleMesh& mesh = meshes[i];
        RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // positions carries one spare element: Embree reads 16 bytes past the last vertex.
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   mesh.positions.data(), 0, sizeof(glm::vec3), mesh.vertex_count());
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   mesh.indices.data(), 0, 3 * sizeof(std::uint32_t),
                                   mesh.triangle_count());
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(m_impl->scene, geom, unsigned(i));
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(m_impl->scene);
    if (!m_impl->state.first_error.empty()) {
        const std::string message = m_impl->state.first_error;
        rtcReleaseScene(m_impl->scene);
        rtcReleaseDevice(m_impl->device);
        throw Error("building the BVH: " + message);
    }
    m_bytes = std::size_t(std::max<std::ptrdiff_t>(0, m_impl->state.bytes.load()));
}

EmbreeScene::~EmbreeScene() {
    if (m_impl->scene) rtcReleaseScene(m_impl->scene);
    if (m_impl->device) rtcReleaseDevice(m_impl->device);
}

Hit EmbreeScene::intersect(const Ray& ray) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = ray.tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->scene, &context, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.t = rh.ray.tfar;
    hit.mesh = rh.hit.geomID;
    hit.triangle = rh.hit.primID;
    hit.uv = {rh.hit.u, rh.hit.v};
    return hit;
}

bool EmbreeScene::occluded(const glm::vec3& origin, const glm::vec3& dir, float tmax) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay r;
    r.org_x = origin.x;
    r.org_y = origin.y;
    r.org_z = origin.z;
    r.dir_x = dir.x;
    r.dir_y = dir.y;
    r.dir_z = dir.z;
    r.tnear = 0.0f;
    r.tfar = tmax;
    r.time = 0.0f;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(m_impl->scene, &context, &r);
    return r.tfar == -std::numeric_limits<float>::infinity();
}

} // namespace pm::detail
