#pragma once
// A frame's camera samples: which pixels take how many, from which random
// streams, and how their sums become the frame's layers. render() drives its
// passes (the first pass, the adaptive pass, a stopping rule's rounds); the
// noise probes (noise_probes.hpp) replicate its batches from streams of
// their own.
//
// Every pixel keeps its whole-frame coordinates (camera ray, sample
// streams), so a region is bit-identical to those pixels of the whole
// frame, and a pixel's value depends only on how many samples of which
// batches it took, never on the thread that took them.
#include "camera_rays.hpp"
#include "integrator.hpp"
#include "../core/progress_reporter.hpp"
#include "../sampling/rng.hpp"
#include <photonmap/frame.hpp>
#include <photonmap/render.hpp>

#include <oneapi/tbb/enumerable_thread_specific.h>

#include <atomic>
#include <cstdint>
#include <vector>

namespace pm::detail {

// A pixel's running sums over the samples it has taken.
struct PixelSum {
    LayerSample sum;
    int taken = 0;
    int finite = 0;              // taken minus the non-finite ones: the divisor
    double mean = 0.0, m2 = 0.0; // Welford over the samples' mean channel (adaptive decision)
};

// The sum of the layers that make up the combined image.
inline glm::vec3 combined(const LayerSample& ls) {
    glm::vec3 sum(0.0f);
    for (const LayerInfo& l : kLayers)
        if (l.in_combined) sum += ls[l.id];
    return sum;
}

// What a region pixel has taken so far: its finite samples (the divisor
// later batches extend), whether the adaptive pass refined it and how many
// rounds of a stopping rule it took (which a noise probe repeats).
struct PixelCount {
    int finite = 0;
    bool refined = false;
    int rounds = 0;
};

// The stream of sample `first` of a pixel's first-pass and adaptive samples
// (RngDomain::pixels): max_spp streams a pixel, so the adaptive samples
// follow the first pass's. The aux layers retrace the first pass's samples
// from it.
inline std::uint64_t pixel_stream(std::uint64_t pixel, int max_spp, int first) {
    return pixel * std::uint64_t(max_spp) + std::uint64_t(first);
}

// The sample indices [first, first + count) of one batch of a pixel.
struct SampleBatch {
    int first = 0;
    int count = 0;
};

class FrameSampler {
public:
    // `frame` holds an image of the region's size for every planned layer;
    // the sampler writes them.
    FrameSampler(const Integrator& integrator, const Camera& camera, const RenderSettings& settings,
                 const RenderOptions& options, const PixelRegion& region, Frame& frame);

    // spp samples in every pixel of the region and its border.
    void first_pass();
    // max_spp - spp more samples in each pixel the first pass flags (or
    // RenderOptions::refine_mask names); nothing unless max_spp > spp.
    void adaptive_pass();
    // A round of a stopping rule: more samples in the tenth of the pixels
    // that need them most.
    void round();

    // Batch b of a pixel: 0 the first pass, 1 the adaptive pass, 2 + k its
    // k-th round.
    SampleBatch batch(int b) const;
    // `count` samples of pixel (x, y) numbered from `first` (stratified among
    // themselves); sample i draws from stream base + i of `domain`.
    void sample_stream(int x, int y, SampleBatch samples, RngDomain domain, std::uint64_t base, PixelSum& ps,
                       ComponentClock& clock);

    // Each region pixel's largest difference to its four neighbours (mean
    // channel) into `diff`; returns its RMS over the region.
    double neighbour_difference(std::vector<float>& diff) const;

    const PixelCount& count(int x, int y) const { return m_counts[out_pixel(x, y)]; }
    std::size_t out_pixel(int x, int y) const {
        return std::size_t(y - m_region.y0) * std::size_t(m_region.width()) + std::size_t(x - m_region.x0);
    }
    const PixelRegion& region() const { return m_region; }
    const RenderSettings& settings() const { return m_settings; }
    const Frame& frame() const { return m_frame; }
    const ThreadSettings& threads() const { return m_options.threads; }
    ProgressReporter& reporter() { return m_reporter; }
    ComponentClock& clock() { return m_clocks.local(); }

    ComponentClock clock_totals() const;
    std::uint64_t samples_taken() const;
    std::uint64_t non_finite_samples() const { return m_non_finite.load(); }

private:
    bool adaptive() const { return m_max_spp > m_settings.spp; }
    bool in_region(int x, int y) const {
        return x >= m_region.x0 && x < m_region.x1 && y >= m_region.y0 && y < m_region.y1;
    }
    std::size_t grown_index(int x, int y) const {
        return std::size_t(y - m_grown.y0) * std::size_t(m_grown.width()) + std::size_t(x - m_grown.x0);
    }
    template <class Body>
    void for_tiles(const PixelRegion& r, Body&& body, bool progress);

    void sample_pixel(int x, int y, SampleBatch samples, PixelSum& ps);
    void put_pixel(int x, int y, const PixelSum& ps);
    void resume_pixel(int x, int y, PixelSum& ps) const;
    void first_pass_pixel(int x, int y);
    void refine_pixel(int x, int y);
    void round_pixel(int x, int y);

    const Integrator& m_integrator;
    const CameraRays m_cameras;
    const RenderSettings& m_settings;
    const RenderOptions& m_options;
    const int m_max_spp;
    const PixelRegion m_region;
    // The first pass's pixels: the region grown by the one-pixel border the
    // adaptive decision reads, then to whole quads.
    const PixelRegion m_grown;
    Frame& m_frame;
    ProgressReporter m_reporter;
    std::vector<PixelCount> m_counts;
    // The first pass's mean and standard error per pixel of m_grown, for the
    // adaptive decision (a function of the first pass only, so the image does
    // not depend on scheduling).
    std::vector<float> m_pass1_mean, m_pass1_error;
    oneapi::tbb::enumerable_thread_specific<ComponentClock> m_clocks;
    oneapi::tbb::enumerable_thread_specific<std::uint64_t> m_samples;
    std::atomic<std::uint64_t> m_non_finite{0};
};

} // namespace pm::detail
