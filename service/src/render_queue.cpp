#include "render_queue.hpp"

#include <algorithm>
#include <cmath>

namespace pmd {

RenderQueue::RenderQueue(int workers, std::size_t max_waiting) : m_max_waiting(max_waiting) {
    const int n = workers < 1 ? 1 : workers;
    for (int i = 0; i < n; ++i) m_workers.emplace_back([this] { worker_loop(); });
}

RenderQueue::~RenderQueue() { shutdown(); }

int RenderQueue::retry_after_locked() const {
    // Time for the jobs ahead to drain through the workers, in whole seconds.
    const double s = m_mean_job_s * double(m_waiting.size() + m_running.size()) / double(m_workers.size());
    return int(std::clamp(std::ceil(s), 1.0, 60.0));
}

void RenderQueue::submit(Job job) {
    std::lock_guard lock(m_mutex);
    if (m_stopping) throw QueueStopped();
    // A free worker takes the job at once: it does not count as waiting.
    const std::size_t idle = m_workers.size() - std::min(m_workers.size(), m_running.size());
    if (m_waiting.size() >= m_max_waiting + idle) throw QueueFull(retry_after_locked());
    m_waiting.push_back(std::move(job));
    m_cv.notify_one();
}

void RenderQueue::worker_loop() {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(m_mutex);
            m_cv.wait(lock, [&] { return m_stopping || !m_waiting.empty(); });
            if (m_stopping) return;
            job = std::move(m_waiting.front());
            m_waiting.pop_front();
            m_running.insert(job.cancel);
        }
        const auto t0 = std::chrono::steady_clock::now();
        try {
            job.run(); // the job reports its result and errors through its own promise
        } catch (...) {
        }
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard lock(m_mutex);
        m_running.erase(job.cancel);
        m_mean_job_s = 0.8 * m_mean_job_s + 0.2 * s;
    }
}

void RenderQueue::shutdown() {
    std::deque<Job> dropped;
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping && m_workers.empty()) return;
        m_stopping = true;
        for (const auto& token : m_running) token->cancel();
        dropped.swap(m_waiting);
    }
    m_cv.notify_all();
    dropped.clear(); // outside the lock: breaks the promises of jobs never run
    for (std::thread& t : m_workers)
        if (t.joinable()) t.join();
    m_workers.clear();
}

std::size_t RenderQueue::waiting() const {
    std::lock_guard lock(m_mutex);
    return m_waiting.size();
}

std::size_t RenderQueue::running() const {
    std::lock_guard lock(m_mutex);
    return m_running.size();
}

} // namespace pmd
