#include "render_queue.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

namespace pmd {

RenderQueue::RenderQueue(int workers, std::size_t max_waiting) : m_max_waiting(max_waiting) {
    const int n = workers < 1 ? 1 : workers;
    for (int i = 0; i < n; ++i) m_workers.emplace_back([this] { worker_loop(); });
}

RenderQueue::~RenderQueue() { shutdown(); }

int RenderQueue::retry_after_locked(const std::string& tenant) const {
    // The tenant's own jobs ahead and the running ones drain through the
    // workers first (the others are the other tenants' fair share).
    double ahead = m_running_cost;
    for (const auto& [tag, t] : m_waiting)
        if (t.job.tenant == tenant) ahead += std::max(t.job.cost, m_mean_job_s);
    const double s = ahead / double(m_workers.size());
    return int(std::clamp(std::ceil(s), 1.0, 60.0));
}

void RenderQueue::enqueue_locked(Job job, bool resumed) {
    const double cost = std::max(1e-6, job.cost);
    double& finish = m_tenant_finish[job.tenant];
    const double start = std::max(m_virtual, finish);
    finish = start + cost;
    if (!resumed) ++m_tenant_waiting[job.tenant];
    m_waiting.emplace(Tag{start, m_arrivals++}, Tagged{std::move(job), resumed});
    m_cv.notify_one();
}

void RenderQueue::submit(Job job) {
    std::lock_guard lock(m_mutex);
    if (m_stopping) throw QueueStopped();
    // A free worker takes the job at once: it does not count as waiting.
    const std::size_t idle = m_workers.size() - std::min(m_workers.size(), m_running.size());
    const std::size_t mine = m_tenant_waiting[job.tenant];
    if (mine >= m_max_waiting + idle) throw QueueFull(retry_after_locked(job.tenant));
    enqueue_locked(std::move(job), false);
}

void RenderQueue::worker_loop() {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(m_mutex);
            m_cv.wait(lock, [&] { return m_stopping || !m_waiting.empty(); });
            if (m_stopping) return;
            auto first = m_waiting.begin();
            m_virtual = std::max(m_virtual, first->first.first);
            if (!first->second.resumed) {
                auto it = m_tenant_waiting.find(first->second.job.tenant);
                if (it != m_tenant_waiting.end() && --it->second == 0) m_tenant_waiting.erase(it);
            }
            job = std::move(first->second.job);
            m_waiting.erase(first);
            m_running.insert(job.cancel);
            m_running_cost += job.cost;
        }
        const auto t0 = std::chrono::steady_clock::now();
        double next = -1.0, remaining = 0.0;
        try {
            // The job reports its result and errors through its own promise.
            if (job.slice) std::tie(next, remaining) = job.slice();
            else if (job.run) job.run();
        } catch (...) {
            next = -1.0;
        }
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard lock(m_mutex);
        m_running.erase(job.cancel);
        m_running_cost = std::max(0.0, m_running_cost - job.cost);
        m_mean_job_s = 0.8 * m_mean_job_s + 0.2 * s;
        if (next >= 0.0 && !m_stopping) {
            job.cost = next;
            job.remaining = remaining;
            enqueue_locked(std::move(job), true);
        }
        // A sliced job dropped here (stopping) breaks its promise when destroyed.
    }
}

void RenderQueue::shutdown() {
    std::map<Tag, Tagged> dropped;
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping && m_workers.empty()) return;
        m_stopping = true;
        for (const auto& token : m_running) token->cancel();
        dropped.swap(m_waiting);
        m_tenant_waiting.clear();
    }
    m_cv.notify_all();
    dropped.clear(); // outside the lock: breaks the promises of jobs never run
    for (std::thread& t : m_workers)
        if (t.joinable()) t.join();
    m_workers.clear();
}

std::size_t RenderQueue::waiting() const {
    std::lock_guard lock(m_mutex);
    std::size_t n = 0;
    for (const auto& [tag, t] : m_waiting)
        if (!t.resumed) ++n;
    return n;
}

std::size_t RenderQueue::running() const {
    std::lock_guard lock(m_mutex);
    return m_running.size();
}

double RenderQueue::queued_work_seconds() const {
    std::lock_guard lock(m_mutex);
    double s = m_running_cost;
    for (const auto& [tag, t] : m_waiting) s += std::max(t.job.cost, t.job.remaining);
    return s;
}

} // namespace pmd
