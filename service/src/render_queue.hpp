#pragma once
// A bounded queue of render jobs in front of a fixed set of render workers.
// Admission is decided at submit: when `max_waiting` jobs already wait, the
// job is refused (QueueFull -> 429 with Retry-After) instead of piling up.
// Each job carries a cancel token that shutdown() sets; jobs dropped before
// they ran are destroyed unrun, which breaks their promises.
#include <photonmap/progress.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace pmd {

class QueueFull : public std::runtime_error {
public:
    explicit QueueFull(int retry_after_s)
        : std::runtime_error("the render queue is full"), retry_after_s(retry_after_s) {}
    int retry_after_s;
};

class QueueStopped : public std::runtime_error {
public:
    QueueStopped() : std::runtime_error("the server is shutting down") {}
};

class RenderQueue {
public:
    struct Job {
        std::function<void()> run;
        std::shared_ptr<pm::CancelToken> cancel;
    };

    RenderQueue(int workers, std::size_t max_waiting);
    ~RenderQueue(); // shutdown()
    RenderQueue(const RenderQueue&) = delete;
    RenderQueue& operator=(const RenderQueue&) = delete;

    // Throws QueueFull, or QueueStopped after shutdown.
    void submit(Job job);
    // Cancels running jobs, drops waiting ones and joins the workers.
    void shutdown();

    std::size_t waiting() const;
    std::size_t running() const;
    std::size_t capacity() const { return m_max_waiting; }

private:
    void worker_loop();
    int retry_after_locked() const;

    const std::size_t m_max_waiting;
    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<Job> m_waiting;
    std::set<std::shared_ptr<pm::CancelToken>> m_running;
    double m_mean_job_s = 1.0; // moving average, for Retry-After
    bool m_stopping = false;
    std::vector<std::thread> m_workers;
};

} // namespace pmd
