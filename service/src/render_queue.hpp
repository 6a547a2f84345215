#pragma once
// Render jobs in front of a fixed set of render workers, shared fairly
// between tenants by predicted cost (start-time fair queuing): each job is
// tagged at arrival with a virtual start, the later of the queue's virtual
// time and the end of its tenant's previous job (start + predicted seconds),
// and the workers take the smallest tag. A tenant with many costly jobs
// queued therefore delays another tenant's next job by about one job, not
// by its whole backlog. A sliced job (a large frame rendered band by band)
// returns to the queue after each slice, tagged again, so that a job is one
// slice, not one frame.
//
// Admission at submit: when `max_waiting` of the tenant's jobs already wait,
// the job is refused (QueueFull -> 429 with Retry-After) instead of piling
// up. Each job carries a cancel token that shutdown() sets; jobs dropped
// before they ran are destroyed unrun, which breaks their promises.
#include <photonmap/progress.hpp>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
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
        std::function<void()> run; // a job run once
        std::shared_ptr<pm::CancelToken> cancel;
        std::string tenant;        // fair shares are per tenant
        double cost = 1.0;         // predicted seconds (of the next slice, for a sliced job)
        // A sliced job instead of `run`: runs one slice and returns the
        // predicted seconds of the next (negative when done) and of all
        // that remains (queued_work_seconds).
        std::function<std::pair<double, double>()> slice;
        double remaining = 0.0;    // predicted seconds of the whole job from here (0: `cost`)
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
    // Predicted seconds of the jobs waiting (their next slices) and running.
    double queued_work_seconds() const;

private:
    struct Tagged {
        Job job;
        bool resumed = false; // a sliced job back for its next slice: not counted as waiting
    };
    using Tag = std::pair<double, std::uint64_t>; // virtual start, arrival order

    void worker_loop();
    void enqueue_locked(Job job, bool resumed);
    int retry_after_locked(const std::string& tenant) const;

    const std::size_t m_max_waiting;
    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::map<Tag, Tagged> m_waiting;
    std::map<std::string, double> m_tenant_finish; // virtual end of each tenant's last tagged job
    std::map<std::string, std::size_t> m_tenant_waiting; // new (not resumed) jobs waiting, per tenant
    double m_virtual = 0.0;     // the virtual start of the last job taken
    std::uint64_t m_arrivals = 0;
    std::set<std::shared_ptr<pm::CancelToken>> m_running;
    double m_running_cost = 0.0;
    double m_mean_job_s = 1.0;  // moving average, for Retry-After
    bool m_stopping = false;
    std::vector<std::thread> m_workers;
};

} // namespace pmd
