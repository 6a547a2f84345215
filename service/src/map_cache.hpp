#pragma once
// The built state of scenes (Scene + PhotonMaps) keyed by scene id, under an
// LRU byte budget counting the real bytes held (Scene::bytes: geometry + BVH;
// PhotonMaps::bytes: photons, irradiance, kd-trees).
//
// Contract:
//  - exactly one build per id at a time, however many requests race for it:
//    the first lookup creates the entry and queues its build, later ones share
//    its future;
//  - entries hand out shared_ptr<const SceneAssets>, so evicting or deleting a
//    scene never breaks a render that already holds it;
//  - only ready entries are evicted, least recently used first, never the one
//    just built (a single scene larger than the budget stays until the next);
//  - builds run on the cache's own build threads and are cancelled through a
//    pm::CancelToken on erase and shutdown.
#include "metrics.hpp"

#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace pmd {

// What a build produced, kept (small) after the maps are evicted.
struct BuildRecord {
    pm::PhotonMapStats stats;    // counts, reasons, phase timings, warnings
    pm::PhaseTimings timings;    // scene load + photon phases + total
    std::size_t scene_bytes = 0;
    std::size_t map_bytes = 0;
    double seconds = 0.0;        // the build, wall (load included)
    std::size_t peak_bytes = 0;  // resident bytes the build added at its peak (sampled at progress)
    std::vector<std::string> layers; // the layers frames from these maps have (pm::planned_layers)
};

struct SceneAssets {
    std::shared_ptr<const pm::Scene> scene;
    std::shared_ptr<const pm::PhotonMaps> maps;
    BuildRecord record;
    // Frames started on these maps: the first fills the record caches it
    // reads (a cold frame, predicted and calibrated as such).
    mutable std::atomic<std::uint64_t> frames_started{0};
    std::size_t bytes() const { return record.scene_bytes + record.map_bytes; }
};
using AssetsPtr = std::shared_ptr<const SceneAssets>;

enum class BuildStatus { queued, building, ready, failed };
const char* to_string(BuildStatus s);

// Progress and cancellation of one build, handed to the build function.
class BuildContext {
public:
    virtual ~BuildContext() = default;
    virtual const pm::CancelToken& cancel_token() const = 0;
    // `overall` in [0, 1] across all phases; kept monotonic by the cache.
    virtual void report(std::string_view phase, double overall) = 0;
    // Predicted peak bytes of all the builds running now, this one included:
    // what the process may grow by while they run.
    virtual std::size_t running_peak_bytes() const { return 0; }
};

// Loads (unless `preloaded` is given) and builds one scene. May throw; a
// pm::Cancelled means the token was set.
using BuildFunction =
    std::function<AssetsPtr(const std::string& id, std::shared_ptr<const pm::Scene> preloaded, BuildContext& ctx)>;

// A build still in progress when the wait ran out.
class NotReady : public std::runtime_error {
public:
    NotReady(BuildStatus status, double progress)
        : std::runtime_error("the photon maps are still being built"), status(status), progress(progress) {}
    BuildStatus status;
    double progress;
};

// Why a build failed: what a caller branches on (the message is for people).
enum class BuildError { none, invalid_scene, cancelled, out_of_memory, over_budget, internal };
const char* to_string(BuildError e); // the API's error code: "invalid_scene", "cancelled", ...

// A build the cost model refused to start (its predicted peak above the
// memory free) or stopped (it overran its prediction by more than the
// model's bound): BuildError::over_budget, with the figures in the message.
class BuildOverBudget : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The build failed or was cancelled.
class BuildFailed : public std::runtime_error {
public:
    BuildFailed(BuildError code, const std::string& message) : std::runtime_error(message), code(code) {}
    BuildError code;
};

struct CacheEntryInfo {
    BuildStatus status = BuildStatus::queued;
    double progress = 0.0;
    std::string phase;
    BuildError error_code = BuildError::none; // when failed
    std::string error_message;
    bool cached = false;                   // assets held in memory now
};

class MapCache {
public:
    // A build's predicted cost (the cost model) and who asked for it: the
    // pending builds are taken by start-time fair queuing over tenants on
    // predicted seconds, and a build starts only when its predicted peak fits
    // in the memory free beside the builds running.
    struct Ticket {
        std::string tenant;
        double seconds = 1.0;
        std::size_t peak_bytes = 0;
    };
    using Predict = std::function<Ticket(const std::string& id)>;

    struct Options {
        std::size_t budget_bytes = std::size_t(2) << 30;
        int build_threads = 1;
        // One more build thread takes only builds predicted under this many
        // seconds, so a small scene never waits behind long builds (0, or no
        // `predict`: none).
        double express_seconds = 2.0;
        Predict predict;                            // unset: every build costs 1 s and no memory
        std::function<std::size_t()> free_memory;   // unset: MemAvailable
    };

    MapCache(Options options, BuildFunction build, Metrics& metrics);
    ~MapCache(); // shutdown()
    MapCache(const MapCache&) = delete;
    MapCache& operator=(const MapCache&) = delete;

    // Queues a build unless the id is queued, building or ready (a failed
    // build is retried). Never waits. `preloaded` spares the build a reload.
    // `tenant` is the one charged with the build when it is created here.
    void ensure(const std::string& id, std::shared_ptr<const pm::Scene> preloaded = {},
                const std::string& tenant = {});

    struct Acquired {
        AssetsPtr assets;
        bool hit = false;      // ready when asked: no build started or waited for
        double waited_s = 0.0; // time spent waiting for a build
    };
    // For a frame: the built assets, starting a build when none exists and
    // waiting up to `wait` for one in progress. Counts a cache hit or miss.
    // Throws NotReady after the wait, BuildFailed when the build failed.
    Acquired acquire(const std::string& id, std::chrono::milliseconds wait, const std::string& tenant = {});

    // Status of the id's entry; nullopt when nothing is held or building.
    std::optional<CacheEntryInfo> info(const std::string& id) const;
    // The last successful build's record, kept after eviction.
    std::optional<BuildRecord> record(const std::string& id) const;

    // Drops the entry and cancels its build (DELETE of the scene).
    void erase(const std::string& id);
    // Cancels every build and joins the build threads. Idempotent.
    void shutdown();

    std::size_t bytes() const;
    std::size_t budget() const { return m_options.budget_bytes; }
    std::size_t entries() const;
    std::size_t builds_in_progress() const;
    // Predicted seconds of the builds queued and running.
    double queued_work_seconds() const;

private:
    struct Entry;
    using EntryPtr = std::shared_ptr<Entry>;

    EntryPtr create_locked(const std::string& id, std::shared_ptr<const pm::Scene> preloaded,
                           const std::string& tenant);
    // nullptr: none fits in memory yet (or, for the express thread, none is small).
    EntryPtr next_pending_locked(bool express);
    void touch_locked(Entry& e);
    void remove_locked(const std::string& id);
    std::size_t evict_locked(const Entry* keep); // entries evicted
    void build_loop(bool express);
    void run_build(const EntryPtr& e);

    Options m_options;
    BuildFunction m_build;
    Metrics& m_metrics;

    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::map<std::string, EntryPtr> m_entries;
    std::list<std::string> m_lru;            // front = least recently used
    std::deque<EntryPtr> m_pending;          // builds waiting for a build thread
    std::map<std::string, double> m_tenant_finish; // fair queuing: virtual end of each tenant's last build
    double m_virtual = 0.0;
    std::size_t m_running_peak = 0;          // predicted peaks of the builds running
    std::atomic<std::size_t> m_running_peak_now{0}; // the same, for builds' guards to read
    std::map<std::string, BuildRecord> m_records;
    std::size_t m_bytes = 0;                 // ready entries only
    std::size_t m_building = 0;
    bool m_stopping = false;
    std::vector<std::thread> m_threads;
};

} // namespace pmd
