#pragma once
// Where uploads are loaded (validation, geometry, BVH, effects analysis of
// the document the precheck parsed on the HTTP thread, gltf_precheck.hpp):
// on the loader's own thread, one load at a time, and once per scene id
// however many identical POSTs race (loading inside each HTTP handler would
// load eight racing copies eight times). With one thread the
// memory of loading is that of one upload (beside the bodies and parsed
// documents of the uploads waiting), which --max-triangles and
// --max-body-bytes bound; a caller whose id is already loading waits for
// that load instead of starting its own. Callers block until their load is
// done (an HTTP thread waits, but the connection pool has room for that and
// loads are admitted only while fewer than `max_pending` wait).
#include <photonmap/scene.hpp>

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace pmd {

class LoaderBusy : public std::runtime_error {
public:
    LoaderBusy() : std::runtime_error("too many uploads are waiting to be loaded") {}
};

class SceneLoader {
public:
    using LoadFunction = std::function<std::shared_ptr<const pm::Scene>()>;

    SceneLoader(int threads, std::size_t max_pending);
    ~SceneLoader(); // shutdown()
    SceneLoader(const SceneLoader&) = delete;
    SceneLoader& operator=(const SceneLoader&) = delete;

    // Runs `load` on a loader thread, or joins the load of `id` already in
    // flight (*joined = true); returns its scene or rethrows its exception.
    // Throws LoaderBusy when max_pending loads are waiting already.
    std::shared_ptr<const pm::Scene> load(const std::string& id, LoadFunction load, bool* joined = nullptr);
    void shutdown();
    std::size_t loads() const { return m_loads; } // loads run, for tests and metrics

private:
    struct Job {
        std::string id;
        LoadFunction load;
        std::promise<std::shared_ptr<const pm::Scene>> promise;
    };
    void worker();

    const std::size_t m_max_pending;
    std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<std::shared_ptr<Job>> m_queue;
    std::map<std::string, std::shared_future<std::shared_ptr<const pm::Scene>>> m_in_flight;
    bool m_stopping = false;
    std::size_t m_loads = 0;
    std::vector<std::thread> m_threads;
};

} // namespace pmd
