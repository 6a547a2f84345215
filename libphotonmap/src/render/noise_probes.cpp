#include "noise_probes.hpp"

#include "error_estimate.hpp"
#include "lookup_memo.hpp"
#include "../core/thread_arena.hpp"
#include "../geometry/embree_scene.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <cmath>

namespace pm::detail {

NoiseProbes::NoiseProbes(FrameSampler& sampler) : m_sampler(sampler) {
    std::vector<float> diff;
    const double d_rms = sampler.neighbour_difference(diff);
    const PixelRegion& r = sampler.region();
    const int w = sampler.settings().width;
    // A small region is probed whole (its estimate would rest on a handful of pixels).
    const bool all = double(r.width()) * double(r.height()) < 64.0 * kProbeEvery;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
            const double p = all ? 1.0 : probe_probability(diff[sampler.out_pixel(x, y)], d_rms);
            if (probe_draw(sampler.settings().seed, pixel) < p) m_probes.push_back({x, y, 1.0 / p});
        }
}

// The probe's batches follow the pixel's (FrameSampler::batch), numbered
// apart from the pixel's own samples.
void NoiseProbes::take_batch(Probe& pr, int batch, ComponentClock& clock) {
    const int w = m_sampler.settings().width;
    const std::uint64_t pixel = std::uint64_t(pr.y) * std::uint64_t(w) + std::uint64_t(pr.x);
    const SampleBatch own = m_sampler.batch(batch);
    const LookupMemo::Scope memo;
    m_sampler.sample_stream(pr.x, pr.y, {(1 << 20) + own.first, own.count}, RngDomain::error_probes,
                            (pixel << 24) + std::uint64_t(own.first), pr.b, clock);
}

void NoiseProbes::update(Probe& pr) {
    ComponentClock& clock = m_sampler.clock();
    const PixelCount& pc = m_sampler.count(pr.x, pr.y);
    if (pr.batches == 0) {
        take_batch(pr, 0, clock);
        if (pc.refined) take_batch(pr, 1, clock);
        pr.batches = 2;
    }
    for (; pr.batches < 2 + pc.rounds; ++pr.batches) take_batch(pr, pr.batches, clock);
    pr.valid = pc.finite > 0 && pr.b.finite > 0;
    if (!pr.valid) return;
    const std::size_t o = m_sampler.out_pixel(pr.x, pr.y) * 3;
    const auto& img = *m_sampler.frame().layers[std::size_t(Layer::combined)];
    const glm::vec3 bm = combined(pr.b.sum) / float(pr.b.finite);
    const glm::dvec3 d = glm::dvec3(img.rgb[o], img.rgb[o + 1], img.rgb[o + 2]) - glm::dvec3(bm);
    pr.d2 = (d.x * d.x + d.y * d.y + d.z * d.z) / 3.0;
}

NoiseProbes::Estimate NoiseProbes::estimate() {
    ProgressReporter& reporter = m_sampler.reporter();
    run_in_arena(m_sampler.threads(), [&] {
        oneapi::tbb::parallel_for(std::size_t(0), m_probes.size(), [&](std::size_t i) {
            reporter.check_cancel();
            enable_flush_to_zero();
            update(m_probes[i]);
        });
    });
    double sum = 0.0, weights = 0.0; // in probe order: the same whatever the thread count
    Estimate e;
    for (const Probe& pr : m_probes)
        if (pr.valid) sum += pr.weight * pr.d2, weights += pr.weight, ++e.pixels;
    e.noise = weights > 0.0 ? std::sqrt(0.5 * sum / weights) : 0.0;
    return e;
}

} // namespace pm::detail
