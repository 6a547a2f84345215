#pragma once
// Serialises and throttles progress callbacks from worker threads, and turns
// a set cancel flag into pm::Cancelled at the next check.
#include <photonmap/error.hpp>
#include <photonmap/progress.hpp>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace pm::detail {

class ProgressReporter {
public:
    ProgressReporter(const ProgressCallback& callback, const CancelToken* cancel, std::string phase,
                     std::uint64_t total)
        : m_callback(callback), m_cancel(cancel), m_phase(std::move(phase)), m_total(total ? total : 1) {
        report(0.0);
    }

    // Adds finished work; reports at most every 1/200 of the total.
    void advance(std::uint64_t amount) {
        const std::uint64_t done = m_done.fetch_add(amount) + amount;
        const auto step = std::uint64_t(double(done) / double(m_total) * 200.0);
        std::uint64_t last = m_last_step.load();
        if (step > last && m_last_step.compare_exchange_strong(last, step)) report(double(done) / double(m_total));
    }

    void check_cancel() const {
        if (m_cancel && m_cancel->is_cancelled()) throw Cancelled();
    }

    void finish() { report(1.0); }

private:
    void report(double fraction) {
        if (!m_callback) return;
        std::lock_guard lock(m_mutex);
        m_callback(m_phase, fraction > 1.0 ? 1.0 : fraction);
    }

    const ProgressCallback& m_callback;
    const CancelToken* m_cancel;
    std::string m_phase;
    std::uint64_t m_total;
    std::atomic<std::uint64_t> m_done{0};
    std::atomic<std::uint64_t> m_last_step{0};
    std::mutex m_mutex;
};

} // namespace pm::detail
