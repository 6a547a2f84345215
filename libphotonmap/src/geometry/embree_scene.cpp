#include "embree_scene.hpp"

#include <photonmap/error.hpp>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <cmath>
#include <cstring>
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

struct FilterData {
    const HitFilter* filter = nullptr;
    std::uint32_t mesh = 0;
};

// A uniform number per (ray, triangle): the same ray meets the same triangle
// with the same answer, different rays decorrelate (BLEND coverage).
float ray_hash(float ox, float oy, float oz, float dx, float dy, float dz, unsigned prim) {
    std::uint32_t h = prim * 0x9E3779B9u;
    for (const float f : {ox, oy, oz, dx, dy, dz}) {
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        h ^= bits + 0x9E3779B9u + (h << 6) + (h >> 2);
        h *= 0x85EBCA6Bu;
        h ^= h >> 13;
    }
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return float(h >> 8) * (1.0f / 16777216.0f);
}

// Alpha cut-outs for both closest-hit and occlusion queries: a rejected
// candidate is skipped and traversal continues behind it.
void alpha_filter(const RTCFilterFunctionNArguments* args) {
    const auto* data = static_cast<const FilterData*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        const glm::vec2 bary(RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i));
        const float u = ray_hash(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                                 RTCRayN_org_z(args->ray, args->N, i), RTCRayN_dir_x(args->ray, args->N, i),
                                 RTCRayN_dir_y(args->ray, args->N, i), RTCRayN_dir_z(args->ray, args->N, i), prim);
        if (data->filter->is_hole(data->mesh, prim, bary, u)) args->valid[i] = 0;
    }
}

// Camera rays carry the filter in their context: the second filter stage
// (after alpha) passes what the filter hides from the camera, for them only.
struct CameraContext {
    RTCIntersectContext base; // first: Embree hands the filter a pointer to it
    const HitFilter* filter = nullptr;
};

void camera_filter(const RTCFilterFunctionNArguments* args) {
    const HitFilter& filter = *reinterpret_cast<const CameraContext*>(args->context)->filter;
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const glm::vec3 dir(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                            RTCRayN_dir_z(args->ray, args->N, i));
        if (filter.hidden_from_camera(RTCHitN_geomID(args->hit, args->N, i), RTCHitN_primID(args->hit, args->N, i), dir))
            args->valid[i] = 0;
    }
}

RTCRayHit ray_hit(const Ray& ray) {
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
    return rh;
}

Hit to_hit(const RTCRayHit& rh) {
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.t = rh.ray.tfar;
    hit.mesh = rh.hit.geomID;
    hit.triangle = rh.hit.primID;
    hit.uv = {rh.hit.u, rh.hit.v};
    return hit;
}

} // namespace

struct EmbreeScene::Impl {
    DeviceState state;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::unique_ptr<const HitFilter> filter;
    std::vector<FilterData> filters; // one per mesh, referenced by Embree as user data
};

void enable_flush_to_zero() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

EmbreeScene::EmbreeScene(const std::vector<TriangleMesh>& meshes, std::unique_ptr<const HitFilter> filter)
    : m_impl(std::make_unique<Impl>()) {
    m_impl->filters.resize(meshes.size());
    m_impl->filter = std::move(filter);
    m_impl->device = rtcNewDevice("verbose=0");
    if (!m_impl->device) throw Error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(m_impl->device, on_error, &m_impl->state);
    rtcSetDeviceMemoryMonitorFunction(m_impl->device, on_memory, &m_impl->state);
    m_impl->scene = rtcNewScene(m_impl->device);
    rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);

    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const TriangleMesh& mesh = meshes[i];
        RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // positions carries one spare element: Embree reads 16 bytes past the last vertex.
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   mesh.positions.data(), 0, sizeof(glm::vec3), mesh.vertex_count());
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   mesh.indices.data(), 0, 3 * sizeof(std::uint32_t),
                                   mesh.triangle_count());
        if (m_impl->filter && m_impl->filter->has_holes(std::uint32_t(i))) {
            m_impl->filters[i] = {m_impl->filter.get(), std::uint32_t(i)};
            rtcSetGeometryUserData(geom, &m_impl->filters[i]);
            rtcSetGeometryIntersectFilterFunction(geom, alpha_filter);
            rtcSetGeometryOccludedFilterFunction(geom, alpha_filter);
        }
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
    RTCRayHit rh = ray_hit(ray);
    rtcIntersect1(m_impl->scene, &context, &rh);
    return to_hit(rh);
}

Hit EmbreeScene::intersect_camera(const Ray& ray) const {
    if (!m_impl->filter) return intersect(ray);
    CameraContext context;
    rtcInitIntersectContext(&context.base);
    context.base.filter = camera_filter;
    context.filter = m_impl->filter.get();
    RTCRayHit rh = ray_hit(ray);
    rtcIntersect1(m_impl->scene, &context.base, &rh);
    return to_hit(rh);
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
