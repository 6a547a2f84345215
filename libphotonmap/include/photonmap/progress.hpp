#pragma once
// Progress reporting and cooperative cancellation for long-running work.
#include <atomic>
#include <functional>
#include <string_view>

namespace pm {

// Called with a phase name and the fraction done in [0, 1]. May be called from
// worker threads, but never concurrently for one phase (calls are serialised).
using ProgressCallback = std::function<void(std::string_view phase, double fraction)>;

// Shared flag that long loops poll; once set, the work throws pm::Cancelled.
struct CancelToken {
    std::atomic<bool> requested{false};
    void cancel() { requested.store(true, std::memory_order_relaxed); }
    bool is_cancelled() const { return requested.load(std::memory_order_relaxed); }
};

} // namespace pm
