#include "frame_sampler.hpp"

#include "lookup_memo.hpp"
#include "neighbour_edge.hpp"
#include "../core/thread_arena.hpp"
#include "../geometry/embree_scene.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

constexpr int kTile = 16;
constexpr int kQuad = 2; // pixels a side of the first pass's blocks of shared record blends
static_assert(kTile % kQuad == 0, "a tile of the first pass holds whole quads");

// The adaptive decision reads the first pass one pixel around each pixel, so
// the first pass covers the region grown by one pixel (within the frame).
// The first pass also shares record blends among the samples of a 2x2 quad
// of pixels at even whole-frame coordinates (LookupMemo), so it covers every
// quad it touches whole.
PixelRegion first_pass_region(const PixelRegion& region, int w, int h, bool adaptive) {
    PixelRegion g = adaptive ? PixelRegion{std::max(0, region.x0 - 1), std::max(0, region.y0 - 1),
                                           std::min(w, region.x1 + 1), std::min(h, region.y1 + 1)}
                             : region;
    return {g.x0 - g.x0 % kQuad, g.y0 - g.y0 % kQuad, std::min(w, g.x1 + (kQuad - g.x1 % kQuad) % kQuad),
            std::min(h, g.y1 + (kQuad - g.y1 % kQuad) % kQuad)};
}

int tiles_of(const PixelRegion& r) { return ((r.width() + kTile - 1) / kTile) * ((r.height() + kTile - 1) / kTile); }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool all_finite(const LayerSample& ls) {
    for (const glm::vec3& v : ls.value)
        if (!finite(v)) return false;
    return true;
}

std::uint64_t pixel_index(int x, int y, int w) { return std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x); }

} // namespace

FrameSampler::FrameSampler(const Integrator& integrator, const Camera& camera, const RenderSettings& settings,
                           const RenderOptions& options, const PixelRegion& region, Frame& frame)
    : m_integrator(integrator), m_cameras(camera, settings.width, settings.height), m_settings(settings),
      m_options(options), m_max_spp(std::max(settings.spp, settings.max_spp)), m_region(region),
      m_grown(first_pass_region(region, settings.width, settings.height, m_max_spp > settings.spp)), m_frame(frame),
      // The planned work: the first pass's tiles and the adaptive pass's.
      m_reporter(options.progress, options.cancel, "render",
                 std::uint64_t(tiles_of(m_grown)) + (adaptive() ? std::uint64_t(tiles_of(region)) : 0)),
      m_counts(std::size_t(region.width()) * std::size_t(region.height())) {
    if (adaptive()) {
        m_pass1_mean.resize(std::size_t(m_grown.width()) * std::size_t(m_grown.height()));
        m_pass1_error.resize(m_pass1_mean.size());
    }
}

// body(x0, y0, x1, y1) on each kTile-square tile of `r`, in parallel. Work
// past the planned two passes (a stopping rule's rounds) checks for
// cancellation without counting as progress.
template <class Body>
void FrameSampler::for_tiles(const PixelRegion& r, Body&& body, bool progress) {
    const int tiles_x = (r.width() + kTile - 1) / kTile;
    run_in_arena(m_options.threads, [&] {
        oneapi::tbb::parallel_for(0, tiles_of(r), [&](int tile) {
            m_reporter.check_cancel();
            enable_flush_to_zero();
            const int x0 = r.x0 + (tile % tiles_x) * kTile, y0 = r.y0 + (tile / tiles_x) * kTile;
            body(x0, y0, std::min(r.x1, x0 + kTile), std::min(r.y1, y0 + kTile));
            if (progress) m_reporter.advance(1);
        });
    });
}

SampleBatch FrameSampler::batch(int b) const {
    const int spp = m_settings.spp;
    if (b == 0) return {0, spp};
    if (b == 1) return {spp, m_max_spp - spp};
    // A pixel's k-th round doubles its samples (at least spp, at most 64 a
    // round), so a few rounds reach a noisy pixel's need; rounds number their
    // samples past the adaptive pass's.
    const auto round_count = [&](int k) { return std::min(64, std::max(std::max(1, spp), m_max_spp << k)); };
    const int k = b - 2;
    int first = m_max_spp;
    for (int i = 0; i < k; ++i) first += round_count(i);
    return {first, round_count(k)};
}

void FrameSampler::sample_stream(int x, int y, SampleBatch samples, RngDomain domain, std::uint64_t base,
                                 PixelSum& ps, ComponentClock& clock) {
    const std::uint32_t pattern =
        jitter_pattern(m_settings.seed, pixel_index(x, y, m_settings.width), samples.first);
    for (int b = 0; b < samples.count; ++b) {
        const std::uint64_t index = base + std::uint64_t(b);
        Rng rng(m_settings.seed, domain, index);
        const glm::vec2 j = pixel_jitter(rng, b, samples.count, pattern);
        clock.active = index % ComponentClock::kClockEvery == 0; // sampled timers
        const LayerSample ls = m_integrator.sample(m_cameras.ray(x + j.x, y + j.y), rng, clock);
        ++ps.taken;
        const glm::vec3 sum = combined(ls);
        // Last line of defence: a non-finite sample is dropped and counted, never
        // written; the pixel is the mean of its finite samples.
        if (!finite(sum) || !all_finite(ls)) {
            ++m_non_finite;
            continue;
        }
        ++ps.finite;
        for (std::size_t l = 0; l < kLayerCount; ++l) ps.sum.value[l] += ls.value[l];
        const double v = (double(sum.x) + sum.y + sum.z) / 3.0, d = v - ps.mean;
        ps.mean += d / double(ps.taken);
        ps.m2 += d * (v - ps.mean);
    }
}

// The first pass and the adaptive pass draw from the pixel's own streams.
void FrameSampler::sample_pixel(int x, int y, SampleBatch samples, PixelSum& ps) {
    sample_stream(x, y, samples, RngDomain::pixels, pixel_stream(pixel_index(x, y, m_settings.width), m_max_spp, samples.first),
                  ps, m_clocks.local());
}

void FrameSampler::put_pixel(int x, int y, const PixelSum& ps) {
    const float inv = ps.finite > 0 ? 1.0f / float(ps.finite) : 0.0f;
    const std::size_t o = out_pixel(x, y) * 3;
    for (Layer l : kAllLayers) {
        auto& img = m_frame.layers[std::size_t(l)];
        if (!img) continue;
        const glm::vec3 v = l == Layer::combined ? combined(ps.sum) : ps.sum[l];
        img->rgb[o] = v.x * inv;
        img->rgb[o + 1] = v.y * inv;
        img->rgb[o + 2] = v.z * inv;
    }
}

// A pixel's sums so far, read back from the frame (mean x finite count), to
// which more samples are added.
void FrameSampler::resume_pixel(int x, int y, PixelSum& ps) const {
    const int n = m_counts[out_pixel(x, y)].finite;
    ps.taken = ps.finite = n;
    const std::size_t o = out_pixel(x, y) * 3;
    for (Layer l : kAllLayers) {
        const auto& img = m_frame.layers[std::size_t(l)];
        if (l != Layer::combined && img) ps.sum[l] = glm::vec3(img->rgb[o], img->rgb[o + 1], img->rgb[o + 2]) * float(n);
    }
}

void FrameSampler::first_pass_pixel(int x, int y) {
    PixelSum ps;
    sample_pixel(x, y, batch(0), ps);
    if (in_region(x, y)) {
        m_samples.local() += std::uint64_t(ps.taken);
        put_pixel(x, y, ps);
        m_counts[out_pixel(x, y)].finite = ps.finite;
    }
    if (adaptive()) {
        const std::size_t i = grown_index(x, y);
        m_pass1_mean[i] = float(ps.mean);
        m_pass1_error[i] = ps.taken > 1 ? float(std::sqrt(ps.m2 / (double(ps.taken - 1) * ps.taken))) : 0.0f;
    }
}

void FrameSampler::first_pass() {
    for_tiles(m_grown, [&](int x0, int y0, int x1, int y1) {
        for (int qy = y0; qy < y1; qy += kQuad)
            for (int qx = x0; qx < x1; qx += kQuad) {
                const LookupMemo::Scope memo; // blends reused within this quad
                for (int y = qy; y < std::min(qy + kQuad, y1); ++y)
                    for (int x = qx; x < std::min(qx + kQuad, x1); ++x) first_pass_pixel(x, y);
            }
    }, true);
}

// A pixel whose own samples disagree, or whose 3x3 neighbourhood differs from
// it by more than the target (an edge the first samples may have missed
// inside the pixel), takes the adaptive batch.
void FrameSampler::refine_pixel(int x, int y) {
    const float target = float(m_settings.adaptive_error);
    const bool refine = m_options.refine_mask
                            ? (*m_options.refine_mask)[out_pixel(x, y)] != 0
                            : m_pass1_error[grown_index(x, y)] > target ||
                                  differs_from_neighbours(x, y, m_settings.width, m_settings.height, target,
                                                          [&](int nx, int ny) { return m_pass1_mean[grown_index(nx, ny)]; });
    if (!refine) return;
    PixelSum ps;
    resume_pixel(x, y, ps);
    const LookupMemo::Scope memo; // blends reused among this pixel's new samples
    const SampleBatch more = batch(1);
    sample_pixel(x, y, more, ps);
    m_samples.local() += std::uint64_t(more.count);
    put_pixel(x, y, ps);
    m_counts[out_pixel(x, y)] = {ps.finite, true};
}

void FrameSampler::adaptive_pass() {
    if (!adaptive()) return;
    for_tiles(m_region, [&](int x0, int y0, int x1, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) refine_pixel(x, y);
    }, true);
}

// A round draws from streams of its own (the pixel's round k, pixel,
// sample), so a pixel depends only on how many rounds it took.
void FrameSampler::round_pixel(int x, int y) {
    PixelSum ps;
    resume_pixel(x, y, ps);
    PixelCount& pc = m_counts[out_pixel(x, y)];
    const SampleBatch more = batch(2 + pc.rounds);
    const std::uint64_t base =
        pixel_index(x, y, m_settings.width) * (std::uint64_t(1) << 20) + std::uint64_t(more.first);
    const LookupMemo::Scope memo;
    sample_stream(x, y, more, RngDomain::sample_rounds, base, ps, m_clocks.local());
    m_samples.local() += std::uint64_t(more.count);
    put_pixel(x, y, ps);
    pc.finite = ps.finite;
    ++pc.rounds;
}

// The pixels whose difference to their neighbours, squared over their
// samples (a proxy of the variance of their mean), is in the top tenth: a
// function of the frame so far, so the same rounds pick the same pixels
// whatever the thread count.
void FrameSampler::round() {
    std::vector<float> diff;
    neighbour_difference(diff);
    for (float& d : diff) d *= d;
    for (int y = m_region.y0; y < m_region.y1; ++y)
        for (int x = m_region.x0; x < m_region.x1; ++x)
            diff[out_pixel(x, y)] /= float(std::max(1, m_counts[out_pixel(x, y)].finite));
    std::vector<float> sorted = diff;
    auto q = sorted.begin() + std::ptrdiff_t(sorted.size() * 9 / 10);
    std::nth_element(sorted.begin(), q, sorted.end());
    const float threshold = *q;
    const bool everywhere = !(threshold > 0.0f);
    for_tiles(m_region, [&](int x0, int y0, int x1, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                if (everywhere || diff[out_pixel(x, y)] >= threshold) round_pixel(x, y);
    }, false);
}

double FrameSampler::neighbour_difference(std::vector<float>& diff) const {
    const auto& img = *m_frame.layers[std::size_t(Layer::combined)];
    const auto lum = [&](int x, int y) {
        const std::size_t o = out_pixel(x, y) * 3;
        return (double(img.rgb[o]) + img.rgb[o + 1] + img.rgb[o + 2]) / 3.0;
    };
    const PixelRegion& r = m_region;
    diff.assign(std::size_t(r.width()) * std::size_t(r.height()), 0.0f);
    double sum2 = 0.0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const double v = lum(x, y);
            double d = 0.0;
            if (x > r.x0) d = std::max(d, std::abs(v - lum(x - 1, y)));
            if (x + 1 < r.x1) d = std::max(d, std::abs(v - lum(x + 1, y)));
            if (y > r.y0) d = std::max(d, std::abs(v - lum(x, y - 1)));
            if (y + 1 < r.y1) d = std::max(d, std::abs(v - lum(x, y + 1)));
            if (!std::isfinite(d)) d = 0.0;
            diff[out_pixel(x, y)] = float(d);
            sum2 += d * d;
        }
    return std::sqrt(sum2 / std::max(1.0, double(r.width()) * double(r.height())));
}

ComponentClock FrameSampler::clock_totals() const {
    ComponentClock total;
    for (const auto& c : m_clocks)
        for (std::size_t i = 0; i < ComponentClock::count; ++i) total.seconds[i] += c.seconds[i];
    return total;
}

std::uint64_t FrameSampler::samples_taken() const {
    std::uint64_t taken = 0;
    for (std::uint64_t n : m_samples) taken += n;
    return taken;
}

} // namespace pm::detail
