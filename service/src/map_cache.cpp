#include "map_cache.hpp"

#include <photonmap/error.hpp>

#include <malloc.h>

namespace pmd {

const char* to_string(BuildStatus s) {
    switch (s) {
    case BuildStatus::queued: return "queued";
    case BuildStatus::building: return "building";
    case BuildStatus::ready: return "ready";
    case BuildStatus::failed: return "failed";
    }
    return "unknown";
}

struct MapCache::Entry final : BuildContext {
    std::string id;
    std::shared_ptr<const pm::Scene> preloaded;
    Ticket ticket;               // predicted cost and tenant
    const std::atomic<std::size_t>* running_peak = nullptr; // the cache's sum over running builds
    double tag = 0.0;            // fair-queuing virtual start
    pm::CancelToken cancel;
    std::promise<AssetsPtr> promise;
    std::shared_future<AssetsPtr> future = promise.get_future().share();

    // Guarded by MapCache::m_mutex.
    BuildStatus status = BuildStatus::queued;
    BuildError error_code = BuildError::none;
    std::string error_message;
    AssetsPtr assets;
    std::size_t bytes = 0;
    std::list<std::string>::iterator lru;

    // Written by the build thread, read by status requests.
    mutable std::mutex progress_mutex;
    double progress = 0.0;
    std::string phase = "queued";

    const pm::CancelToken& cancel_token() const override { return cancel; }
    std::size_t running_peak_bytes() const override { return running_peak ? running_peak->load() : 0; }
    void report(std::string_view p, double overall) override {
        std::lock_guard lock(progress_mutex);
        phase = p;
        if (overall > progress) progress = overall > 1.0 ? 1.0 : overall;
    }
};

namespace {

// Evicted maps are freed (unless a render still holds them), but glibc keeps
// freed memory in its arenas: builds that evict each other under a small
// budget grow RSS while the bytes in use stay at the cache's size (retention,
// not a leak). malloc_trim returns the free pages to the system.
void release_free_memory() { malloc_trim(0); }

// Sorts a failed build's exception into an error code and message.
void describe(std::exception_ptr ep, BuildError& code, std::string& message) {
    try {
        std::rethrow_exception(ep);
    } catch (const BuildOverBudget& e) {
        code = BuildError::over_budget;
        message = e.what();
    } catch (const pm::Cancelled&) {
        code = BuildError::cancelled;
        message = "the build was cancelled";
    } catch (const pm::SceneError& e) {
        code = BuildError::invalid_scene;
        message = e.what();
    } catch (const pm::SettingsError& e) {
        code = BuildError::invalid_scene;
        message = e.what();
    } catch (const std::bad_alloc&) {
        code = BuildError::out_of_memory;
        message = "out of memory while building the photon maps";
    } catch (const std::exception& e) {
        code = BuildError::internal;
        message = e.what();
    } catch (...) {
        code = BuildError::internal;
        message = "unknown error while building the photon maps";
    }
}

} // namespace

const char* to_string(BuildError e) {
    switch (e) {
    case BuildError::none: return "none";
    case BuildError::invalid_scene: return "invalid_scene";
    case BuildError::cancelled: return "cancelled";
    case BuildError::out_of_memory: return "out_of_memory";
    case BuildError::over_budget: return "over_budget";
    case BuildError::internal: return "internal";
    }
    return "internal";
}

MapCache::MapCache(Options options, BuildFunction build, Metrics& metrics)
    : m_options(options), m_build(std::move(build)), m_metrics(metrics) {
    const int n = options.build_threads < 1 ? 1 : options.build_threads;
    for (int i = 0; i < n; ++i) m_threads.emplace_back([this] { build_loop(false); });
    if (options.express_seconds > 0.0 && options.predict) m_threads.emplace_back([this] { build_loop(true); });
}

MapCache::~MapCache() { shutdown(); }

MapCache::EntryPtr MapCache::create_locked(const std::string& id, std::shared_ptr<const pm::Scene> preloaded,
                                           const std::string& tenant) {
    auto e = std::make_shared<Entry>();
    e->id = id;
    e->preloaded = std::move(preloaded);
    if (m_options.predict) e->ticket = m_options.predict(id);
    e->ticket.tenant = tenant;
    e->running_peak = &m_running_peak_now;
    double& finish = m_tenant_finish[tenant];
    e->tag = std::max(m_virtual, finish);
    finish = e->tag + std::max(1e-3, e->ticket.seconds);
    e->lru = m_lru.insert(m_lru.end(), id);
    m_entries[id] = e;
    m_pending.push_back(e);
    m_cv.notify_all(); // the express thread may not take it: wake them all
    return e;
}

void MapCache::touch_locked(Entry& e) { m_lru.splice(m_lru.end(), m_lru, e.lru); }

void MapCache::remove_locked(const std::string& id) {
    const auto it = m_entries.find(id);
    if (it == m_entries.end()) return;
    Entry& e = *it->second;
    if (e.status == BuildStatus::ready) m_bytes -= e.bytes;
    m_lru.erase(e.lru);
    m_entries.erase(it);
}

std::size_t MapCache::evict_locked(const Entry* keep) {
    std::size_t evicted = 0;
    for (auto it = m_lru.begin(); m_bytes > m_options.budget_bytes && it != m_lru.end();) {
        const Entry& e = *m_entries.at(*it);
        if (&e == keep || e.status != BuildStatus::ready) {
            ++it;
            continue;
        }
        const std::string id = *it++; // remove_locked erases the node `it` pointed at
        remove_locked(id);
        m_metrics.cache_evictions.inc();
        ++evicted;
    }
    return evicted;
}

void MapCache::ensure(const std::string& id, std::shared_ptr<const pm::Scene> preloaded, const std::string& tenant) {
    std::lock_guard lock(m_mutex);
    if (m_stopping) return;
    const auto it = m_entries.find(id);
    if (it != m_entries.end()) {
        if (it->second->status != BuildStatus::failed) {
            touch_locked(*it->second);
            return;
        }
        remove_locked(id); // retry a failed build
    }
    create_locked(id, std::move(preloaded), tenant);
}

MapCache::Acquired MapCache::acquire(const std::string& id, std::chrono::milliseconds wait, const std::string& tenant) {
    EntryPtr e;
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping) throw BuildFailed(BuildError::cancelled, "the server is shutting down");
        const auto it = m_entries.find(id);
        if (it != m_entries.end() && it->second->status == BuildStatus::ready) {
            touch_locked(*it->second);
            m_metrics.cache_hits.inc();
            return {it->second->assets, true, 0.0};
        }
        m_metrics.cache_misses.inc();
        if (it == m_entries.end()) e = create_locked(id, nullptr, tenant);
        else {
            e = it->second;
            touch_locked(*e);
            if (e->status == BuildStatus::failed) throw BuildFailed(e->error_code, e->error_message);
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (e->future.wait_for(wait) != std::future_status::ready) {
        std::lock_guard lock(m_mutex);
        std::lock_guard progress_lock(e->progress_mutex);
        throw NotReady(e->status, e->progress);
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    try {
        return {e->future.get(), false, waited};
    } catch (...) {
        BuildError code = BuildError::internal;
        std::string message;
        describe(std::current_exception(), code, message);
        throw BuildFailed(code, message);
    }
}

std::optional<CacheEntryInfo> MapCache::info(const std::string& id) const {
    std::lock_guard lock(m_mutex);
    const auto it = m_entries.find(id);
    if (it == m_entries.end()) return std::nullopt;
    const Entry& e = *it->second;
    CacheEntryInfo i;
    i.status = e.status;
    i.error_code = e.error_code;
    i.error_message = e.error_message;
    i.cached = e.status == BuildStatus::ready;
    std::lock_guard progress_lock(e.progress_mutex);
    i.progress = e.status == BuildStatus::ready ? 1.0 : e.progress;
    i.phase = e.status == BuildStatus::ready ? "" : e.phase;
    return i;
}

std::optional<BuildRecord> MapCache::record(const std::string& id) const {
    std::lock_guard lock(m_mutex);
    const auto it = m_records.find(id);
    if (it == m_records.end()) return std::nullopt;
    return it->second;
}

void MapCache::erase(const std::string& id) {
    std::lock_guard lock(m_mutex);
    const auto it = m_entries.find(id);
    if (it != m_entries.end()) it->second->cancel.cancel();
    remove_locked(id);
    m_records.erase(id);
}

void MapCache::shutdown() {
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping && m_threads.empty()) return;
        m_stopping = true;
        for (auto& [id, e] : m_entries) e->cancel.cancel();
        for (auto& e : m_pending) e->cancel.cancel();
    }
    m_cv.notify_all();
    for (std::thread& t : m_threads)
        if (t.joinable()) t.join();
    m_threads.clear();
}

std::size_t MapCache::bytes() const {
    std::lock_guard lock(m_mutex);
    return m_bytes;
}

std::size_t MapCache::entries() const {
    std::lock_guard lock(m_mutex);
    return m_entries.size();
}

MapCache::EntryPtr MapCache::next_pending_locked(bool express) {
    // The smallest virtual start first; among builds that do not fit, wait
    // while others run (they free memory), and start the first anyway when
    // none runs: its own guard then refuses it with the figures.
    auto best = m_pending.end();
    const std::size_t free = m_options.free_memory ? m_options.free_memory() : 0;
    const std::size_t room = free > m_running_peak ? free - m_running_peak : 0;
    for (auto it = m_pending.begin(); it != m_pending.end(); ++it) {
        if (express && (*it)->ticket.seconds > m_options.express_seconds) continue;
        const bool fits = free == 0 || (*it)->ticket.peak_bytes <= room || (*it)->cancel.is_cancelled();
        if (!fits && m_building > 0) continue;
        if (best == m_pending.end() || (*it)->tag < (*best)->tag) best = it;
    }
    if (best == m_pending.end()) return nullptr;
    EntryPtr e = std::move(*best);
    m_pending.erase(best);
    m_virtual = std::max(m_virtual, e->tag);
    return e;
}

double MapCache::queued_work_seconds() const {
    std::lock_guard lock(m_mutex);
    double s = 0.0;
    for (const auto& e : m_pending) s += e->ticket.seconds;
    for (const auto& [id, e] : m_entries)
        if (e->status == BuildStatus::building) {
            std::lock_guard progress_lock(e->progress_mutex);
            s += e->ticket.seconds * (1.0 - e->progress);
        }
    return s;
}

std::size_t MapCache::builds_in_progress() const {
    std::lock_guard lock(m_mutex);
    return m_building;
}

void MapCache::build_loop(bool express) {
    for (;;) {
        EntryPtr e;
        {
            std::unique_lock lock(m_mutex);
            for (;;) {
                m_cv.wait(lock, [&] { return m_stopping || !m_pending.empty(); });
                if (m_pending.empty()) return; // stopping and drained
                // The express thread waits for a small build, the others take any.
                if (express && m_stopping) return;
                e = next_pending_locked(express);
                if (e) break;
                // Nothing fits in memory beside the builds running: look again
                // when one ends (notified) or memory frees.
                m_cv.wait_for(lock, std::chrono::milliseconds(200));
            }
            if (e->cancel.is_cancelled()) {
                e->status = BuildStatus::failed;
                e->error_code = BuildError::cancelled;
                e->error_message = "the build was cancelled";
                lock.unlock();
                e->promise.set_exception(std::make_exception_ptr(pm::Cancelled()));
                continue;
            }
            e->status = BuildStatus::building;
            ++m_building;
            m_running_peak += e->ticket.peak_bytes;
            m_running_peak_now = m_running_peak;
        }
        run_build(e);
    }
}

void MapCache::run_build(const EntryPtr& e) {
    m_metrics.builds_started.inc();
    AssetsPtr assets;
    std::exception_ptr error;
    try {
        assets = m_build(e->id, std::move(e->preloaded), *e);
        if (!assets) throw std::runtime_error("the build produced nothing");
    } catch (...) {
        error = std::current_exception();
    }

    std::unique_lock lock(m_mutex);
    --m_building;
    m_running_peak -= std::min(m_running_peak, e->ticket.peak_bytes);
    m_running_peak_now = m_running_peak;
    m_cv.notify_all(); // a build waiting for memory may fit now
    std::size_t evicted = 0;
    const auto it = m_entries.find(e->id);
    const bool current = it != m_entries.end() && it->second == e; // not erased meanwhile
    if (!error) {
        e->assets = assets;
        e->bytes = assets->bytes();
        e->status = BuildStatus::ready;
        if (current) {
            m_bytes += e->bytes;
            m_records[e->id] = assets->record;
            evicted = evict_locked(e.get());
        }
        lock.unlock();
        m_metrics.builds_finished.inc();
        e->promise.set_value(std::move(assets));
        if (evicted > 0) release_free_memory();
        return;
    }
    describe(error, e->error_code, e->error_message);
    e->status = BuildStatus::failed;
    const bool cancelled = e->error_code == BuildError::cancelled;
    // A cancelled build leaves no entry behind: the next use starts afresh.
    if (cancelled && current) remove_locked(e->id);
    lock.unlock();
    (cancelled ? m_metrics.builds_cancelled : m_metrics.builds_failed).inc();
    e->promise.set_exception(error);
    release_free_memory(); // what the failed build allocated
}

} // namespace pmd
