#include "metrics.hpp"

#include <cmath>
#include <cstdio>

namespace pmd {

namespace {

std::string number(double v) {
    char buf[64];
    if (v == std::floor(v) && std::fabs(v) < 9e15) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

void counter(std::string& out, const char* name, const char* help, const Counter& c) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " counter\n";
    out += std::string(name) + " " + std::to_string(c.value()) + "\n";
}

std::string escape_label(const std::string& s) {
    std::string r;
    for (char c : s) {
        if (c == '\\' || c == '"') r += '\\';
        if (c == '\n') { r += "\\n"; continue; }
        r += c;
    }
    return r;
}

} // namespace

void Histogram::observe(double seconds) {
    std::size_t i = 0;
    while (i < kBounds.size() && seconds > kBounds[i]) ++i;
    m_buckets[i].fetch_add(1, std::memory_order_relaxed);
    m_count.fetch_add(1, std::memory_order_relaxed);
    m_sum_us.fetch_add(std::uint64_t(seconds > 0 ? seconds * 1e6 : 0), std::memory_order_relaxed);
}

void Histogram::write(std::string& out, const std::string& name, const std::string& labels) const {
    std::uint64_t cumulative = 0;
    const std::string sep = labels.empty() ? "" : ",";
    for (std::size_t i = 0; i <= kBounds.size(); ++i) {
        cumulative += m_buckets[i].load(std::memory_order_relaxed);
        const std::string le = i < kBounds.size() ? number(kBounds[i]) : "+Inf";
        out += name + "_bucket{" + labels + sep + "le=\"" + le + "\"} " + std::to_string(cumulative) + "\n";
    }
    const std::string l = labels.empty() ? "" : "{" + labels + "}";
    out += name + "_sum" + l + " " + number(double(m_sum_us.load()) * 1e-6) + "\n";
    out += name + "_count" + l + " " + std::to_string(m_count.load()) + "\n";
}

void Metrics::add_gauge(std::string name, std::string help, std::function<double()> read) {
    std::lock_guard lock(m_mutex);
    m_gauges.push_back({std::move(name), std::move(help), std::move(read)});
}

void Metrics::observe_request(const std::string& endpoint, int status, double seconds) {
    Endpoint* e = nullptr;
    {
        std::lock_guard lock(m_mutex);
        auto& slot = m_endpoints[endpoint];
        if (!slot) slot = std::make_unique<Endpoint>();
        e = slot.get();
        ++e->statuses[status];
    }
    e->latency.observe(seconds); // entries are never removed, so e stays valid
}

std::string Metrics::prometheus_text() const {
    std::string out;
    counter(out, "photonmap_cache_hits_total", "Frame requests whose photon maps were already built", cache_hits);
    counter(out, "photonmap_cache_misses_total", "Frame requests that had to wait for or start a build", cache_misses);
    counter(out, "photonmap_cache_evictions_total", "Built scenes dropped to stay under the byte budget", cache_evictions);
    counter(out, "photonmap_builds_started_total", "Photon map builds started", builds_started);
    counter(out, "photonmap_builds_finished_total", "Photon map builds finished successfully", builds_finished);
    counter(out, "photonmap_builds_failed_total", "Photon map builds that failed", builds_failed);
    counter(out, "photonmap_builds_cancelled_total", "Photon map builds cancelled (delete, shutdown)", builds_cancelled);
    counter(out, "photonmap_photons_traced_total", "Photons emitted and traced by builds", photons_traced);
    counter(out, "photonmap_kdtrees_built_total", "kd-trees built by builds", kdtrees_built);
    counter(out, "photonmap_frames_rendered_total", "Frames rendered and sent", frames_rendered);
    counter(out, "photonmap_renders_rejected_total", "Frame requests refused because the render queue was full", renders_rejected);
    counter(out, "photonmap_renders_cancelled_total", "Renders cancelled (timeout, shutdown)", renders_cancelled);
    counter(out, "photonmap_scenes_uploaded_total", "New scenes stored", scenes_uploaded);
    counter(out, "photonmap_progressive_streams_total", "Progressive streams (progressive=1) started", progressive_streams);
    counter(out, "photonmap_progressive_converged_total", "Converged frames (quality=converge) started",
            progressive_converged);
    counter(out, "photonmap_progressive_passes_total", "Passes rendered by progressive streams and converged frames",
            progressive_passes);
    counter(out, "photonmap_progressive_abandoned_total",
            "Progressive streams stopped because the client closed the connection", progressive_abandoned);

    std::lock_guard lock(m_mutex);
    for (const Gauge& g : m_gauges) {
        out += "# HELP " + g.name + " " + g.help + "\n# TYPE " + g.name + " gauge\n";
        out += g.name + " " + number(g.read()) + "\n";
    }
    out += "# HELP photonmap_request_duration_seconds Request latency by endpoint\n"
           "# TYPE photonmap_request_duration_seconds histogram\n";
    for (const auto& [name, e] : m_endpoints)
        e->latency.write(out, "photonmap_request_duration_seconds", "endpoint=\"" + escape_label(name) + "\"");
    out += "# HELP photonmap_requests_total Requests by endpoint and status\n"
           "# TYPE photonmap_requests_total counter\n";
    for (const auto& [name, e] : m_endpoints)
        for (const auto& [status, n] : e->statuses)
            out += "photonmap_requests_total{endpoint=\"" + escape_label(name) + "\",code=\"" +
                   std::to_string(status) + "\"} " + std::to_string(n) + "\n";
    return out;
}

} // namespace pmd
