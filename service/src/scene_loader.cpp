#include "scene_loader.hpp"

#include <photonmap/error.hpp>

#include <malloc.h>

namespace pmd {

SceneLoader::SceneLoader(int threads, std::size_t max_pending) : m_max_pending(max_pending) {
    for (int i = 0; i < (threads < 1 ? 1 : threads); ++i) m_threads.emplace_back([this] { worker(); });
}

SceneLoader::~SceneLoader() { shutdown(); }

std::shared_ptr<const pm::Scene> SceneLoader::load(const std::string& id, LoadFunction load, bool* joined) {
    std::shared_future<std::shared_ptr<const pm::Scene>> future;
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping) throw pm::Cancelled();
        if (const auto it = m_in_flight.find(id); it != m_in_flight.end()) {
            future = it->second;
            if (joined) *joined = true;
        } else {
            if (m_queue.size() >= m_max_pending) throw LoaderBusy();
            auto job = std::make_shared<Job>();
            job->id = id;
            job->load = std::move(load);
            future = job->promise.get_future().share();
            m_in_flight.emplace(id, future);
            m_queue.push_back(std::move(job));
            if (joined) *joined = false;
        }
    }
    m_cv.notify_one();
    return future.get();
}

void SceneLoader::worker() {
    for (;;) {
        std::shared_ptr<Job> job;
        {
            std::unique_lock lock(m_mutex);
            m_cv.wait(lock, [&] { return m_stopping || !m_queue.empty(); });
            if (m_queue.empty()) return;
            job = std::move(m_queue.front());
            m_queue.pop_front();
        }
        std::shared_ptr<const pm::Scene> scene;
        std::exception_ptr error;
        try {
            scene = job->load();
        } catch (...) {
            error = std::current_exception();
        }
        {
            std::lock_guard lock(m_mutex);
            m_in_flight.erase(job->id);
            ++m_loads;
        }
        if (error) {
            job->promise.set_exception(error);
            malloc_trim(0); // a refused upload's parse leaves nothing held (glibc keeps freed heap otherwise)
        } else {
            job->promise.set_value(std::move(scene));
        }
    }
}

void SceneLoader::shutdown() {
    {
        std::lock_guard lock(m_mutex);
        m_stopping = true;
    }
    m_cv.notify_all();
    for (std::thread& t : m_threads)
        if (t.joinable()) t.join();
    m_threads.clear();
}

} // namespace pmd
