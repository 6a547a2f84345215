#pragma once
// Counters, gauges and latency histograms, written out in the Prometheus text
// exposition format. Counters are lock-free; each component bumps the ones it
// owns (the cache its hits, the builder photons traced, ...).
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pmd {

class Counter {
public:
    void inc(std::uint64_t n = 1) { m_value.fetch_add(n, std::memory_order_relaxed); }
    std::uint64_t value() const { return m_value.load(std::memory_order_relaxed); }

private:
    std::atomic<std::uint64_t> m_value{0};
};

// Cumulative histogram with fixed bucket bounds in seconds.
class Histogram {
public:
    static constexpr std::array<double, 15> kBounds{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25,
                                                    0.5,   1.0,    2.5,   5.0,  10.0,  30.0, 60.0};
    void observe(double seconds);
    // Prometheus lines for `name{labels,le=...}`, _sum and _count.
    void write(std::string& out, const std::string& name, const std::string& labels) const;

private:
    std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> m_buckets{};
    std::atomic<std::uint64_t> m_count{0};
    std::atomic<std::uint64_t> m_sum_us{0}; // microseconds, to stay lock-free
};

class Metrics {
public:
    Counter cache_hits, cache_misses, cache_evictions;
    Counter builds_started, builds_finished, builds_failed, builds_cancelled;
    Counter photons_traced, kdtrees_built;
    Counter frames_rendered, renders_rejected, renders_cancelled;
    Counter scenes_uploaded;
    // Progressive frames: streams (progressive=1) and converged frames
    // started, passes rendered, and those ended because the client left.
    Counter progressive_streams, progressive_converged, progressive_passes, progressive_abandoned;

    // Sampled when /metrics is read (cache bytes, queue depth, ...).
    void add_gauge(std::string name, std::string help, std::function<double()> read);
    // One histogram per endpoint label; endpoints are usually registered up front.
    void observe_request(const std::string& endpoint, int status, double seconds);

    std::string prometheus_text() const;

private:
    struct Gauge {
        std::string name, help;
        std::function<double()> read;
    };
    struct Endpoint {
        Histogram latency;
        std::map<int, std::uint64_t> statuses; // guarded by m_mutex
    };
    mutable std::mutex m_mutex;
    std::vector<Gauge> m_gauges;
    std::map<std::string, std::unique_ptr<Endpoint>> m_endpoints;
};

} // namespace pmd
