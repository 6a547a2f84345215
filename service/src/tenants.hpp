#pragma once
// Which tenant sees which scene, and what each may use. Scenes are
// stored once per id (the content hash of the bytes and photon settings), so
// two tenants uploading the same bytes share one copy; each tenant that
// uploaded it is listed in the scene's "owners" attachment and sees it, and a
// DELETE removes only the caller's ownership (the files go with the last
// owner). Without --auth-tokens the tenant is "" and owns everything: the
// server behaves as before. A scene with no owners file (stored before tokens
// were turned on) is visible to no tenant.
//
// Quotas per tenant, each answered 429 with Retry-After: scenes and stored
// bytes (counting every scene the tenant owns, shared ones included), builds
// queued or running for its scenes, and frames per second (a token bucket).
#include "map_cache.hpp"
#include "scene_store.hpp"

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace pmd {

struct TenantQuotas {
    std::size_t scenes = 1000;                    // --quota-scenes
    std::size_t bytes = std::size_t(4) << 30;     // --quota-bytes (uploads as stored)
    std::size_t builds = 8;                       // --quota-builds (queued or building)
    double frames_per_second = 0.0;               // --quota-frames-per-second (0: unlimited)
    double work_seconds_per_minute = 0.0;         // --quota-work-seconds: predicted seconds a minute (0: unlimited)
};

struct TenantUsage {
    std::size_t scenes = 0, bytes = 0, builds = 0;
};

class Tenants {
public:
    Tenants(SceneStore& store, const MapCache& cache, TenantQuotas quotas);

    bool owns(const std::string& id, const std::string& tenant);
    void add_owner(const std::string& id, const std::string& tenant);
    // Drops the tenant's ownership; true when no owner is left (delete the scene).
    bool remove_owner(const std::string& id, const std::string& tenant);
    // The scenes this tenant sees.
    std::vector<StoredScene> visible(const std::string& tenant);
    TenantUsage usage(const std::string& tenant);

    // Throws ApiError 429 when `tenant` adding a scene of `bytes` (and, when
    // `builds`, queueing its build) would pass a quota.
    void check_upload(const std::string& tenant, std::size_t bytes, bool new_for_tenant, bool builds);
    // Throws ApiError 429 when the tenant's frame rate is used up.
    void take_frame(const std::string& tenant);
    // Charges `predicted_seconds` of work to the tenant's --quota-work-seconds
    // bucket; throws ApiError 429 with Retry-After when it is spent.
    void take_work(const std::string& tenant, double predicted_seconds);

    const TenantQuotas& quotas() const { return m_quotas; }

private:
    std::vector<std::string> owners_locked(const std::string& id);

    SceneStore& m_store;
    const MapCache& m_cache;
    TenantQuotas m_quotas;
    std::mutex m_mutex; // owners read-modify-write
    struct Bucket {
        double tokens = 0.0;
        std::chrono::steady_clock::time_point last;
    };
    std::mutex m_bucket_mutex;
    std::map<std::string, Bucket> m_buckets;
    std::map<std::string, Bucket> m_work; // --quota-work-seconds
};

} // namespace pmd
