#pragma once
// Which tenant sees which scene, and what each may use. Scenes are
// stored once per id (the content hash of the bytes and photon settings), so
// two tenants uploading the same bytes share one copy and its photon maps;
// each tenant that uploaded it is listed in the scene's "owners" attachment
// and sees it, and a DELETE removes only the caller's ownership (the files go
// with the last owner). Without --auth-tokens the tenant is "" and owns
// everything: the server behaves as before. A scene with no owners file
// (stored before tokens were turned on) is visible to no tenant.
//
// What a tenant sees of a shared scene is its own: the owners file keeps, per
// tenant, the name it gave, when it uploaded, and when the build it was shown
// finishes. A tenant that uploads bytes another tenant already holds is shown
// a build of its own (queued, then in progress for as long as the real build
// took) before the shared maps appear ready, so nothing it sees tells that
// somebody else holds the scene. Camera paths are kept per tenant.
//
// Quotas per tenant, each answered 429 with Retry-After: scenes and stored
// bytes (counting every scene the tenant owns, shared ones included), builds
// queued or running for its scenes, camera paths and their bytes, and frames
// per second (a token bucket). Each quota is checked and reserved in one
// atomic step (Reservation), so simultaneous requests cannot pass it together.
#include "map_cache.hpp"
#include "scene_store.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace pmd {

struct TenantQuotas {
    std::size_t scenes = 1000;                    // --quota-scenes
    std::size_t bytes = std::size_t(4) << 30;     // --quota-bytes (uploads as stored)
    std::size_t builds = 8;                       // --quota-builds (queued or building)
    std::size_t paths = 256;                      // --quota-paths (camera paths stored)
    std::size_t path_bytes = std::size_t(64) << 20; // --quota-path-bytes (camera paths as stored)
    double frames_per_second = 0.0;               // --quota-frames-per-second (0: unlimited)
    double work_seconds_per_minute = 0.0;         // --quota-work-seconds: predicted seconds a minute (0: unlimited)
};

struct TenantUsage {
    std::size_t scenes = 0, bytes = 0, builds = 0, paths = 0, path_bytes = 0;
};

// One tenant's own view of a scene it owns.
struct OwnerRecord {
    std::string tenant;
    std::string name;              // the name this tenant gave
    std::string created;           // when this tenant uploaded (ISO 8601 UTC)
    std::int64_t shown_from_ms = 0;  // the build shown to this tenant: its start (ms since the epoch)
    std::int64_t shown_until_ms = 0; // and its end; 0: the real build's status is shown
};

// Milliseconds since the epoch, now.
std::int64_t now_ms();

class Tenants {
public:
    Tenants(SceneStore& store, const MapCache& cache, TenantQuotas quotas);

    bool owns(const std::string& id, const std::string& tenant);
    // The tenant's record for the scene; nullopt when it does not own it
    // (and always for "", which owns everything and has no records).
    std::optional<OwnerRecord> record(const std::string& id, const std::string& tenant);
    // Adds the tenant's record unless it owns the scene already (its view
    // then stays as it was); true when it was added. Throws StoreUnavailable.
    bool add_owner(const std::string& id, const OwnerRecord& record);
    // The owners file of a scene stored for `record` alone (written with the
    // scene, inside its atomic rename); empty for the tenant "".
    static std::string owners_text(const OwnerRecord& record);
    // Drops the tenant's ownership and its camera paths; true when no owner
    // is left (delete the scene).
    bool remove_owner(const std::string& id, const std::string& tenant);
    // The scenes this tenant sees, with its own name and created time, oldest
    // (by its created time) first.
    std::vector<StoredScene> visible(const std::string& tenant);
    TenantUsage usage(const std::string& tenant);

    // Quota held for a request between its check and the moment its scene,
    // owner, build or path is stored (then usage() counts it): released when
    // destroyed.
    class Reservation {
    public:
        Reservation() = default;
        Reservation(Tenants* owner, std::string tenant, TenantUsage held)
            : m_owner(owner), m_tenant(std::move(tenant)), m_held(held) {}
        Reservation(Reservation&& o) noexcept { *this = std::move(o); }
        Reservation& operator=(Reservation&& o) noexcept;
        ~Reservation() { release(); }
        void release();

    private:
        Tenants* m_owner = nullptr;
        std::string m_tenant;
        TenantUsage m_held;
    };

    // Checks that `tenant` may add a scene of `bytes` (when new_for_tenant)
    // and queue a build (when `builds`), and reserves it; throws ApiError 429.
    Reservation reserve_upload(const std::string& tenant, std::size_t bytes, bool new_for_tenant, bool builds);
    // The same for one camera path of `bytes`.
    Reservation reserve_path(const std::string& tenant, std::size_t bytes);
    // Throws ApiError 429 when the tenant's frame rate is used up.
    void take_frame(const std::string& tenant);
    // Charges `predicted_seconds` of work to the tenant's --quota-work-seconds
    // bucket; throws ApiError 429 with Retry-After when it is spent.
    void take_work(const std::string& tenant, double predicted_seconds);

    const TenantQuotas& quotas() const { return m_quotas; }

    // The attachment name of a tenant's camera path (paths are per tenant).
    static std::string path_attachment(const std::string& path_id, const std::string& tenant);

private:
    struct CachedOwners {
        std::optional<AttachmentVersion> version; // nullopt: no owners file
        std::vector<OwnerRecord> owners;
    };
    // The owners of `id`: one stat of the owners file, parsed again only when
    // it changed (another replica may write it). Called with m_mutex held.
    const std::vector<OwnerRecord>& owners_locked(const std::string& id);
    void write_owners_locked(const std::string& id, const std::vector<OwnerRecord>& owners);
    TenantUsage usage_locked(const std::string& tenant);
    void unreserve(const std::string& tenant, const TenantUsage& held);

    SceneStore& m_store;
    const MapCache& m_cache;
    TenantQuotas m_quotas;
    std::recursive_mutex m_mutex; // owners read-modify-write, the owners cache
    std::map<std::string, CachedOwners> m_owners;
    std::mutex m_quota_mutex;     // check and reserve, one request at a time
    std::map<std::string, TenantUsage> m_pending;
    struct Bucket {
        double tokens = 0.0;
        std::chrono::steady_clock::time_point last;
    };
    std::mutex m_bucket_mutex;
    std::map<std::string, Bucket> m_buckets;
    std::map<std::string, Bucket> m_work; // --quota-work-seconds
};

} // namespace pmd
